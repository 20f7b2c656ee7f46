//! One line's words checked as a block (LinuxCNC rules): each letter at most once (except G
//! and M), at most one G code per modal group, at most one M code per group (M7 with M8 is
//! allowed), known codes only. The result is a [`Block`] the interpreter executes.

use super::code_number;
use super::codes::{self, GInfo, MInfo, Motion};
use super::syntax::Word;
use super::unsupported::unsupported_axis;
use crate::diag::Diagnostic;
use crate::program::{ExtraAxes, ParseOptions};

/// A checked block: its G and M codes with their meaning, and the other words by letter.
#[derive(Debug, Clone)]
pub(crate) struct Block {
    pub(crate) line: usize,
    pub(crate) g: Vec<(Word, i64, GInfo)>,
    pub(crate) m: Vec<(Word, i64, MInfo)>,
    args: [Option<Word>; 26],
}

impl Block {
    pub(crate) fn word(&self, letter: char) -> Option<Word> {
        self.args[(letter as u8 - b'A') as usize]
    }
    pub(crate) fn value(&self, letter: char) -> Option<f64> {
        self.word(letter).map(|w| w.value)
    }
    pub(crate) fn has(&self, letter: char) -> bool {
        self.word(letter).is_some()
    }
    /// The first axis word given (X, Y, Z, then A B C U V W).
    pub(crate) fn axis_word(&self) -> Option<Word> {
        ['X', 'Y', 'Z', 'A', 'B', 'C', 'U', 'V', 'W']
            .into_iter()
            .find_map(|c| self.word(c))
    }
    /// The motion code given on this line, if any.
    pub(crate) fn motion(&self) -> Option<(Word, Motion)> {
        self.g.iter().find_map(|(w, _, info)| match info.effect {
            codes::GEffect::Motion(m) => Some((*w, m)),
            _ => None,
        })
    }
    pub(crate) fn has_g(&self, t: i64) -> bool {
        self.g.iter().any(|(_, c, _)| *c == t)
    }
    pub(crate) fn has_m(&self, n: i64) -> bool {
        self.m.iter().any(|(_, c, _)| *c == n)
    }
}

fn at(name: &str, source: &str, w: &Word, message: String, label: &str) -> Diagnostic {
    Diagnostic::at_offset(name, source, w.offset, w.len, message, label)
}

/// Checks the words of line `number` (1-based) into a [`Block`]. Axis words A B C U V W are
/// kept (to be dropped) unless `options.extra_axes` is [`ExtraAxes::Error`].
pub(crate) fn block(
    name: &str,
    source: &str,
    number: usize,
    words: &[Word],
    options: &ParseOptions,
) -> Result<Block, Diagnostic> {
    let mut b = Block {
        line: number,
        g: Vec::new(),
        m: Vec::new(),
        args: [None; 26],
    };
    for w in words {
        match w.letter {
            'G' => add_g(name, source, &mut b, w)?,
            'M' => add_m(name, source, &mut b, w, options)?,
            c => {
                if options.extra_axes == ExtraAxes::Error
                    && let Some(msg) = unsupported_axis(c)
                {
                    return Err(at(name, source, w, msg, "extra axis word"));
                }
                let slot = &mut b.args[(c as u8 - b'A') as usize];
                if let Some(prev) = slot {
                    let d = at(
                        name,
                        source,
                        w,
                        format!("letter `{c}` repeated on one line"),
                        "second use",
                    );
                    let _ = prev;
                    return Err(d);
                }
                *slot = Some(*w);
            }
        }
    }
    Ok(b)
}

fn add_g(name: &str, source: &str, b: &mut Block, w: &Word) -> Result<(), Diagnostic> {
    let Some(t) = code_number::tenths(w.value) else {
        return Err(at(
            name,
            source,
            w,
            format!("malformed G code G{}", w.value),
            "a G code has at most one decimal digit",
        ));
    };
    let info = codes::classify_g(t).map_err(|msg| at(name, source, w, msg, "this code"))?;
    if let Some(group) = info.group
        && let Some((prev, pt, _)) = b.g.iter().find(|(_, _, i)| i.group == Some(group))
    {
        let _ = prev;
        return Err(at(
            name,
            source,
            w,
            format!(
                "two G codes from modal group {group} ({}) on one line: {} and {}",
                codes::group_name(group),
                code_number::code_text('G', *pt),
                code_number::code_text('G', t)
            ),
            "second code of the group",
        ));
    }
    b.g.push((*w, t, info));
    Ok(())
}

