//! Syntax tree of one G-code source line, as the grammar (`grammars/gcode.ebnf`) reads it.
//!
//! Plain data: no parser types here. Source text is kept as subslices of the whole source
//! (`text`), so any later stage can build a located [`crate::diag::Diagnostic`] from them.

/// One evaluated `letter real_value` word, e.g. `X-1.5`: what the block checks and the
/// interpreter see. The letter is upper-cased.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Word {
    pub(crate) letter: char,
    pub(crate) value: f64,
    /// Byte offset of the letter in the source.
    pub offset: usize,
    /// Byte length of the word (letter through the last character of its value).
    pub len: usize,
}

/// A word as written: its value may be an expression (`X[#1 + 2]`), evaluated when the line
/// runs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WordExpr<'s> {
    pub letter: char,
    pub value: Expr<'s>,
    /// The whole word in the source.
    pub text: &'s str,
}

/// An expression node and the source text it was read from.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Expr<'s> {
    pub kind: ExprKind<'s>,
    pub text: &'s str,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ExprKind<'s> {
    Number(f64),
    /// `#…`: a parameter's value.
    Param(Box<ParamRef<'s>>),
    /// `-value`.
    Neg(Box<Expr<'s>>),
    /// `NAME[expr]`.
    Unary(UnaryFn, Box<Expr<'s>>),
    /// `ATAN[y]/[x]`.
    Atan(Box<Expr<'s>>, Box<Expr<'s>>),
    /// `EXISTS[#<name>]` (the name normalised).
    Exists(String),
    /// `a op₁ b op₂ c …` with every operator of one precedence level, grouped left to right:
    /// `((a op₁ b) op₂ c) …`. A flat list, not a tree, so that a 30,000-term sum is no
    /// 30,000-deep recursion to evaluate or to drop.
    Chain(Box<Expr<'s>>, Vec<(BinOp, Expr<'s>)>),
}

/// A parameter: `#5`, `#[expr]`, `##1` (numbered) or `#<name>` (named; lower case, blanks
/// removed, as LinuxCNC reads it).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ParamRef<'s> {
    Numbered(Expr<'s>),
    Named(String),
}

/// Binary operators in LinuxCNC's precedence levels (higher binds tighter; equal levels
/// group left to right, `**` too).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BinOp {
    Pow,
    Mul,
    Div,
    Mod,
    Add,
    Sub,
    Eq,
    Ne,
    Gt,
    Ge,
    Lt,
    Le,
    And,
    Or,
    Xor,
}

impl BinOp {
    /// LinuxCNC's `precedence()`: 6 `**`, 5 `* / MOD`, 4 `+ -`, 3 comparisons, 2 logic.
    pub(crate) fn precedence(self) -> u8 {
        use BinOp::*;
        match self {
            Pow => 6,
            Mul | Div | Mod => 5,
            Add | Sub => 4,
            Eq | Ne | Gt | Ge | Lt | Le => 3,
            And | Or | Xor => 2,
        }
    }
}

/// The unary functions of the LinuxCNC manual (angles in degrees).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum UnaryFn {
    Abs,
    Acos,
    Asin,
    Cos,
    Exp,
    Fix,
    Fup,
    Round,
    Ln,
    Sin,
    Sqrt,
    Tan,
}

/// One item of a block line.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Item<'s> {
    Word(WordExpr<'s>),
    /// `#p = value`: applied after every value on the line has been read.
    Assign {
        param: ParamRef<'s>,
        value: Expr<'s>,
        text: &'s str,
    },
}

/// An O-word's name: `o100` or `o<name>` (normalised).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(crate) enum OName {
    Number(i64),
    Named(String),
}

impl std::fmt::Display for OName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OName::Number(n) => write!(f, "o{n}"),
            OName::Named(s) => write!(f, "o<{s}>"),
        }
    }
}

/// The O-word statements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum OKind {
    Sub,
    EndSub,
    Call,
    Do,
    While,
    EndWhile,
    If,
    ElseIf,
    Else,
    EndIf,
    Break,
    Continue,
    Return,
    Repeat,
    EndRepeat,
}

impl OKind {
    pub(crate) fn keyword(self) -> &'static str {
        use OKind::*;
        match self {
            Sub => "sub",
            EndSub => "endsub",
            Call => "call",
            Do => "do",
            While => "while",
            EndWhile => "endwhile",
            If => "if",
            ElseIf => "elseif",
            Else => "else",
            EndIf => "endif",
            Break => "break",
            Continue => "continue",
            Return => "return",
            Repeat => "repeat",
            EndRepeat => "endrepeat",
        }
    }
}

/// `o… keyword [expr]…`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct OWord<'s> {
    pub name: OName,
    pub kind: OKind,
    /// Bracketed arguments (call), the condition (while, if, elseif, do-while), the count
    /// (repeat) or the value (endsub, return).
    pub args: Vec<Expr<'s>>,
    /// From `o` through the keyword.
    pub text: &'s str,
}

/// What a line holds.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum LineBody<'s> {
    /// Words, parameter settings and comments (possibly none: a blank or comment-only line).
    Block(Vec<Item<'s>>),
    /// A `%` program delimiter.
    Percent,
    /// An O-word statement (control flow).
    OWord(OWord<'s>),
}

/// A `( ... )` or `; ...` comment; `text` excludes the delimiters.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Comment {
    pub(crate) text: String,
    pub(crate) offset: usize,
}

/// One source line.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Line<'s> {
    /// 1-based line number in the file.
    pub(crate) number: usize,
    /// Byte offset where the line starts.
    pub(crate) offset: usize,
    /// The line began with `/` (block delete).
    pub(crate) block_delete: bool,
    /// The `N` word, if any.
    pub line_number: Option<Word>,
    pub body: LineBody<'s>,
    pub comments: Vec<Comment>,
    /// Skipped control characters and their byte offsets.
    pub(crate) controls: Vec<(char, usize)>,
}
