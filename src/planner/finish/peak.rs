//! The largest value of a function near a point where a march found it high.
//!
//! Golden-section search for the maximum of f on [lo, hi]: the bracket shrinks by
//! φ⁻¹ = 0.618… per evaluation, keeping the interior point of the larger value. Exact for a
//! unimodal f; for any f the result is the largest value evaluated (never less than at the
//! bracket's ends and first interior points), so a caller that takes the max with what it had
//! can only raise its estimate. Non-finite values count as the largest (a NaN excess is a
//! violation, not a number to step past).

/// φ⁻¹ = (√5 − 1)/2.
const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// (x, f(x)) of the largest f found by `steps` golden-section steps on [lo, hi] (lo ≤ hi).
pub(crate) fn golden_max(f: impl Fn(f64) -> f64, (lo, hi): (f64, f64), steps: usize) -> (f64, f64) {
    let key = |y: f64| if y.is_nan() { f64::INFINITY } else { y };
    let mut best = (lo, f(lo));
    let keep = |x: f64, y: f64, best: &mut (f64, f64)| {
        if key(y) > key(best.1) {
            *best = (x, y);
        }
    };
    keep(hi, f(hi), &mut best);
    let (mut a, mut b) = (lo, hi);
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    keep(c, fc, &mut best);
    keep(d, fd, &mut best);
    for _ in 0..steps {
        if key(fc) >= key(fd) {
            (b, d, fd) = (d, c, fc);
            c = b - INV_PHI * (b - a);
            fc = f(c);
            keep(c, fc, &mut best);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + INV_PHI * (b - a);
            fd = f(d);
            keep(d, fd, &mut best);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A function, its bracket, and where and how high its peak is.
    type PeakCase<'a> = (&'a dyn Fn(f64) -> f64, (f64, f64), f64, f64);

    /// Smooth peaks, a peak at an end, and a spike 10⁻⁴ of the bracket wide off its centre.
    #[test]
    fn golden_section_finds_the_peak() {
        let spike = |x: f64| 1.0 + 1.0 / (1.0 + ((x - 0.713) / 1e-4).powi(2));
        let cases: [PeakCase; 4] = [
            (&|x: f64| 2.0 - (x - 0.3).powi(2), (0.0, 1.0), 0.3, 2.0),
            (
                &|x: f64| (3.0 * x).sin(),
                (0.0, 1.0),
                std::f64::consts::FRAC_PI_6,
                1.0,
            ),
            (&|x: f64| x, (-1.0, 2.0), 2.0, 2.0),
            (&spike, (0.7, 0.72), 0.713, 2.0),
        ];
        for (f, bracket, x_want, y_want) in cases {
            let (x, y) = golden_max(f, bracket, 60);
            assert_relative_eq!(y, y_want, max_relative = 1e-9);
            assert_relative_eq!(x, x_want, epsilon = 1e-5);
        }
    }

    /// A NaN is the largest value: it is returned, not stepped past (inside the bracket and at
    /// its end).
    #[test]
    fn nan_counts_as_the_largest() {
        let inside = |x: f64| {
            if (0.6..0.65).contains(&x) {
                f64::NAN
            } else {
                x
            }
        };
        let (x, y) = golden_max(inside, (0.0, 1.0), 30);
        assert!(y.is_nan());
        assert!((0.6..0.65).contains(&x));
        let (x, y) = golden_max(|x| if x > 0.9 { f64::NAN } else { x }, (0.0, 1.0), 30);
        assert!(y.is_nan());
        assert!(x > 0.9);
    }
}
