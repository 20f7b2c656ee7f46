//! LinuxCNC's tool table (`--tool-table FILE`): one tool per line,
//! `T<number> P<pocket> [X… Y… Z… A… B… C… U… V… W…] [D<diameter>] [I… J… Q<orientation>] [;comment]`.
//!
//! Words are a letter (either case) and a number; `;` starts a comment that runs to the end of
//! the line; blank lines are allowed. Every tool line needs `T` (a whole number ≥ 0, each
//! number once). Lengths are in the table's unit (LinuxCNC's machine unit; given with the
//! table, millimetres by default). G41/G42 read the diameter `D`, G43 the offsets X Y Z; the
//! other words (rotary and UVW offsets, lathe angles I J, orientation Q) are read and kept for
//! G10 but not used.

use crate::diag::Diagnostic;
use crate::units::LengthUnit;

/// One tool: its number, its diameter and its offsets, in the table's unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tool {
    /// `T`: the tool number (what D and H select).
    pub number: u32,
    /// `P`: the pocket (kept, not used: there is no tool changer).
    pub pocket: u32,
    /// `D`: the cutter diameter (G41/G42 offset the path by half of it).
    pub diameter: f64,
    /// `X`, `Y`, `Z`: the tool length offsets G43 applies.
    pub offset: [f64; 3],
    /// `Q`: the lathe tool orientation (0–9; kept, not used for mills).
    pub orientation: u8,
}

impl Tool {
    /// A tool with no diameter and no offsets.
    pub fn new(number: u32) -> Self {
        Tool {
            number,
            pocket: number,
            diameter: 0.0,
            offset: [0.0; 3],
            orientation: 0,
        }
    }
}

/// The tools of a table file, in the table's length unit.
#[derive(Debug, Clone, PartialEq)]
pub struct ToolTable {
    /// The unit of every length in the table.
    pub unit: LengthUnit,
    /// The tools in file order.
    pub tools: Vec<Tool>,
}

impl ToolTable {
    /// An empty table in `unit`.
    pub fn new(unit: LengthUnit) -> Self {
        ToolTable {
            unit,
            tools: Vec::new(),
        }
    }

    /// The tool numbered `number`, if the table has it.
    pub fn get(&self, number: u32) -> Option<&Tool> {
        self.tools.iter().find(|t| t.number == number)
    }

    /// The tool numbered `number`, added (with no diameter or offsets) if it is missing.
    pub fn entry(&mut self, number: u32) -> &mut Tool {
        let k = match self.tools.iter().position(|t| t.number == number) {
            Some(k) => k,
            None => {
                self.tools.push(Tool::new(number));
                self.tools.len() - 1
            }
        };
        &mut self.tools[k]
    }

    /// Parses a table file (`name` in diagnostics) whose lengths are in `unit`.
    pub fn parse(name: &str, text: &str, unit: LengthUnit) -> Result<Self, Diagnostic> {
        let mut table = ToolTable::new(unit);
        let mut line_start = 0;
        for line in text.split_inclusive('\n') {
            let body = line.split(';').next().unwrap_or("");
            let body = body.trim_end_matches(['\n', '\r']);
            if let Some(tool) = parse_line(name, text, line_start, body)? {
                if table.get(tool.number).is_some() {
                    let at = line_start + body.len() - body.trim_start().len();
                    return Err(Diagnostic::at_offset(
                        name,
                        text,
                        at,
                        1,
                        format!("tool {} is in the table twice", tool.number),
                        "a second line for this tool",
                    ));
                }
                table.tools.push(tool);
            }
            line_start += line.len();
        }
        Ok(table)
    }
}

/// One word of a table line: its letter, its value and where it starts.
struct TableWord {
    letter: char,
    value: f64,
    offset: usize,
    len: usize,
}

/// The words of `body` (a line without its comment), starting at byte `start` of `text`.
fn words(name: &str, text: &str, start: usize, body: &str) -> Result<Vec<TableWord>, Diagnostic> {
    let err = |at: usize, len: usize, message: String, label: &str| {
        Diagnostic::at_offset(name, text, start + at, len, message, label)
    };
    let mut out = Vec::new();
    let bytes = body.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i] as char;
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if !c.is_ascii_alphabetic() {
            let ch = body[i..].chars().next().unwrap_or(c);
            return Err(err(
                i,
                ch.len_utf8(),
                format!("unexpected `{ch}` in the tool table"),
                "expected a word: a letter (T P X Y Z A B C U V W D I J Q) and a number",
            ));
        }
        let letter = c.to_ascii_uppercase();
        if !"TPXYZABCUVWDIJQ".contains(letter) {
            return Err(err(
                i,
                1,
                format!("unknown tool-table word `{c}`"),
                "expected one of T P X Y Z A B C U V W D I J Q",
            ));
        }
        let number_start = i + 1;
        let mut j = number_start;
        while j < bytes.len() && matches!(bytes[j], b'0'..=b'9' | b'.' | b'+' | b'-' | b'e' | b'E')
        {
            j += 1;
        }
        let text_number = &body[number_start..j];
        let value: f64 = match text_number.parse() {
            Ok(v) if f64::is_finite(v) => v,
            _ => {
                return Err(err(
                    i,
                    (j - i).max(1),
                    format!("`{letter}` needs a number, not `{text_number}`"),
                    "expected a finite number after the letter",
                ));
            }
        };
        out.push(TableWord {
            letter,
            value,
            offset: start + i,
            len: j - i,
        });
        i = j;
    }
    Ok(out)
}

