//! The line-level grammar (nom). One function per rule of `grammars/gcode.ebnf`, named after
//! it; each quotes its rule. Errors are [`SyntaxError`]s carrying what was expected; they are
//! turned into located [`Diagnostic`]s here and nom's own error kinds never reach the user.

use super::number::real_value;
use super::syntax::{Comment, Line, LineBody, Word};
use crate::diag::Diagnostic;
use nom::bytes::complete::take_while;
use nom::character::complete::satisfy;
use nom::error::{ErrorKind, ParseError};
use nom::{IResult, Parser};

/// A syntax error at a place in the input: what is wrong and what was expected there.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SyntaxError<'a> {
    /// The input from the offending character on.
    pub(crate) at: &'a str,
    pub(crate) message: String,
    pub(crate) label: String,
    /// Bytes to highlight.
    pub(crate) span: usize,
}

impl<'a> SyntaxError<'a> {
    pub(crate) fn new(at: &'a str, message: impl Into<String>, label: impl Into<String>) -> Self {
        SyntaxError {
            at,
            message: message.into(),
            label: label.into(),
            span: 1,
        }
    }

    fn spanning(mut self, bytes: usize) -> Self {
        self.span = bytes.max(1);
        self
    }
}

impl<'a> ParseError<&'a str> for SyntaxError<'a> {
    fn from_error_kind(input: &'a str, _kind: ErrorKind) -> Self {
        SyntaxError::new(input, "unexpected input", "not valid G-code here")
    }
    fn append(_input: &'a str, _kind: ErrorKind, other: Self) -> Self {
        other
    }
}

pub(crate) type PResult<'a, T> = IResult<&'a str, T, SyntaxError<'a>>;

fn fail<T>(e: SyntaxError<'_>) -> PResult<'_, T> {
    Err(nom::Err::Failure(e))
}

/// A word as read, before offsets are attached: the letter (upper case), value and its text.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RawWord<'a> {
    pub(crate) letter: char,
    pub(crate) value: f64,
    pub(crate) text: &'a str,
}

/// `blank = " " | "\t" ;` — any run of them (possibly empty).
pub(crate) fn blanks(input: &str) -> PResult<'_, &str> {
    take_while(|c| c == ' ' || c == '\t').parse(input)
}

/// `comment = "(" , { comment_char } , ")" ;  comment_char = ? any character but "(" and ")" ? ;`
pub(crate) fn comment(input: &str) -> PResult<'_, &str> {
    let (rest, _) = nom::character::complete::char('(').parse(input)?;
    let (rest, text) = take_while(|c| c != ')' && c != '(').parse(rest)?;
    match rest.chars().next() {
        Some(')') => Ok((&rest[1..], text)),
        Some(_) => fail(SyntaxError::new(
            rest,
            "nested comment",
            "`(` inside a comment; close the comment with `)` first",
        )),
        None => fail(
            SyntaxError::new(
                input,
                "unterminated comment",
                "expected `)` before the end of the line",
            )
            .spanning(input.len()),
        ),
    }
}

/// `eol_comment = ";" , { ? any character ? } ;` — to the end of the line.
pub(crate) fn eol_comment(input: &str) -> PResult<'_, &str> {
    let (rest, _) = nom::character::complete::char(';').parse(input)?;
    Ok(("", rest))
}

/// `word = letter , real_value ;  letter = ? "A".."Z" | "a".."z" ? ;`
pub(crate) fn word(input: &str) -> PResult<'_, RawWord<'_>> {
    let (rest, letter) = satisfy(|c: char| c.is_ascii_alphabetic()).parse(input)?;
    let letter = letter.to_ascii_uppercase();
    match real_value(rest) {
        Ok((after, value)) => Ok((
            after,
            RawWord {
                letter,
                value,
                text: &input[..input.len() - after.len()],
            },
        )),
        Err(nom::Err::Error(e)) => fail(match e.at.chars().next() {
            Some('#') => unsupported_parameter(e.at),
            Some('[') => unsupported_expression(e.at),
            _ => SyntaxError::new(
                e.at,
                format!("expected a number after `{letter}`"),
                "expected a number here",
            ),
        }),
        Err(e) => Err(e),
    }
}

