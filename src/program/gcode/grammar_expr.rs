//! The expression rules of `grammars/gcode.ebnf` (nom): values, bracketed expressions,
//! parameters, unary functions and binary operators. One function per rule, named after it;
//! each quotes its rule. Blanks may stand between any two tokens (LinuxCNC removes them).

use super::grammar_base::{PResult, SyntaxError, blanks, fail};
use super::number::real_value;
use super::syntax::{BinOp, Expr, ExprKind, ParamRef, UnaryFn};
use nom::Parser;
use nom::bytes::complete::{tag, tag_no_case, take_while1};

/// The text from `start` up to `rest` (both subslices of one string, `rest` inside `start`).
fn consumed<'a>(start: &'a str, rest: &'a str) -> &'a str {
    &start[..start.len() - rest.len()]
}

fn expr<'a>(kind: ExprKind<'a>, start: &'a str, rest: &'a str) -> Expr<'a> {
    Expr {
        kind,
        text: consumed(start, rest),
    }
}

/// `value = expression | parameter | unary_call | sign , value | real_value ;` — a sign
/// followed by a digit or `.` belongs to the number.
pub(crate) fn value(input: &str) -> PResult<'_, Expr<'_>> {
    let (start, _) = blanks(input)?;
    let Some(_depth) = Nesting::enter() else {
        return fail(SyntaxError::new(
            start,
            format!("{NESTED_TOO_DEEPLY} ({MAX_NESTING} levels at most)"),
            "too deeply nested (brackets, functions, signs and `#` each add a level)",
        ));
    };
    let Some(c) = start.chars().next() else {
        return Err(nom::Err::Error(SyntaxError::new(
            start,
            "expected a value",
            "expected a number, `[expression]`, `#parameter` or a function",
        )));
    };
    match c {
        '[' => expression(start),
        '#' => {
            let (rest, p) = parameter(start)?;
            Ok((rest, expr(ExprKind::Param(Box::new(p)), start, rest)))
        }
        '+' | '-' if !sign_starts_number(&start[1..]) => {
            let (rest, v) = value(&start[1..])?;
            let kind = if c == '-' {
                ExprKind::Neg(Box::new(v))
            } else {
                v.kind
            };
            Ok((rest, expr(kind, start, rest)))
        }
        c if c.is_ascii_alphabetic() => unary_call(start),
        _ => {
            let (rest, v) = real_value(start)?;
            Ok((rest, expr(ExprKind::Number(v), start, rest)))
        }
    }
}

/// The deepest nesting of values in one another that [`value`] reads: brackets, function
/// calls, signs and `#` each add a level, a chain of operators does not. Reading, evaluating
/// and dropping an expression recurse once per level, so this bounds their stack use.
/// LinuxCNC bounds it by its line length (255 characters, "Command too long"): at most
/// 127 levels of `[`, about 250 of signs; every program it reads is within this cap.
pub(crate) const MAX_NESTING: usize = 256;

const NESTED_TOO_DEEPLY: &str = "expression nested too deeply";

