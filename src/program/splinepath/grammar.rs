//! nom parser of `grammars/splinepath.ebnf`, one function per rule, named after it.
//!
//! Errors are [`SyntaxError`]s (a position, a message, a label); nom's own error kinds never
//! leave this module. Rules that cannot be backtracked out of (an unterminated quote, an empty
//! field after a comma, junk before the line end) fail with `nom::Err::Failure`.

use super::syntax::{Directive, Field, Line, Statement};
use nom::branch::alt;
use nom::bytes::complete::{tag, take_while, take_while1};
use nom::character::complete::{char, digit1, one_of, satisfy};
use nom::combinator::{eof, opt, recognize};
use nom::error::{ErrorKind, ParseError};
use nom::{IResult, Parser};

/// Where and why parsing stopped. `at` is the unparsed rest of the source.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct SyntaxError<'a> {
    pub(crate) at: &'a str,
    /// Bytes to highlight (0: a caret at `at`).
    pub(crate) len: usize,
    pub(crate) message: String,
    pub(crate) label: &'static str,
}

impl<'a> ParseError<&'a str> for SyntaxError<'a> {
    fn from_error_kind(input: &'a str, _kind: ErrorKind) -> Self {
        SyntaxError {
            at: input,
            len: 0,
            message: "unexpected input".into(),
            label: "here",
        }
    }

    fn append(_input: &'a str, _kind: ErrorKind, other: Self) -> Self {
        other
    }
}

pub(crate) type PResult<'a, T> = IResult<&'a str, T, SyntaxError<'a>>;

fn failure<'a, T>(
    at: &'a str,
    len: usize,
    message: impl Into<String>,
    label: &'static str,
) -> PResult<'a, T> {
    Err(nom::Err::Failure(SyntaxError {
        at,
        len,
        message: message.into(),
        label,
    }))
}

fn is_blank(c: char) -> bool {
    c == ' ' || c == '\t'
}

fn is_line_break(c: char) -> bool {
    c == '\r' || c == '\n'
}

/// `program = { line } ;` — the whole source as lines.
pub(crate) fn program(source: &str) -> Result<Vec<Line<'_>>, SyntaxError<'_>> {
    let mut rest = source;
    let mut lines = Vec::new();
    while !rest.is_empty() {
        match line(rest) {
            Ok((next, (text, statement))) => {
                lines.push(Line {
                    number: lines.len() + 1,
                    text,
                    statement,
                });
                rest = next;
            }
            Err(nom::Err::Error(e) | nom::Err::Failure(e)) => return Err(e),
            Err(nom::Err::Incomplete(_)) => {
                return Err(SyntaxError::from_error_kind(rest, ErrorKind::Eof));
            }
        }
    }
    Ok(lines)
}

/// `line = [ blanks ] [ statement ] [ blanks ] [ comment ] line_end ;`
/// Returns the line's text (without its line end) and its statement.
pub(crate) fn line(input: &str) -> PResult<'_, (&str, Statement<'_>)> {
    let (rest, _) = opt(blanks).parse(input)?;
    let (rest, statement) = opt(statement).parse(rest)?;
    let (rest, _) = opt(blanks).parse(rest)?;
    let (rest, _) = opt(comment).parse(rest)?;
    let text_len = input.len() - rest.len();
    match line_end(rest) {
        Ok((after, _)) => Ok((
            after,
            (&input[..text_len], statement.unwrap_or(Statement::Empty)),
        )),
        Err(_) => {
            let c = rest.chars().next().unwrap_or(' ');
            let message = if c == '\r' {
                "carriage return not followed by a line feed".to_string()
            } else {
                format!("unexpected `{c}`")
            };
            failure(
                rest,
                c.len_utf8(),
                message,
                "expected a separator (`,`, space, tab), a `#` comment or the end of the line",
            )
        }
    }
}

/// `statement = directive | record ;`
pub(crate) fn statement(input: &str) -> PResult<'_, Statement<'_>> {
    alt((
        directive.map(Statement::Directive),
        record.map(Statement::Record),
    ))
    .parse(input)
}

/// `line_end = [ "\r" ] "\n" | end_of_input ;`
pub(crate) fn line_end(input: &str) -> PResult<'_, &str> {
    alt((tag("\r\n"), tag("\n"), eof)).parse(input)
}

/// `blanks = blank , { blank } ;`
pub(crate) fn blanks(input: &str) -> PResult<'_, &str> {
    take_while1(is_blank).parse(input)
}

/// `comment = "#" , { any_char - line_break } ;`
pub(crate) fn comment(input: &str) -> PResult<'_, &str> {
    recognize((char('#'), take_while(|c| !is_line_break(c)))).parse(input)
}

/// `directive = "@" , keyword , { blanks , argument } ;`
pub(crate) fn directive(input: &str) -> PResult<'_, Directive<'_>> {
    let (rest, _) = char('@').parse(input)?;
    let Ok((mut rest, keyword)) = keyword(rest) else {
        return failure(
            rest,
            0,
            "expected a directive name after `@`",
            "a letter must follow `@`, e.g. `@units um`",
        );
    };
    let mut args = Vec::new();
    while let Ok((next, arg)) = (blanks, argument).map(|(_, a)| a).parse(rest) {
        args.push(arg);
        rest = next;
    }
    let text = &input[..input.len() - rest.len()];
    Ok((
        rest,
        Directive {
            text,
            keyword,
            args,
        },
    ))
}

