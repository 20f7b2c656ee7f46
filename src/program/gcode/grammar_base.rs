//! What the G-code rule files (`number`, `grammar`, `grammar_expr`) share: the syntax error
//! with what was expected, the result type of every rule, and the `blank` rule.

use nom::bytes::complete::take_while;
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

    pub(super) fn spanning(mut self, bytes: usize) -> Self {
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

pub(super) fn fail<T>(e: SyntaxError<'_>) -> PResult<'_, T> {
    Err(nom::Err::Failure(e))
}

/// `blank = " " | "\t" ;` — any run of them (possibly empty).
pub(crate) fn blanks(input: &str) -> PResult<'_, &str> {
    take_while(|c| c == ' ' || c == '\t').parse(input)
}
