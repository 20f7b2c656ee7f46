//! The number rule: G-code's real values, written without exponents.
//!
//! `real_value = [ sign ] , ( digits , [ "." , [ digits ] ] | "." , digits ) ;`
//! with blanks (space, tab) allowed between any two characters, as LinuxCNC strips them before
//! reading: `+0. 12 34` is 0.1234. There is no exponent, `inf` or `nan`: in `X1.5E2` the number
//! ends before `E`, which starts the next word. nom's `double` would accept all three, so the
//! digits are collected here and only the validated `[+-]digits[.digits]` text reaches
//! `str::parse::<f64>` (correctly rounded).

use super::grammar_base::{PResult, SyntaxError, blanks};

/// A value too large to be finite (hundreds of digits) is an error, not `inf`.
const NUMBER_TOO_LARGE: &str = "number too large";

/// `digits = digit , { { blank } , digit } ;` — returns the digits (blanks removed) and the
/// input just after the last digit (trailing blanks are not consumed).
fn digits(input: &str) -> (&str, String) {
    let mut out = String::new();
    let mut rest = input;
    loop {
        let ahead = if out.is_empty() {
            rest
        } else {
            rest.trim_start_matches([' ', '\t'])
        };
        match ahead.chars().next() {
            Some(c) if c.is_ascii_digit() => {
                out.push(c);
                rest = &ahead[1..];
            }
            _ => return (rest, out),
        }
    }
}

/// `real_value` (see the module doc). Leading blanks are skipped.
pub(crate) fn real_value(input: &str) -> PResult<'_, f64> {
    let (start, _) = blanks(input)?;
    let mut text = String::new();
    let mut rest = start;
    if let Some(sign @ ('+' | '-')) = rest.chars().next() {
        text.push(sign);
        rest = &rest[1..];
    }
    let (after_int, int_digits) = digits(rest.trim_start_matches([' ', '\t']));
    let mut end = if int_digits.is_empty() {
        rest
    } else {
        after_int
    };
    text.push_str(&int_digits);
    let mut frac_digits = String::new();
    let after_blanks = end.trim_start_matches([' ', '\t']);
    if let Some(stripped) = after_blanks.strip_prefix('.') {
        let (after_frac, frac) = digits(stripped.trim_start_matches([' ', '\t']));
        frac_digits = frac;
        end = if frac_digits.is_empty() {
            stripped
        } else {
            after_frac
        };
        text.push('.');
        text.push_str(&frac_digits);
    }
    if int_digits.is_empty() && frac_digits.is_empty() {
        return Err(nom::Err::Error(SyntaxError::new(
            start,
            "bad number",
            "expected a number (digits, optionally signed, with an optional `.`)",
        )));
    }
    // `text` is `[+-]?digits?(.digits?)?` with at least one digit: always parseable.
    let value: f64 = text
        .parse()
        .map_err(|_| nom::Err::Failure(SyntaxError::new(start, "bad number", "not a number")))?;
    if !value.is_finite() {
        return Err(nom::Err::Failure(SyntaxError::new(
            start,
            NUMBER_TOO_LARGE,
            "this number does not fit a 64-bit float",
        )));
    }
    Ok((end, value))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table() {
        // (input, value, rest)
        let table = [
            ("1", 1.0, ""),
            ("-2.5", -2.5, ""),
            ("+0. 12 34Y 7", 0.1234, "Y 7"),
            (" +0. 12 34Y", 0.1234, "Y"),
            ("1.5E2", 1.5, "E2"),
            ("1.", 1.0, ""),
            (".5", 0.5, ""),
            ("- .5", -0.5, ""),
            ("12 ", 12.0, " "),
            ("1 2 3\t4 (c)", 1234.0, " (c)"),
            ("007", 7.0, ""),
            ("3.  ", 3.0, "  "),
            ("1..2", 1.0, ".2"),
        ];
        for (input, want, rest) in table {
            let (r, v) = real_value(input).unwrap_or_else(|e| panic!("{input:?}: {e:?}"));
            assert_eq!(v, want, "{input:?}");
            assert_eq!(r, rest, "{input:?}");
        }
    }

    #[test]
    fn rejects() {
        for input in ["", "-", ".", "+ .", "E2", "inf", "nan", "x"] {
            assert!(real_value(input).is_err(), "{input:?}");
        }
        let huge = "9".repeat(400);
        assert!(matches!(real_value(&huge), Err(nom::Err::Failure(_))));
    }
}
