//! Axis ticks: "nice" linear steps (1, 2, 5 × 10ⁿ) and decades on a log axis.

/// About this many ticks on a linear axis.
const LINEAR_TICKS: f64 = 6.0;

/// Tick positions covering [lo, hi] on a linear axis, a 1/2/5·10ⁿ step apart; the range
/// rounded out to whole steps is the second value.
pub fn linear(lo: f64, hi: f64) -> (Vec<f64>, (f64, f64)) {
    let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
    let raw = span / LINEAR_TICKS;
    let decade = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * decade);
    let first = (lo / step).floor();
    let last = (hi / step).ceil().max(first + 1.0);
    let ticks = (first as i64..=last as i64).map(|k| k as f64 * step).collect();
    (ticks, (first * step, last * step))
}

/// Decade ticks 10ⁿ covering [lo, hi] (both > 0) on a log axis, and the decade range.
pub fn decades(lo: f64, hi: f64) -> (Vec<f64>, (f64, f64)) {
    let first = lo.log10().floor();
    let last = hi.log10().ceil().max(first + 1.0);
    let ticks = (first as i32..=last as i32).map(|n| 10f64.powi(n)).collect();
    (ticks, (10f64.powf(first), 10f64.powf(last)))
}

/// A tick label: the shortest of plain and exponent notation.
pub fn label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let plain = format!("{}", (v * 1e9).round() / 1e9);
    let exp = format!("{v:e}");
    if plain.len() <= exp.len() { plain } else { exp }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_nice_steps_covering_the_range() {
        let cases = [
            (0.0, 1.0, 0.2, 0.0, 1.0),
            (0.09, 0.66, 0.1, 0.0, 0.7),
            (3.0, 2970.0, 500.0, 0.0, 3000.0),
            (-4.0, 4.0, 2.0, -4.0, 4.0),
        ];
        for (lo, hi, step, from, to) in cases {
            let (ticks, range) = linear(lo, hi);
            assert!((ticks[1] - ticks[0] - step).abs() < 1e-12 * step, "{lo}..{hi}: {ticks:?}");
            assert!((range.0 - from).abs() < 1e-9 && (range.1 - to).abs() < 1e-9, "{range:?}");
        }
    }

    #[test]
    fn decades_cover_the_range() {
        let (ticks, range) = decades(0.045, 3.9);
        assert_eq!(ticks, vec![0.01, 0.1, 1.0, 10.0]);
        assert_eq!(range, (0.01, 10.0));
    }

    #[test]
    fn labels_are_short() {
        assert_eq!(label(0.2), "0.2");
        assert_eq!(label(3000.0), "3000");
        assert_eq!(label(1e-5), "1e-5");
        assert_eq!(label(0.0), "0");
    }
}