fn unsupported_parameter(at: &str) -> SyntaxError<'_> {
    SyntaxError::new(
        at,
        "parameters (`#`) are not supported",
        "parameter reference or assignment",
    )
}

fn unsupported_expression(at: &str) -> SyntaxError<'_> {
    SyntaxError::new(
        at,
        "expressions (`[ ]`) are not supported",
        "expression; write the number instead",
    )
}

/// `line_number = "N" , real_value ;` (a non-negative number).
pub(crate) fn line_number(input: &str) -> PResult<'_, RawWord<'_>> {
    let (rest, w) = word(input)?;
    if w.letter != 'N' {
        return Err(nom::Err::Error(SyntaxError::new(input, "", "")));
    }
    if w.value < 0.0 {
        return fail(SyntaxError::new(
            input,
            "negative line number",
            "expected `N` followed by a non-negative number",
        ));
    }
    Ok((rest, w))
}

/// `segment = word | comment | eol_comment ;` (blanks between segments are skipped by `line`).
pub(crate) fn segment(input: &str) -> PResult<'_, Segment<'_>> {
    let Some(c) = input.chars().next() else {
        return Err(nom::Err::Error(SyntaxError::new(input, "", "")));
    };
    match c {
        '(' => comment(input).map(|(r, t)| (r, Segment::Comment(t))),
        ';' => eol_comment(input).map(|(r, t)| (r, Segment::Comment(t))),
        'O' | 'o' => fail(SyntaxError::new(
            input,
            "O-words (subroutines, loops, conditionals) are not supported",
            "O-word",
        )),
        'N' | 'n' => fail(SyntaxError::new(
            input,
            "a line number `N` must begin the line",
            "line number after other words",
        )),
        c if c.is_ascii_alphabetic() => word(input).map(|(r, w)| (r, Segment::Word(w))),
        '#' => fail(unsupported_parameter(input)),
        '[' => fail(unsupported_expression(input)),
        '%' => fail(SyntaxError::new(
            input,
            "`%` must stand alone on its line",
            "program delimiter among words",
        )),
        c if is_ignorable_control(c) => {
            let (here, rest) = input.split_at(c.len_utf8());
            Ok((rest, Segment::Control(here)))
        }
        '/' => fail(SyntaxError::new(
            input,
            "block delete `/` must begin the line",
            "`/` after other words",
        )),
        c => fail(
            SyntaxError::new(
                input,
                format!("unexpected character `{}`", c.escape_default()),
                "expected a word (letter and number), a comment or the end of the line",
            )
            .spanning(c.len_utf8()),
        ),
    }
}