thread_local! {
    /// The levels of [`value`] being read on this thread.
    static NESTING: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// One level of [`value`] being read; leaving it (however the rule returns) frees the level.
struct Nesting;

impl Nesting {
    fn enter() -> Option<Nesting> {
        NESTING.with(|n| {
            // MAX_NESTING levels around the innermost value.
            (n.get() <= MAX_NESTING).then(|| {
                n.set(n.get() + 1);
                Nesting
            })
        })
    }
}

impl Drop for Nesting {
    fn drop(&mut self) {
        NESTING.with(|n| n.set(n.get() - 1));
    }
}

/// A sign is part of a number when a digit or `.` follows it (blanks skipped).
fn sign_starts_number(after_sign: &str) -> bool {
    after_sign
        .trim_start_matches([' ', '\t'])
        .starts_with(|c: char| c.is_ascii_digit() || c == '.')
}

/// `expression = "[" , value , { binary_operator , value } , "]" ;` — operators bind by
/// [`BinOp::precedence`], equal levels left to right (LinuxCNC's operator-stack algorithm).
pub(crate) fn expression(input: &str) -> PResult<'_, Expr<'_>> {
    let (rest, _) = tag("[").parse(input)?;
    let (mut rest, first) = first_operand(input, rest)?;
    let mut values = vec![first];
    let mut operators: Vec<BinOp> = Vec::new();
    loop {
        let (r, _) = blanks(rest)?;
        if let Some(after) = r.strip_prefix(']') {
            while !operators.is_empty() {
                reduce_top(&mut values, &mut operators, input);
            }
            let inner = values.pop().expect("one value is left");
            return Ok((after, expr(inner.kind, input, after)));
        }
        let Ok((r, op)) = binary_operator(r) else {
            return fail(if r.is_empty() {
                unclosed(input)
            } else if r.starts_with('=') {
                SyntaxError::new(
                    r,
                    "`=` is not an operator: compare with EQ",
                    "not an operator",
                )
            } else {
                SyntaxError::new(
                    r,
                    "expected an operator or `]` to close the `[`",
                    "not an operator",
                )
            });
        };
        let (r, v) = value(r).map_err(|e| match e {
            nom::Err::Error(e) => nom::Err::Failure(SyntaxError::new(
                e.at,
                "expected a value after the operator",
                "expected a number, `[expression]`, `#parameter` or a function",
            )),
            other => other,
        })?;
        while operators
            .last()
            .is_some_and(|top| top.precedence() >= op.precedence())
        {
            reduce_top(&mut values, &mut operators, input);
        }
        operators.push(op);
        values.push(v);
        rest = r;
    }
}

fn unclosed(open: &str) -> SyntaxError<'_> {
    SyntaxError::new(
        open,
        "unbalanced `[`: the expression is not closed",
        "expected `]` before the end of the line",
    )
    .spanning(open.len())
}

fn first_operand<'a>(open: &'a str, rest: &'a str) -> PResult<'a, Expr<'a>> {
    let (r, _) = blanks(rest)?;
    if r.is_empty() {
        return fail(unclosed(open));
    }
    value(r).map_err(to_failure)
}

/// Inside brackets a missing value is a hard error, not an alternative to try.
fn to_failure(e: nom::Err<SyntaxError<'_>>) -> nom::Err<SyntaxError<'_>> {
    match e {
        nom::Err::Error(e) => nom::Err::Failure(e),
        other => other,
    }
}

/// Combines the last two values with the top operator; the node's text spans both. A left
/// value that is a chain of the operator's level grows by one link (`a - b - c` is one
/// [`ExprKind::Chain`], not a tree as deep as it is long).
fn reduce_top<'a>(values: &mut Vec<Expr<'a>>, operators: &mut Vec<BinOp>, open: &'a str) {
    let right = values.pop().expect("two values per operator");
    let left = values.pop().expect("two values per operator");
    let op = operators.pop().expect("an operator");
    let text = span(open, left.text, right.text);
    let kind = match left.kind {
        ExprKind::Chain(first, mut links) if links[0].0.precedence() == op.precedence() => {
            links.push((op, right));
            ExprKind::Chain(first, links)
        }
        kind => {
            let left = Expr {
                kind,
                text: left.text,
            };
            ExprKind::Chain(Box::new(left), vec![(op, right)])
        }
    };
    values.push(Expr { text, kind });
}

/// The text of `base` from the start of `from` to the end of `to` (both inside `base`).
pub(crate) fn span<'a>(base: &'a str, from: &str, to: &str) -> &'a str {
    let origin = base.as_ptr() as usize;
    let lo = from.as_ptr() as usize - origin;
    let hi = to.as_ptr() as usize + to.len() - origin;
    &base[lo..hi]
}

/// `binary_operator = "**" | "*" | "/" | "MOD" | "+" | "-" | "EQ" | "NE" | "GT" | "GE" | "LT"
/// | "LE" | "AND" | "OR" | "XOR" ;` (keywords in any case).
pub(crate) fn binary_operator(input: &str) -> PResult<'_, BinOp> {
    let table: [(&str, BinOp); 15] = [
        ("**", BinOp::Pow),
        ("*", BinOp::Mul),
        ("/", BinOp::Div),
        ("+", BinOp::Add),
        ("-", BinOp::Sub),
        ("MOD", BinOp::Mod),
        ("EQ", BinOp::Eq),
        ("NE", BinOp::Ne),
        ("GT", BinOp::Gt),
        ("GE", BinOp::Ge),
        ("LT", BinOp::Lt),
        ("LE", BinOp::Le),
        ("AND", BinOp::And),
        ("OR", BinOp::Or),
        ("XOR", BinOp::Xor),
    ];
    for (text, op) in table {
        if let Ok((rest, _)) = tag_no_case::<_, _, SyntaxError>(text).parse(input) {
            return Ok((rest, op));
        }
    }
    Err(nom::Err::Error(SyntaxError::new(
        input,
        "expected an operator",
        "",
    )))
}