/// `keyword = letter , { letter | digit | "-" | "_" } ;`
pub(crate) fn keyword(input: &str) -> PResult<'_, &str> {
    recognize((
        satisfy(|c| c.is_ascii_alphabetic()),
        take_while(|c: char| c.is_ascii_alphanumeric() || c == '-' || c == '_'),
    ))
    .parse(input)
}

/// `argument = token ;`
pub(crate) fn argument(input: &str) -> PResult<'_, &str> {
    token(input)
}

/// `record = field , { separator , field } ;`
pub(crate) fn record(input: &str) -> PResult<'_, Vec<Field<'_>>> {
    let (mut rest, first) = field(input)?;
    let mut fields = vec![first];
    while let Ok((after_sep, sep)) = separator(rest) {
        match field(after_sep) {
            Ok((next, f)) => {
                fields.push(f);
                rest = next;
            }
            Err(nom::Err::Failure(e)) => return Err(nom::Err::Failure(e)),
            Err(_) if sep.contains(',') => {
                let comma = &rest[rest.find(',').unwrap_or(0)..];
                return failure(comma, 1, "empty field", "expected a field after this `,`");
            }
            // Trailing blanks before a comment or the line end.
            Err(_) => break,
        }
    }
    Ok((rest, fields))
}

/// `separator = [ blanks ] , "," , [ blanks ] | blanks ;`
pub(crate) fn separator(input: &str) -> PResult<'_, &str> {
    alt((recognize((opt(blanks), char(','), opt(blanks))), blanks)).parse(input)
}

/// `field = quoted | token ;`
pub(crate) fn field(input: &str) -> PResult<'_, Field<'_>> {
    if input.starts_with('"') {
        let (rest, value) = quoted(input)?;
        let raw = &input[..input.len() - rest.len()];
        return Ok((
            rest,
            Field {
                value,
                raw,
                quoted: true,
            },
        ));
    }
    let (rest, value) = token(input)?;
    Ok((
        rest,
        Field {
            value,
            raw: value,
            quoted: false,
        },
    ))
}

/// `quoted = '"' , { any_char - ( '"' | line_break ) } , '"' ;` — returns the content.
pub(crate) fn quoted(input: &str) -> PResult<'_, &str> {
    let (rest, _) = char('"').parse(input)?;
    let (rest, content) = take_while(|c| c != '"' && !is_line_break(c)).parse(rest)?;
    match char::<_, SyntaxError>('"').parse(rest) {
        Ok((rest, _)) => Ok((rest, content)),
        Err(_) => failure(
            input,
            1,
            "unterminated quoted field",
            "this quote is never closed",
        ),
    }
}

/// `token = token_char , { token_char } ;`
/// `token_char = any_char - ( blank | "," | "#" | '"' | line_break ) ;`
pub(crate) fn token(input: &str) -> PResult<'_, &str> {
    take_while1(|c: char| !is_blank(c) && !is_line_break(c) && !",#\"".contains(c)).parse(input)
}

/// `column_name = letter , { letter | digit | "_" | "-" | "." } ;`
pub(crate) fn column_name(input: &str) -> PResult<'_, &str> {
    recognize((
        satisfy(|c| c.is_ascii_alphabetic()),
        take_while(|c: char| c.is_ascii_alphanumeric() || "_-.".contains(c)),
    ))
    .parse(input)
}

/// `number = [ sign ] , ( digits , [ "." , [ digits ] ] | "." , digits ) , [ exponent ] ;`
/// Recognises the text; [`number_value`] converts a whole field.
pub(crate) fn number(input: &str) -> PResult<'_, &str> {
    recognize((
        opt(sign),
        alt((
            recognize((digit1, opt((char('.'), opt(digit1))))),
            recognize((char('.'), digit1)),
        )),
        opt(exponent),
    ))
    .parse(input)
}

/// `exponent = ( "e" | "E" ) , [ sign ] , digits ;`
pub(crate) fn exponent(input: &str) -> PResult<'_, &str> {
    recognize((one_of("eE"), opt(sign), digit1)).parse(input)
}

/// `sign = "+" | "-" ;`
pub(crate) fn sign(input: &str) -> PResult<'_, char> {
    one_of("+-").parse(input)
}

/// A whole field as a finite number, or why not.
pub(crate) fn number_value(text: &str) -> Result<f64, &'static str> {
    match number(text) {
        Ok(("", digits)) => match digits.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err("number out of range"),
        },
        _ => Err("bad number"),
    }
}

/// Whether a whole field is a column name.
pub(crate) fn is_column_name(text: &str) -> bool {
    matches!(column_name(text), Ok(("", _)))
}

#[cfg(test)]
#[path = "grammar_tests.rs"]
mod tests;
