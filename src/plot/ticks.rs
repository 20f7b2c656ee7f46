//! Axis ticks: "nice" linear steps (1, 2, 5 × 10ⁿ) and decades on a log axis.

/// About this many ticks on a linear axis.
const LINEAR_TICKS: f64 = 6.0;
/// At most this many 1-2-5 ticks on a log axis (else decades only).
pub const MAX_LOG_TICKS: usize = 10;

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
    let ticks = (first as i64..=last as i64)
        .map(|k| k as f64 * step)
        .collect();
    (ticks, (first * step, last * step))
}

/// Ticks on a log axis covering [lo, hi] (both > 0): the range is rounded out to the nearest
/// 1, 2 or 5 × 10ⁿ; the ticks are those values inside it, or only the decades (and the two
/// ends) when that would be more than [`MAX_LOG_TICKS`].
pub fn logarithmic(lo: f64, hi: f64) -> (Vec<f64>, (f64, f64)) {
    // m / 10⁻ⁿ rather than m · 10ⁿ: 5e-6 is then the nearest double to 5·10⁻⁶ (the literal).
    let nice = |n: i32| {
        [1.0, 2.0, 5.0].map(|m: f64| {
            if n < 0 {
                m / 10f64.powi(-n)
            } else {
                m * 10f64.powi(n)
            }
        })
    };
    let all: Vec<f64> = (lo.log10().floor() as i32 - 1..=hi.log10().ceil() as i32 + 1)
        .flat_map(nice)
        .collect();
    let from = all
        .iter()
        .rev()
        .find(|&&v| v <= lo * (1.0 + 1e-12))
        .copied()
        .unwrap_or(lo);
    let to = all
        .iter()
        .find(|&&v| v >= hi * (1.0 - 1e-12) && v > from)
        .copied()
        .unwrap_or(hi);
    let inside: Vec<f64> = all.into_iter().filter(|&v| v >= from && v <= to).collect();
    let ticks = if inside.len() <= MAX_LOG_TICKS {
        inside
    } else {
        let mut decades: Vec<f64> = inside
            .iter()
            .copied()
            .filter(|v| (v.log10() - v.log10().round()).abs() < 1e-9)
            .collect();
        for end in [from, to] {
            if !decades.contains(&end) {
                decades.push(end);
            }
        }
        decades.sort_by(f64::total_cmp);
        decades
    };
    (ticks, (from, to))
}

/// Plain labels up to this many characters (`0.0005`, `20000`), exponent notation beyond.
const PLAIN_LABEL_CHARS: usize = 6;

/// A tick label: plain when short, else exponent notation (`1e-5`).
pub fn label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let plain = format!("{}", (v * 1e9).round() / 1e9);
    let exp = format!("{v:e}");
    if plain.len() <= PLAIN_LABEL_CHARS || plain.len() <= exp.len() {
        plain
    } else {
        exp
    }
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
            assert!(
                (ticks[1] - ticks[0] - step).abs() < 1e-12 * step,
                "{lo}..{hi}: {ticks:?}"
            );
            assert!(
                (range.0 - from).abs() < 1e-9 && (range.1 - to).abs() < 1e-9,
                "{range:?}"
            );
        }
    }

    #[test]
    fn log_ticks_are_one_two_five_or_decades() {
        let (ticks, range) = logarithmic(0.09, 1.95);
        assert_eq!(ticks, vec![0.05, 0.1, 0.2, 0.5, 1.0, 2.0]);
        assert_eq!(range, (0.05, 2.0));
        let (ticks, range) = logarithmic(6.7e-6, 4.04e-3);
        assert_eq!(range, (5e-6, 5e-3));
        assert_eq!(
            ticks.len(),
            MAX_LOG_TICKS,
            "{ticks:?}: 5e-6, 1e-5, 2e-5 … 5e-3"
        );
        let (ticks, range) = logarithmic(6.7e-6, 4.04e-2);
        assert_eq!(range, (5e-6, 5e-2));
        assert_eq!(
            ticks,
            vec![5e-6, 1e-5, 1e-4, 1e-3, 1e-2, 5e-2],
            "decades and the ends"
        );
    }

    #[test]
    fn labels_are_short() {
        assert_eq!(label(0.2), "0.2");
        assert_eq!(label(3000.0), "3000");
        assert_eq!(label(1e-5), "1e-5");
        assert_eq!(label(0.0), "0");
    }
}