/// `parameter = "#" , ( "<" , name , ">" | value ) ;` — `#<name>` named, `#5`, `#[1+2]`,
/// `##1` numbered.
pub(crate) fn parameter(input: &str) -> PResult<'_, ParamRef<'_>> {
    let (rest, _) = tag("#").parse(input)?;
    let (rest, _) = blanks(rest)?;
    if rest.starts_with('<') {
        let (rest, name) = name(rest)?;
        return Ok((rest, ParamRef::Named(name)));
    }
    match value(rest) {
        Ok((r, index)) => Ok((r, ParamRef::Numbered(index))),
        Err(nom::Err::Failure(e)) if e.message.starts_with(NESTED_TOO_DEEPLY) => {
            Err(nom::Err::Failure(e))
        }
        Err(_) => fail(SyntaxError::new(
            rest,
            "expected a parameter number or `<name>` after `#`",
            "not a parameter",
        )),
    }
}

/// `name = "<" , name_char , { name_char } , ">" ;` — blanks removed, lower-cased (LinuxCNC).
pub(crate) fn name(input: &str) -> PResult<'_, String> {
    let (rest, _) = tag("<").parse(input)?;
    let Some(close) = rest.find('>') else {
        return fail(
            SyntaxError::new(input, "unterminated name", "expected `>` to close the name")
                .spanning(input.len()),
        );
    };
    let name: String = rest[..close]
        .chars()
        .filter(|c| !c.is_whitespace())
        .flat_map(char::to_lowercase)
        .collect();
    if name.is_empty() || name.contains(['<', '#', '[', ']']) {
        return fail(
            SyntaxError::new(input, "bad name", "expected `<letters, digits or _>`")
                .spanning(close + 2),
        );
    }
    Ok((&rest[close + 1..], name))
}

/// `unary_call = function , expression | "ATAN" , expression , "/" , expression
///             | "EXISTS" , "[" , "#" , name , "]" ;`
pub(crate) fn unary_call(input: &str) -> PResult<'_, Expr<'_>> {
    let (after_name, word) =
        take_while1::<_, _, SyntaxError>(|c: char| c.is_ascii_alphabetic()).parse(input)?;
    let upper = word.to_ascii_uppercase();
    let (r, _) = blanks(after_name)?;
    if !r.starts_with('[') {
        return Err(nom::Err::Error(SyntaxError::new(
            input,
            "expected a number",
            "expected a number, `[expression]`, `#parameter` or a function",
        )));
    }
    match upper.as_str() {
        "ATAN" => {
            let (r, y) = expression(r)?;
            let (r, _) = blanks(r)?;
            let Some(r) = r.strip_prefix('/') else {
                return fail(SyntaxError::new(
                    r,
                    "ATAN needs two arguments: `ATAN[y]/[x]`",
                    "expected `/[x]`",
                ));
            };
            let (r, _) = blanks(r)?;
            let (r, x) = expression(r).map_err(|_| {
                nom::Err::Failure(SyntaxError::new(
                    r,
                    "ATAN needs two arguments: `ATAN[y]/[x]`",
                    "expected `[x]`",
                ))
            })?;
            Ok((r, expr(ExprKind::Atan(Box::new(y), Box::new(x)), input, r)))
        }
        "EXISTS" => {
            let inner = blanks(&r[1..])?.0;
            let named = tag::<_, _, SyntaxError>("#")
                .parse(inner)
                .ok()
                .and_then(|(r2, _)| name(blanks(r2).ok()?.0).ok());
            let Some((r2, n)) = named else {
                return fail(SyntaxError::new(
                    inner,
                    "EXISTS takes a named parameter: `EXISTS[#<name>]`",
                    "expected `#<name>`",
                ));
            };
            let (r2, _) = blanks(r2)?;
            let Some(r2) = r2.strip_prefix(']') else {
                return fail(SyntaxError::new(
                    r2,
                    "expected `]`",
                    "EXISTS[#<name>] ends here",
                ));
            };
            Ok((r2, expr(ExprKind::Exists(n), input, r2)))
        }
        _ => {
            let Some(f) = function(&upper) else {
                return fail(
                    SyntaxError::new(
                        input,
                        format!("unknown function `{word}`"),
                        "expected ABS ACOS ASIN ATAN COS EXISTS EXP FIX FUP LN ROUND SIN SQRT TAN",
                    )
                    .spanning(word.len()),
                );
            };
            let (r, arg) = expression(r)?;
            Ok((r, expr(ExprKind::Unary(f, Box::new(arg)), input, r)))
        }
    }
}

