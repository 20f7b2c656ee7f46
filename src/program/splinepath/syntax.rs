//! Syntax tree of a spline-path program: what each line says. Plain data (no nom types),
//! built by [`super::grammar`], interpreted by [`super::directives`] and [`super::table`].
//!
//! Every `&str` here is a sub-slice of the whole source, so its byte offset (for located
//! diagnostics) is recovered with [`offset_in`].

/// Byte offset of `part` in `source`. Precondition: `part` is a sub-slice of `source` (true of
/// every slice in the syntax tree); anything else is clamped to the source.
pub(crate) fn offset_in(source: &str, part: &str) -> usize {
    let base = source.as_ptr() as usize;
    (part.as_ptr() as usize)
        .saturating_sub(base)
        .min(source.len())
}

/// `@keyword arg arg …`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Directive<'a> {
    /// The whole directive, `@` included.
    pub(crate) text: &'a str,
    pub(crate) keyword: &'a str,
    pub(crate) args: Vec<&'a str>,
}

/// One field of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Field<'a> {
    /// The content (quotes stripped).
    pub(crate) value: &'a str,
    /// The field as written (quotes included).
    pub(crate) raw: &'a str,
    pub(crate) quoted: bool,
}

/// What one line holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Statement<'a> {
    /// Blank or comment only.
    Empty,
    Directive(Directive<'a>),
    /// A header row or a point row: which one is decided by context ([`super::table`]).
    Record(Vec<Field<'a>>),
}

/// A source line: its 1-based number, its text (without the line end) and its statement.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Line<'a> {
    pub(crate) number: usize,
    pub(crate) text: &'a str,
    pub(crate) statement: Statement<'a>,
}