/// One item of a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Segment<'a> {
    Word(RawWord<'a>),
    Comment(&'a str),
    /// A control character (C0 other than tab, or DEL, or a byte-order mark): meaningless,
    /// skipped with a warning.
    Control(&'a str),
}

/// `control = ? U+0000..U+001F except tab, U+007F, U+FEFF ? ;`
pub(crate) fn is_ignorable_control(c: char) -> bool {
    (c.is_ascii_control() && c != '\t') || c == '\u{feff}'
}

/// A line as read, before offsets are attached.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RawLine<'a> {
    pub(crate) block_delete: bool,
    pub(crate) line_number: Option<RawWord<'a>>,
    pub(crate) percent: bool,
    pub(crate) segments: Vec<Segment<'a>>,
}

/// `line = { blank } , [ "/" ] , { blank } , [ line_number ] , ( percent | { { blank } , segment } ) , { blank } ;`
/// `percent = "%" , { { blank } , ( comment | eol_comment ) } ;`
pub(crate) fn line(input: &str) -> PResult<'_, RawLine<'_>> {
    let (rest, _) = blanks(input)?;
    let (rest, block_delete) = match rest.strip_prefix('/') {
        Some(r) => (r, true),
        None => (rest, false),
    };
    let (mut rest, _) = blanks(rest)?;
    let mut n = None;
    if rest.starts_with(['N', 'n']) {
        let (r, w) = line_number(rest)?;
        n = Some(w);
        rest = r;
    }
    let mut out = RawLine {
        block_delete,
        line_number: n,
        percent: false,
        segments: Vec::new(),
    };
    let (r, _) = blanks(rest)?;
    if let Some(after) = r.strip_prefix('%') {
        out.percent = true;
        rest = after;
    }
    loop {
        let (r, _) = blanks(rest)?;
        if r.is_empty() {
            return Ok((r, out));
        }
        let (r2, seg) = segment(r)?;
        if out.percent && matches!(seg, Segment::Word(_)) {
            return fail(SyntaxError::new(
                r,
                "`%` must stand alone on its line",
                "word after the program delimiter",
            ));
        }
        out.segments.push(seg);
        rest = r2;
    }
}

/// Byte offset of `part` (a subslice) within `whole`.
fn offset_in(whole: &str, part: &str) -> usize {
    (part.as_ptr() as usize).saturating_sub(whole.as_ptr() as usize)
}

/// `program = { line , line_end } , [ line ] ;  line_end = [ "\r" ] , "\n" ;` — the lines
/// read lazily (the interpreter stops at M2 / M30 or a closing `%`, and later lines are not
/// read at all).
pub(crate) fn program<'s>(
    name: &'s str,
    source: &'s str,
) -> impl Iterator<Item = Result<Line, Diagnostic>> + 's {
    source_lines(source).map(move |(number, text)| read_line(name, source, number, text))
}

