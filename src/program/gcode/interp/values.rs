//! Evaluating expressions (LinuxCNC's rules, `interp_read.cc` / `interp_execute_...`):
//!
//! - `a / b` with b = 0, `a MOD 0`, `SQRT` of a negative, `LN` of a non-positive, `ACOS`/`ASIN`
//!   outside [−1, 1], a negative base to a non-integer power: errors at the expression.
//! - `a MOD b` = fmod(a, b), shifted into [0, |b|) when negative.
//! - Comparisons give 1 or 0; `EQ` and `NE` compare within 1e-4 (LinuxCNC's TOLERANCE_EQUAL),
//!   the others exactly. `AND OR XOR` treat any non-zero value as true.
//! - Trigonometry in degrees; `ATAN[y]/[x]` = atan2(y, x); `FIX` floors, `FUP` ceils, `ROUND`
//!   rounds half away from zero.
//! - A result that is not finite (an overflow: `0**-1`, `EXP[1000]`, `[10**400]`) is an error
//!   at the operation, so every value that reaches a word, a parameter or a setting is finite.
//! - Parameter numbers must be integers within 1e-4 and in 1…5602.

use super::state::Interp;
use crate::diag::Diagnostic;
use crate::program::gcode::grammar_expr::span;
use crate::program::gcode::params::MAX_PARAMETER;
use crate::program::gcode::syntax::{BinOp, Expr, ExprKind, ParamRef, UnaryFn};

/// LinuxCNC's TOLERANCE_EQUAL for `EQ` / `NE`.
const EQ_TOLERANCE: f64 = 1e-4;
/// How close to an integer a parameter number (or other integer value) must be.
pub(crate) const INTEGER_TOLERANCE: f64 = 1e-4;

type Value = Result<f64, Diagnostic>;

impl Interp<'_> {
    pub(crate) fn error_at(
        &self,
        text: &str,
        message: impl Into<String>,
        label: &str,
    ) -> Diagnostic {
        Diagnostic::at_offset(
            self.name,
            self.source,
            crate::program::gcode::grammar::offset_in(self.source, text),
            text.len(),
            message,
            label,
        )
    }

    /// The value of `e` with the parameters as they are now. Every value is finite: numbers
    /// and parameters are, and an operation whose result is not (`0**-1`, `EXP[1000]`,
    /// `10**400`) is an error at that operation, as LinuxCNC's "Calculation resulted in
    /// 'infinity'" is.
    pub(crate) fn eval(&self, e: &Expr) -> Value {
        let v = match &e.kind {
            ExprKind::Number(v) => return Ok(*v),
            ExprKind::Param(p) => return self.read_param(p, e.text),
            ExprKind::Exists(name) => {
                return Ok(f64::from(u8::from(self.named_value(name).is_some())));
            }
            ExprKind::Neg(v) => -self.eval(v)?,
            ExprKind::Unary(f, arg) => {
                let x = self.eval(arg)?;
                unary(*f, x).map_err(|m| self.error_at(e.text, m, "this function"))?
            }
            ExprKind::Atan(y, x) => self.eval(y)?.atan2(self.eval(x)?).to_degrees(),
            ExprKind::Chain(first, links) => return self.eval_chain(e, first, links),
        };
        finite(v).map_err(|m| self.error_at(e.text, m, "this calculation"))
    }

    /// `first op₁ b op₂ c …` left to right; an error at link i is located on the text from
    /// `first` through its operand (the whole node's text, brackets included, at the last).
    fn eval_chain(&self, e: &Expr, first: &Expr, links: &[(BinOp, Expr)]) -> Value {
        let mut acc = self.eval(first)?;
        for (i, (op, operand)) in links.iter().enumerate() {
            let b = self.eval(operand)?;
            let text = if i + 1 == links.len() {
                e.text
            } else {
                span(e.text, first.text, operand.text)
            };
            acc = binary(*op, acc, b)
                .and_then(finite)
                .map_err(|m| self.error_at(text, m, "this operation"))?;
        }
        Ok(acc)
    }

    /// A parameter number: an integer in 1…5602.
    pub(crate) fn param_number(&self, index: &Expr, text: &str) -> Result<usize, Diagnostic> {
        let v = self.eval(index)?;
        let n = v.round();
        if (v - n).abs() > INTEGER_TOLERANCE {
            return Err(self.error_at(
                text,
                format!("parameter number {v} is not an integer"),
                "parameter",
            ));
        }
        if !(1.0..=MAX_PARAMETER as f64).contains(&n) {
            return Err(self.error_at(
                text,
                format!("parameter number {n} out of range (1 to {MAX_PARAMETER})"),
                "parameter",
            ));
        }
        Ok(n as usize)
    }

    fn read_param(&self, p: &ParamRef, text: &str) -> Value {
        match p {
            ParamRef::Numbered(index) => {
                let n = self.param_number(index, text)?;
                Ok(self
                    .system_numbered(n)
                    .unwrap_or_else(|| self.params.numbered(n)))
            }
            ParamRef::Named(name) => self.named_value(name).ok_or_else(|| {
                self.error_at(
                    text,
                    format!("named parameter #<{name}> is not defined"),
                    "never set before this use",
                )
            }),
        }
    }

    /// A named parameter's value: set by the program, or predefined.
    pub(crate) fn named_value(&self, name: &str) -> Option<f64> {
        self.params.named(name).or_else(|| self.system_named(name))
    }
}