/// A table line's tool (`None` for a blank or comment-only line).
fn parse_line(
    name: &str,
    text: &str,
    start: usize,
    body: &str,
) -> Result<Option<Tool>, Diagnostic> {
    let words = words(name, text, start, body)?;
    let Some(first) = words.first() else {
        return Ok(None);
    };
    let at = |w: &TableWord, message: String, label: &str| {
        Diagnostic::at_offset(name, text, w.offset, w.len, message, label)
    };
    let whole = |w: &TableWord, what: &str| -> Result<u32, Diagnostic> {
        if w.value.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&w.value) {
            Ok(w.value as u32)
        } else {
            Err(at(
                w,
                format!("{what} `{}` must be a whole number ≥ 0", w.letter),
                "not a whole number ≥ 0",
            ))
        }
    };
    let Some(t) = words.iter().find(|w| w.letter == 'T') else {
        return Err(at(
            first,
            "a tool-table line needs a tool number `T`".into(),
            "no T on this line",
        ));
    };
    let mut tool = Tool::new(whole(t, "the tool number")?);
    let mut seen = String::new();
    for w in &words {
        if seen.contains(w.letter) {
            return Err(at(
                w,
                format!("`{}` twice on one tool-table line", w.letter),
                "repeated word",
            ));
        }
        seen.push(w.letter);
        match w.letter {
            'P' => tool.pocket = whole(w, "the pocket")?,
            'X' => tool.offset[0] = w.value,
            'Y' => tool.offset[1] = w.value,
            'Z' => tool.offset[2] = w.value,
            'D' => tool.diameter = w.value,
            'Q' => {
                if !(w.value.fract() == 0.0 && (0.0..=9.0).contains(&w.value)) {
                    return Err(at(
                        w,
                        "the orientation `Q` must be a whole number from 0 to 9".into(),
                        "orientation",
                    ));
                }
                tool.orientation = w.value as u8;
            }
            _ => {}
        }
    }
    Ok(Some(tool))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_linuxcnc_lines() {
        let t = ToolTable::parse(
            "t.tbl",
            "T1 P1 D0.125 Z+0.5 ;end mill\n\n;only a comment\nt2 p3 x1 d-2 q4\r\n",
            LengthUnit::Mm,
        )
        .unwrap();
        assert_eq!(t.tools.len(), 2);
        assert_eq!(t.get(1).unwrap().diameter, 0.125);
        assert_eq!(t.get(1).unwrap().offset, [0.0, 0.0, 0.5]);
        let t2 = t.get(2).unwrap();
        assert_eq!(
            (t2.pocket, t2.offset[0], t2.diameter, t2.orientation),
            (3, 1.0, -2.0, 4)
        );
        assert!(t.get(3).is_none());
    }

    #[test]
    fn bad_lines_are_located() {
        let table: &[(&str, &str, usize, usize)] = &[
            ("T1 P1\nP2 D1\n", "needs a tool number", 2, 1),
            ("T1 D0.1 R2\n", "unknown tool-table word `R`", 1, 9),
            ("T1 Dx\n", "`D` needs a number", 1, 4),
            ("T1.5\n", "whole number", 1, 1),
            ("T-1\n", "whole number", 1, 1),
            ("T1\nT1 D2\n", "tool 1 is in the table twice", 2, 1),
            ("T1 D1 D2\n", "`D` twice", 1, 7),
            ("T1 Q12\n", "orientation", 1, 4),
            ("T1 #2\n", "unexpected `#`", 1, 4),
        ];
        for &(text, message, line, col) in table {
            let e = ToolTable::parse("t.tbl", text, LengthUnit::Mm).expect_err(text);
            assert!(e.message.contains(message), "{text:?}: {}", e.message);
            assert_eq!((e.location.line, e.location.col), (line, col), "{text:?}");
        }
    }
}
