//! The line-level grammar (nom). One function per rule of `grammars/gcode.ebnf`, named after
//! it; each quotes its rule. Errors are [`SyntaxError`]s carrying what was expected; they are
//! turned into located [`Diagnostic`]s here and nom's own error kinds never reach the user.

use super::grammar_base::{PResult, SyntaxError, blanks, fail};
use super::grammar_expr::{expression, name, parameter, value};
use super::number::real_value;
use super::syntax::{Comment, Expr, Item, Line, LineBody, OKind, OName, OWord, Word, WordExpr};
use crate::diag::Diagnostic;
use nom::Parser;
use nom::bytes::complete::take_while;
use nom::character::complete::satisfy;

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

/// `word = letter , value ;  letter = ? "A".."Z" | "a".."z" ? ;`
pub(crate) fn word(input: &str) -> PResult<'_, WordExpr<'_>> {
    let (rest, letter) = satisfy(|c: char| c.is_ascii_alphabetic()).parse(input)?;
    let letter = letter.to_ascii_uppercase();
    match value(rest) {
        Ok((after, value)) => Ok((
            after,
            WordExpr {
                letter,
                value,
                text: &input[..input.len() - after.len()],
            },
        )),
        Err(nom::Err::Error(e)) => fail(SyntaxError::new(
            e.at,
            format!("expected a number after `{letter}`"),
            "expected a number, `[expression]` or `#parameter` here",
        )),
        Err(e) => Err(e),
    }
}

/// `assignment = parameter , "=" , value ;` — e.g. `#1 = [#2 + 1]`, `#<depth> = -2`.
pub(crate) fn assignment(input: &str) -> PResult<'_, Item<'_>> {
    let (rest, param) = parameter(input)?;
    let (rest, _) = blanks(rest)?;
    let Some(rest) = rest.strip_prefix('=') else {
        return fail(SyntaxError::new(
            rest,
            "a parameter on its own must be set: expected `=`",
            "expected `= value`",
        ));
    };
    let (rest, value) = value(rest).map_err(|e| match e {
        nom::Err::Error(e) => nom::Err::Failure(SyntaxError::new(
            e.at,
            "expected a value after `=`",
            "expected a number, `[expression]` or `#parameter`",
        )),
        other => other,
    })?;
    Ok((
        rest,
        Item::Assign {
            param,
            value,
            text: &input[..input.len() - rest.len()],
        },
    ))
}

/// `line_number = "N" , real_value ;` (a non-negative number): its value and text.
pub(crate) fn line_number(input: &str) -> PResult<'_, (f64, &str)> {
    let (rest, _) = satisfy(|c: char| c == 'N' || c == 'n').parse(input)?;
    let (rest, v) = real_value(rest).map_err(|_| {
        nom::Err::Failure(SyntaxError::new(
            rest,
            "expected a number after `N`",
            "expected a number here",
        ))
    })?;
    if v < 0.0 {
        return fail(SyntaxError::new(
            input,
            "negative line number",
            "expected `N` followed by a non-negative number",
        ));
    }
    Ok((rest, (v, &input[..input.len() - rest.len()])))
}

/// `o_word = "O" , o_name , o_keyword , { expression } ;  o_name = digits | name ;`
/// `o_keyword = "sub" | "endsub" | "call" | "do" | "while" | "endwhile" | "if" | "elseif"
///            | "else" | "endif" | "break" | "continue" | "return" | "repeat" | "endrepeat" ;`
pub(crate) fn o_word(input: &str) -> PResult<'_, OWord<'_>> {
    let (rest, _) = satisfy(|c: char| c == 'O' || c == 'o').parse(input)?;
    let (rest, _) = blanks(rest)?;
    let (rest, o_name) = o_name(rest)?;
    let (rest, _) = blanks(rest)?;
    let (after, keyword) = take_while(|c: char| c.is_ascii_alphabetic()).parse(rest)?;
    let Some(kind) = o_keyword(keyword) else {
        return fail(
            SyntaxError::new(
                rest,
                if keyword.is_empty() {
                    "expected an O-word keyword".to_string()
                } else {
                    format!("unknown O-word keyword `{keyword}`")
                },
                "expected sub, endsub, call, do, while, endwhile, if, elseif, else, endif, \
                 break, continue, return, repeat or endrepeat",
            )
            .spanning(keyword.len()),
        );
    };
    let text = &input[..input.len() - after.len()];
    let mut args: Vec<Expr> = Vec::new();
    let mut rest = after;
    loop {
        let (r, _) = blanks(rest)?;
        if !r.starts_with('[') {
            rest = r;
            break;
        }
        let (r, e) = expression(r)?;
        args.push(e);
        rest = r;
    }
    Ok((
        rest,
        OWord {
            name: o_name,
            kind,
            args,
            text,
        },
    ))
}