/// The source split into lines: (1-based number, text without its `\n` / `\r\n`).
pub(crate) fn source_lines(source: &str) -> impl Iterator<Item = (usize, &str)> {
    source
        .split('\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
}

/// Reads one line of `source` (`text` must be a subslice of it) into the syntax tree.
pub(crate) fn read_line(
    name: &str,
    source: &str,
    number: usize,
    text: &str,
) -> Result<Line, Diagnostic> {
    let located = |w: &RawWord| Word {
        letter: w.letter,
        value: w.value,
        offset: offset_in(source, w.text),
        len: w.text.len(),
    };
    match line(text) {
        Ok((_, raw)) => {
            let mut words = Vec::new();
            let mut comments = Vec::new();
            let mut controls = Vec::new();
            for seg in &raw.segments {
                match seg {
                    Segment::Word(w) => words.push(located(w)),
                    Segment::Comment(t) => comments.push(Comment {
                        text: t.to_string(),
                        offset: offset_in(source, t).saturating_sub(1),
                    }),
                    Segment::Control(c) => {
                        let ch = c.chars().next().unwrap_or('\0');
                        controls.push((ch, offset_in(source, c)));
                    }
                }
            }
            Ok(Line {
                number,
                offset: offset_in(source, text),
                block_delete: raw.block_delete,
                line_number: raw.line_number.as_ref().map(located),
                body: if raw.percent {
                    LineBody::Percent
                } else {
                    LineBody::Block(words)
                },
                comments,
                controls,
            })
        }
        Err(nom::Err::Error(e) | nom::Err::Failure(e)) => Err(Diagnostic::at_offset(
            name,
            source,
            offset_in(source, e.at),
            e.span,
            e.message,
            e.label,
        )),
        Err(nom::Err::Incomplete(_)) => Err(Diagnostic::at_offset(
            name,
            source,
            offset_in(source, text) + text.len(),
            0,
            "unexpected end of line",
            "the line ends here",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(text: &str) -> Vec<(char, f64)> {
        let l = read_line("t", text, 1, text).unwrap_or_else(|d| panic!("{d}"));
        l.words().iter().map(|w| (w.letter, w.value)).collect()
    }

    fn err(text: &str) -> Diagnostic {
        read_line("t", text, 1, text).expect_err(text)
    }

    #[test]
    fn word_rule() {
        let table: [(&str, char, f64, &str); 5] = [
            ("x1", 'X', 1.0, ""),
            ("G 0 1", 'G', 1.0, ""),
            ("Y-.5Z", 'Y', -0.5, "Z"),
            ("e2 ", 'E', 2.0, " "),
            ("m30", 'M', 30.0, ""),
        ];
        for (input, letter, value, rest) in table {
            let (r, w) = word(input).unwrap();
            assert_eq!((w.letter, w.value, r), (letter, value, rest), "{input}");
        }
    }

    #[test]
    fn blanks_line_number_and_segment_rules() {
        assert_eq!(blanks(" \t X1"), Ok(("X1", " \t ")));
        assert_eq!(blanks("X1"), Ok(("X1", "")));
        let (rest, n) = line_number("N 1 0G1").unwrap();
        assert_eq!((rest, n.value), ("G1", 10.0));
        assert!(line_number("N-1").is_err());
        assert!(line_number("G1").is_err());
        let table: [(&str, &str); 4] =
            [("(a)X1", "X1"), (";x", ""), ("\u{1}G1", "G1"), ("Y2 ", " ")];
        for (input, rest) in table {
            let (r, _) = segment(input).unwrap();
            assert_eq!(r, rest, "{input:?}");
        }
        assert!(matches!(
            segment("\u{7f}"),
            Ok((_, Segment::Control("\u{7f}")))
        ));
    }

    #[test]
    fn program_rule_numbers_lines_and_strips_crlf() {
        let src = "G1 X1\r\n\r\nG0 Y2";
        let lines: Vec<Line> = program("p", src).map(Result::unwrap).collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[2].number, 3);
        assert_eq!(lines[2].offset, src.find("G0").unwrap());
        assert_eq!(lines[0].words()[1].offset, 3);
        assert_eq!(lines[0].words()[1].len, 2);
    }

    #[test]
    fn comment_rules() {
        assert_eq!(comment("(hi) X1"), Ok((" X1", "hi")));
        assert_eq!(eol_comment("; a (b"), Ok(("", " a (b")));
        assert!(comment("(open").is_err());
        assert!(comment("(a(b))").is_err());
    }

    #[test]
    fn line_rule_table() {
        let table: [(&str, Vec<(char, f64)>); 6] = [
            (
                "G0X +0. 12 34Y 7",
                vec![('G', 0.0), ('X', 0.1234), ('Y', 7.0)],
            ),
            ("X1.5E2", vec![('X', 1.5), ('E', 2.0)]),
            ("n10 g1 x2 (move) ; done", vec![('G', 1.0), ('X', 2.0)]),
            ("/G1X1", vec![('G', 1.0), ('X', 1.0)]),
            ("   ", vec![]),
            (
                "G00G21G17G90",
                vec![('G', 0.0), ('G', 21.0), ('G', 17.0), ('G', 90.0)],
            ),
        ];
        for (input, want) in table {
            assert_eq!(words(input), want, "{input}");
        }
        let l = read_line("t", "/N5 G1", 1, "/N5 G1").unwrap();
        assert!(l.block_delete);
        assert_eq!(l.line_number.map(|w| w.value), Some(5.0));
    }

    #[test]
    fn percent_lines() {
        for text in ["%", " % (start)", "N890 %"] {
            let l = read_line("t", text, 1, text).unwrap();
            assert_eq!(l.body, LineBody::Percent, "{text}");
        }
        assert!(err("% G1").message.contains("stand alone"));
    }

    #[test]
    fn errors_name_what_was_expected() {
        let table = [
            ("G1 X", 5, "expected a number after `X`"),
            ("G1 X1 (oops", 7, "unterminated comment"),
            ("G1 X#1", 5, "parameters"),
            ("#1=2", 1, "parameters"),
            ("G1 X[1+2]", 5, "expressions"),
            ("o100 sub", 1, "O-words"),
            ("G1 N10", 4, "line number"),
            ("G1 X1 $", 7, "unexpected character"),
            ("G1 X--1", 5, "expected a number"),
        ];
        for (text, col, msg) in table {
            let d = err(text);
            assert_eq!(d.location.col, col, "{text}: {d}");
            assert!(d.message.contains(msg), "{text}: {d}");
        }
    }
}