/// `function = "ABS" | "ACOS" | "ASIN" | "COS" | "EXP" | "FIX" | "FUP" | "ROUND" | "LN" | "SIN"
/// | "SQRT" | "TAN" ;`
pub(crate) fn function(upper: &str) -> Option<UnaryFn> {
    use UnaryFn::*;
    Some(match upper {
        "ABS" => Abs,
        "ACOS" => Acos,
        "ASIN" => Asin,
        "COS" => Cos,
        "EXP" => Exp,
        "FIX" => Fix,
        "FUP" => Fup,
        "ROUND" => Round,
        "LN" => Ln,
        "SIN" => Sin,
        "SQRT" => Sqrt,
        "TAN" => Tan,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tree as a fully bracketed string.
    fn show(e: &Expr) -> String {
        match &e.kind {
            ExprKind::Number(v) => format!("{v}"),
            ExprKind::Param(p) => match p.as_ref() {
                ParamRef::Numbered(i) => format!("#{}", show(i)),
                ParamRef::Named(n) => format!("#<{n}>"),
            },
            ExprKind::Neg(v) => format!("-{}", show(v)),
            ExprKind::Unary(f, a) => format!("{f:?}({})", show(a)),
            ExprKind::Atan(y, x) => format!("atan({},{})", show(y), show(x)),
            ExprKind::Exists(n) => format!("exists({n})"),
            ExprKind::Chain(first, links) => links.iter().fold(show(first), |acc, (op, r)| {
                format!("({acc} {op:?} {})", show(r))
            }),
        }
    }

    #[test]
    fn precedence_and_left_grouping() {
        let table = [
            ("[1 + 2 * 3]", "(1 Add (2 Mul 3))"),
            ("[2 ** 3 ** 2]", "((2 Pow 3) Pow 2)"),
            ("[1 - 2 - 3]", "((1 Sub 2) Sub 3)"),
            ("[2 * 3 MOD 4]", "((2 Mul 3) Mod 4)"),
            ("[1 LT 2 AND 3 GT 2]", "((1 Lt 2) And (3 Gt 2))"),
            ("[1 + 2 EQ 3 OR 0]", "(((1 Add 2) Eq 3) Or 0)"),
            ("[-#1 * -[2]]", "(-#1 Mul -2)"),
            ("[#<Big Name> + ##2]", "(#<bigname> Add ##2)"),
            ("[atan[1]/[2] + sin[30]]", "(atan(1,2) Add Sin(30))"),
            ("[exists[#<_a>] xor 1]", "(exists(_a) Xor 1)"),
            ("[1 2 . 5]", "12.5"),
        ];
        for (text, want) in table {
            let (rest, e) = expression(text).unwrap_or_else(|err| panic!("{text}: {err:?}"));
            assert_eq!(rest, "", "{text}");
            assert_eq!(show(&e), want, "{text}");
            assert_eq!(e.text, text, "{text}: the node spans its brackets");
        }
    }

    #[test]
    fn node_text_spans_its_operands() {
        let (_, e) = expression("[ 1 / [2 - 2] ]").unwrap();
        let ExprKind::Chain(_, links) = &e.kind else {
            panic!()
        };
        assert_eq!(links[0].0, BinOp::Div);
        assert_eq!(links[0].1.text, "[2 - 2]");
    }
}