/// `v` if it is finite; otherwise what it is, for an error message.
pub(crate) fn finite(v: f64) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!(
            "calculation resulted in {}: a value must be a finite number",
            if v.is_nan() { "NaN" } else { "infinity" }
        ))
    }
}

fn unary(f: UnaryFn, x: f64) -> Result<f64, String> {
    use UnaryFn::*;
    Ok(match f {
        Abs => x.abs(),
        Acos | Asin if !(-1.0..=1.0).contains(&x) => {
            return Err(format!(
                "argument to {} out of range: {x}",
                if f == Acos { "ACOS" } else { "ASIN" }
            ));
        }
        Acos => x.acos().to_degrees(),
        Asin => x.asin().to_degrees(),
        Cos => x.to_radians().cos(),
        Exp => x.exp(),
        Fix => x.floor(),
        Fup => x.ceil(),
        Round => x.round(),
        Ln if x <= 0.0 => return Err(format!("zero or negative argument to LN: {x}")),
        Ln => x.ln(),
        Sin => x.to_radians().sin(),
        Sqrt if x < 0.0 => return Err(format!("negative argument to SQRT: {x}")),
        Sqrt => x.sqrt(),
        Tan => x.to_radians().tan(),
    })
}

fn truth(x: f64) -> bool {
    x != 0.0
}

fn binary(op: BinOp, a: f64, b: f64) -> Result<f64, String> {
    use BinOp::*;
    let flag = |c: bool| if c { 1.0 } else { 0.0 };
    Ok(match op {
        Pow => {
            if a < 0.0 && b.fract() != 0.0 {
                return Err(format!(
                    "negative number {a} raised to a non-integer power {b}"
                ));
            }
            a.powf(b)
        }
        Mul => a * b,
        Div if b == 0.0 => return Err("division by zero".into()),
        Div => a / b,
        Mod if b == 0.0 => return Err("division by zero (MOD 0)".into()),
        Mod => {
            let m = a % b;
            if m < 0.0 { m + b.abs() } else { m }
        }
        Add => a + b,
        Sub => a - b,
        Eq => flag((a - b).abs() < EQ_TOLERANCE),
        Ne => flag((a - b).abs() >= EQ_TOLERANCE),
        Gt => flag(a > b),
        Ge => flag(a >= b),
        Lt => flag(a < b),
        Le => flag(a <= b),
        And => flag(truth(a) && truth(b)),
        Or => flag(truth(a) || truth(b)),
        Xor => flag(truth(a) != truth(b)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_follow_linuxcnc() {
        assert_eq!(binary(BinOp::Mod, -7.0, 3.0), Ok(2.0));
        assert_eq!(binary(BinOp::Mod, 7.5, 2.0), Ok(1.5));
        assert_eq!(binary(BinOp::Eq, 1.0, 1.00005), Ok(1.0));
        assert_eq!(binary(BinOp::Ne, 1.0, 1.00005), Ok(0.0));
        assert_eq!(binary(BinOp::Lt, 1.0, 1.00005), Ok(1.0));
        assert_eq!(binary(BinOp::Xor, 2.0, 0.0), Ok(1.0));
        assert_eq!(binary(BinOp::Pow, -2.0, 3.0), Ok(-8.0));
        assert!(binary(BinOp::Pow, -2.0, 0.5).is_err());
        assert!(binary(BinOp::Div, 1.0, 0.0).is_err());
        assert_eq!(unary(UnaryFn::Round, -2.5), Ok(-3.0));
        assert_eq!(unary(UnaryFn::Fix, -2.5), Ok(-3.0));
        assert_eq!(unary(UnaryFn::Fup, -2.5), Ok(-2.0));
        assert!((unary(UnaryFn::Sin, 30.0).unwrap() - 0.5).abs() < 1e-15);
        assert!(unary(UnaryFn::Acos, 1.5).is_err());
        assert!(unary(UnaryFn::Ln, 0.0).is_err());
    }
}

/// Where a parameter setting goes.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Target {
    Numbered(usize),
    Named(String),
}

impl Interp<'_> {
    /// The parameter a setting names (its number evaluated before any setting on the line).
    pub(crate) fn param_target(&self, p: &ParamRef, text: &str) -> Result<Target, Diagnostic> {
        Ok(match p {
            ParamRef::Numbered(index) => Target::Numbered(self.param_number(index, text)?),
            ParamRef::Named(name) => Target::Named(name.clone()),
        })
    }

    /// Sets a parameter; the interpreter's own (offsets, position, predefined names) are
    /// read-only.
    pub(crate) fn set_param(&mut self, t: &Target, v: f64, text: &str) -> Result<(), Diagnostic> {
        match t {
            Target::Numbered(n) => {
                if self.system_numbered(*n).is_some() {
                    if !(v * self.factor()).is_finite() {
                        return Err(self.error_at(
                            text,
                            format!(
                                "parameter #{n} = {v:e} is not finite in stage units: too large"
                            ),
                            "expected a position that stays finite",
                        ));
                    }
                    if self.set_system_numbered(*n, v) {
                        return Ok(());
                    }
                    return Err(self.error_at(
                        text,
                        format!("parameter #{n} is read-only"),
                        "read-only parameter",
                    ));
                }
                self.params.set_numbered(*n, v);
            }
            Target::Named(name) => {
                let settable = matches!(name.as_str(), "_value" | "_value_returned");
                if !settable && self.system_named(name).is_some() {
                    return Err(self.error_at(
                        text,
                        format!("predefined parameter #<{name}> is read-only"),
                        "read-only parameter",
                    ));
                }
                self.params.set_named(name, v);
            }
        }
        Ok(())
    }
}
