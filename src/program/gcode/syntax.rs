//! Syntax tree of one G-code source line, as the grammar (`grammars/gcode.ebnf`) reads it.
//!
//! Plain data: no parser types here. Offsets are byte offsets into the whole source so any
//! later stage can build a located [`crate::diag::Diagnostic`] from them.

/// One `letter real_value` word, e.g. `X-1.5`. The letter is upper-cased.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Word {
    pub(crate) letter: char,
    pub(crate) value: f64,
    /// Byte offset of the letter in the source.
    pub(crate) offset: usize,
    /// Byte length of the word (letter through the last character of the number).
    pub(crate) len: usize,
}

/// A `( ... )` or `; ...` comment; `text` excludes the delimiters.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Comment {
    pub(crate) text: String,
    pub(crate) offset: usize,
}

/// What a line holds.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum LineBody {
    /// Words and comments (possibly none: a blank or comment-only line).
    Block(Vec<Word>),
    /// A `%` program delimiter.
    Percent,
}

/// One source line.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Line {
    /// 1-based line number in the file.
    pub(crate) number: usize,
    /// Byte offset where the line starts.
    pub(crate) offset: usize,
    /// The line began with `/` (block delete).
    pub(crate) block_delete: bool,
    /// The `N` word, if any.
    pub(crate) line_number: Option<Word>,
    pub(crate) body: LineBody,
    pub(crate) comments: Vec<Comment>,
    /// Skipped control characters and their byte offsets.
    pub(crate) controls: Vec<(char, usize)>,
}

impl Line {
    /// The line's words (empty for `%` lines).
    pub(crate) fn words(&self) -> &[Word] {
        match &self.body {
            LineBody::Block(words) => words,
            LineBody::Percent => &[],
        }
    }
}