fn add_m(
    name: &str,
    source: &str,
    b: &mut Block,
    w: &Word,
    options: &ParseOptions,
) -> Result<(), Diagnostic> {
    /// An M code is an integer; this much deviation is read as that integer.
    const M_INTEGER_TOLERANCE: f64 = 1e-6;
    let n = w.value.round();
    if (w.value - n).abs() > M_INTEGER_TOLERANCE || n.abs() > 1e9 {
        return Err(at(
            name,
            source,
            w,
            format!("malformed M code M{}", w.value),
            "an M code is a whole number",
        ));
    }
    let n = n as i64;
    let info = if options.tool.maps_code(n) {
        MInfo {
            group: 10,
            effect: codes::MEffect::Mapped,
        }
    } else {
        codes::classify_m(n).map_err(|msg| at(name, source, w, msg, "this code"))?
    };
    let coolant_pair = |a: i64, c: i64| matches!((a, c), (7, 8) | (8, 7));
    if let Some((_, pn, _)) =
        b.m.iter()
            .find(|(_, pn, i)| i.group == info.group && !coolant_pair(*pn, n))
    {
        return Err(at(
            name,
            source,
            w,
            format!(
                "two M codes from modal group {} ({}) on one line: M{pn} and M{n}",
                info.group,
                codes::m_group_name(info.group)
            ),
            "second code of the group",
        ));
    }
    b.m.push((*w, n, info));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::program::gcode::grammar::read_line;

    fn check(text: &str) -> Result<Block, Diagnostic> {
        let line = read_line("t", text, 1, text).unwrap();
        let super::super::syntax::LineBody::Block(items) = &line.body else {
            panic!("{text}: not a block")
        };
        let words: Vec<Word> = items
            .iter()
            .map(|i| match i {
                super::super::syntax::Item::Word(w) => Word {
                    letter: w.letter,
                    value: match w.value.kind {
                        super::super::syntax::ExprKind::Number(v) => v,
                        _ => panic!("{text}: not a number"),
                    },
                    offset: super::super::grammar::offset_in(text, w.text),
                    len: w.text.len(),
                },
                _ => panic!("{text}: a parameter setting"),
            })
            .collect();
        block("t", text, 1, &words, &ParseOptions::default())
    }

    #[test]
    fn accepts() {
        for text in [
            "G0 G21 G17 G90 G40 G49 G80",
            "G1 X1 Y2 F3 M7 M8",
            "G61.1",
            "M63 P1",
            "G64 P0.01 Q0.02",
        ] {
            assert!(check(text).is_ok(), "{text}: {:?}", check(text).err());
        }
        let b = check("g1 x1 y2").unwrap();
        assert_eq!(b.motion().map(|m| m.1), Some(Motion::Linear));
        assert_eq!(b.value('Y'), Some(2.0));
    }

    #[test]
    fn rejects_with_location() {
        let table = [
            ("G1 X1 X2", 7, "letter `X` repeated"),
            ("G0 G1 X1", 4, "modal group 1 (motion)"),
            ("G20 G21", 5, "modal group 6 (units)"),
            ("M3 M4", 4, "M3 and M4"),
            ("G76 X1", 1, "lathe canned cycle G76"),
            ("G5.2 X1", 1, "NURBS"),
            ("G12", 1, "unknown G code G12"),
            ("G1.23", 1, "malformed G code"),
            ("M1.5", 1, "malformed M code"),
            ("M98", 1, "unknown M code"),
            ("G1 A5", 4, "axis `A`"),
        ];
        for (text, col, msg) in table {
            let d = check(text).expect_err(text);
            assert_eq!(d.location.col, col, "{text}: {d}");
            assert!(d.message.contains(msg), "{text}: {d}");
        }
    }
}