/// `o_name = digits | name ;` — `o100`, `o<Drill Hole>` (blanks removed, lower case).
pub(crate) fn o_name(input: &str) -> PResult<'_, OName> {
    if input.starts_with('<') {
        let (r, n) = name(input)?;
        return Ok((r, OName::Named(n)));
    }
    match real_value(input) {
        Ok((r, v)) if v >= 0.0 && v.fract() == 0.0 && v < 1e12 => Ok((r, OName::Number(v as i64))),
        _ => fail(SyntaxError::new(
            input,
            "expected an O-word number or `<name>` after `O`",
            "O-word name",
        )),
    }
}

/// `o_keyword = "sub" | "endsub" | … | "endrepeat" ;` (any case): the statement it names.
fn o_keyword(word: &str) -> Option<OKind> {
    use OKind::*;
    [
        Sub, EndSub, Call, Do, While, EndWhile, If, ElseIf, Else, EndIf, Break, Continue, Return,
        Repeat, EndRepeat,
    ]
    .into_iter()
    .find(|k| k.keyword().eq_ignore_ascii_case(word))
}

/// `segment = word | assignment | comment | eol_comment | control ;` (blanks between
/// segments are skipped by `line`).
pub(crate) fn segment(input: &str) -> PResult<'_, Segment<'_>> {
    let Some(c) = input.chars().next() else {
        return Err(nom::Err::Error(SyntaxError::new(input, "", "")));
    };
    match c {
        '(' => comment(input).map(|(r, t)| (r, Segment::Comment(t))),
        ';' => eol_comment(input).map(|(r, t)| (r, Segment::Comment(t))),
        'O' | 'o' => fail(SyntaxError::new(
            input,
            "an O-word must begin its line (after an optional `N` number)",
            "O-word after other words",
        )),
        'N' | 'n' => fail(SyntaxError::new(
            input,
            "a line number `N` must begin the line",
            "line number after other words",
        )),
        c if c.is_ascii_alphabetic() => word(input).map(|(r, w)| (r, Segment::Item(Item::Word(w)))),
        '#' => assignment(input).map(|(r, a)| (r, Segment::Item(a))),
        '[' => fail(SyntaxError::new(
            input,
            "an expression must follow a letter or `=`",
            "expression with nothing to use it",
        )),
        ']' => fail(SyntaxError::new(
            input,
            "unbalanced `]`: no `[` to close",
            "stray `]`",
        )),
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
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Segment<'a> {
    Item(Item<'a>),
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
    pub block_delete: bool,
    pub line_number: Option<(f64, &'a str)>,
    pub percent: bool,
    pub o_word: Option<OWord<'a>>,
    pub segments: Vec<Segment<'a>>,
}

/// `line = { blank } , [ "/" ] , { blank } , [ line_number ] , { blank } ,
///         ( percent | o_word , { { blank } , comment_segment } | { { blank } , segment } ) ,
///         { blank } ;`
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
        o_word: None,
        segments: Vec::new(),
    };
    let (r, _) = blanks(rest)?;
    if let Some(after) = r.strip_prefix('%') {
        out.percent = true;
        rest = after;
    } else if r.starts_with(['O', 'o']) {
        let (after, o) = o_word(r)?;
        out.o_word = Some(o);
        rest = after;
    }
    loop {
        let (r, _) = blanks(rest)?;
        if r.is_empty() {
            return Ok((r, out));
        }
        let (r2, seg) = segment(r)?;
        if out.percent && matches!(seg, Segment::Item(_)) {
            return fail(SyntaxError::new(
                r,
                "`%` must stand alone on its line",
                "word after the program delimiter",
            ));
        }
        if out.o_word.is_some() && matches!(seg, Segment::Item(_)) {
            return fail(SyntaxError::new(
                r,
                "an O-word line holds nothing else (except comments)",
                "word after the O-word",
            ));
        }
        out.segments.push(seg);
        rest = r2;
    }
}

/// Byte offset of `part` (a subslice) within `whole`.
pub(crate) fn offset_in(whole: &str, part: &str) -> usize {
    (part.as_ptr() as usize).saturating_sub(whole.as_ptr() as usize)
}

/// `program = { line , line_end } , [ line ] ;  line_end = [ "\r" ] , "\n" ;` — the lines
/// read lazily (the interpreter stops at M2 / M30 or a closing `%`, and later lines are not
/// read at all).
#[cfg(test)]
pub(crate) fn program<'s>(
    name: &'s str,
    source: &'s str,
) -> impl Iterator<Item = Result<Line<'s>, Diagnostic>> + 's {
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
pub(crate) fn read_line<'s>(
    name: &str,
    source: &'s str,
    number: usize,
    text: &'s str,
) -> Result<Line<'s>, Diagnostic> {
    match line(text) {
        Ok((_, raw)) => {
            let mut items = Vec::new();
            let mut comments = Vec::new();
            let mut controls = Vec::new();
            for seg in raw.segments {
                match seg {
                    Segment::Item(item) => items.push(item),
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
            let body = match (raw.percent, raw.o_word) {
                (true, _) => LineBody::Percent,
                (false, Some(o)) => LineBody::OWord(o),
                (false, None) => LineBody::Block(items),
            };
            Ok(Line {
                number,
                offset: offset_in(source, text),
                block_delete: raw.block_delete,
                line_number: raw.line_number.map(|(value, t)| Word {
                    letter: 'N',
                    value,
                    offset: offset_in(source, t),
                    len: t.len(),
                }),
                body,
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

    use crate::program::gcode::syntax::ExprKind;

    fn number(e: &Expr) -> f64 {
        match e.kind {
            ExprKind::Number(v) => v,
            _ => panic!("{e:?} is not a number"),
        }
    }

    /// (letter, value, offset, len) of a line's numeric words.
    fn located(l: &Line) -> Vec<(char, f64, usize, usize)> {
        let LineBody::Block(items) = &l.body else {
            return vec![];
        };
        items
            .iter()
            .filter_map(|i| match i {
                Item::Word(w) => Some((
                    w.letter,
                    number(&w.value),
                    w.text.as_ptr() as usize,
                    w.text.len(),
                )),
                _ => None,
            })
            .collect()
    }

    fn words(text: &str) -> Vec<(char, f64)> {
        let l = read_line("t", text, 1, text).unwrap_or_else(|d| panic!("{d}"));
        located(&l).into_iter().map(|(c, v, _, _)| (c, v)).collect()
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
            assert_eq!(
                (w.letter, number(&w.value), r),
                (letter, value, rest),
                "{input}"
            );
        }
    }

    #[test]
    fn blanks_line_number_and_segment_rules() {
        assert_eq!(blanks(" \t X1"), Ok(("X1", " \t ")));
        assert_eq!(blanks("X1"), Ok(("X1", "")));
        let (rest, n) = line_number("N 1 0G1").unwrap();
        assert_eq!((rest, n.0), ("G1", 10.0));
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
        let w = located(&lines[0]);
        assert_eq!(w[1].2 - src.as_ptr() as usize, 3);
        assert_eq!(w[1].3, 2);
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
            ("G1 X[1+2", 5, "unbalanced `[`"),
            ("G1 X1]", 6, "unbalanced `]`"),
            ("#1", 3, "expected `=`"),
            ("#1=", 4, "expected a value after `=`"),
            ("o100 foo", 6, "unknown O-word keyword"),
            ("G1 X1 o100 sub", 7, "O-word must begin"),
            ("o100 sub G1", 10, "holds nothing else"),
            ("G1 XFOO[1]", 5, "unknown function `FOO`"),
            ("G1 X[1 = 2]", 8, "compare with EQ"),
            ("G1 XATAN[1]", 12, "ATAN needs two arguments"),
            ("G1 X[1 + ]", 10, "expected a value"),
            ("G1 N10", 4, "line number"),
            ("G1 X1 $", 7, "unexpected character"),
            ("G1 X*1", 5, "expected a number"),
        ];
        for (text, col, msg) in table {
            let d = err(text);
            assert_eq!(d.location.col, col, "{text}: {d}");
            assert!(d.message.contains(msg), "{text}: {d}");
        }
    }
}
