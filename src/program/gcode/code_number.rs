//! A G or M code's number: read in tenths (`G61.1` → 611) and written back as in the program,
//! shared by the code table (`codes`), its rejections (`unsupported`) and the block checks.

/// A G number in tenths (`G61.1` → 611); `None` when it is not a multiple of 0.1.
pub(crate) fn tenths(value: f64) -> Option<i64> {
    /// A code's decimal part is read to a tenth; anything finer is a malformed code.
    const CODE_FRACTION_TOLERANCE: f64 = 1e-6;
    let t = (value * 10.0).round();
    ((value * 10.0 - t).abs() < CODE_FRACTION_TOLERANCE && t.abs() < 1e9).then_some(t as i64)
}

/// Formats tenths as the code is written: 611 → "61.1", 10 → "1".
pub(crate) fn code_text(letter: char, tenths: i64) -> String {
    if tenths % 10 == 0 {
        format!("{letter}{}", tenths / 10)
    } else {
        format!("{letter}{}.{}", tenths / 10, (tenths % 10).abs())
    }
}
