//! g on one span as its Taylor polynomial about one of the span's ends, for reading g at many
//! points of the same span.
//!
//! On span s = [u₀, u₁) g is a quintic, so g(u) = Σₖ aₖ·xᵏ exactly, with x = u − e and
//! aₖ = g⁽ᵏ⁾(e)/k! (k = 0 … 5) about either end e. The coefficients cost two basis-derivative
//! tables per span; each point then costs five steps of Horner's rule, where a B-spline
//! evaluation runs the Cox–de Boor triangle (fifteen divisions) at every point.
//!
//! The expansion is about the end where |g| is smaller, so values that fall toward a rest end
//! (g → 0) keep their relative accuracy there. Precondition: u ∈ [u₀, u₁]. The two forms agree
//! to rounding (~10⁻¹⁴ of max |g| on the span for spans of ≈ unit or smaller length in u);
//! outside the span the polynomial is that span's, not g.

use super::bspline::{KnotVector, ORDER};

/// g = Σ aₖ (u − e)ᵏ on one span, e the end it is expanded about.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SpanPoly {
    centre: f64,
    a: [f64; ORDER],
}

impl SpanPoly {
    /// The polynomial of span s of `kv` for control points c, expanded about the end where
    /// |g| is smaller: near a rest end g → 0, and a polynomial expanded about the other end
    /// would give those small values as the difference of large terms.
    pub(crate) fn new(kv: &KnotVector, s: usize, c: &[f64]) -> Self {
        let (start, end) = kv.span_range(s);
        let at_start = kv.eval_in(s, c, start, ORDER);
        let at_end = kv.eval_in(s, c, end, ORDER);
        let (centre, mut a) = if at_end[0].abs() < at_start[0].abs() {
            (end, at_end)
        } else {
            (start, at_start)
        };
        let mut factorial = 1.0;
        for (k, ak) in a.iter_mut().enumerate().skip(1) {
            factorial *= k as f64;
            *ak /= factorial;
        }
        SpanPoly { centre, a }
    }

    /// g(u) for u on the span.
    pub(crate) fn at(&self, u: f64) -> f64 {
        // exact where u and the end lie within a factor of two (Sterbenz): spans off u = 0
        let x = u - self.centre;
        // plain products: `mul_add` is a library call on the baseline x86-64 target
        self.a.iter().rev().fold(0.0, |acc, &ak| acc * x + ak)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The polynomial equals the B-spline at points across every span, on uneven knots and
    /// spans far from u = 0.
    #[test]
    fn span_polynomials_equal_the_spline_on_their_spans() {
        let cases: [(f64, f64, &[f64]); 3] = [
            (0.0, 3.0, &[0.4, 1.0, 1.7, 2.2, 2.9]),
            (120.0, 120.6, &[120.01, 120.3, 120.31]),
            (-2.0, 5.0, &[]),
        ];
        for (a, b, inner) in cases {
            let kv = KnotVector::clamped(a, b, inner);
            let c: Vec<f64> = (0..kv.controls())
                .map(|i| 1.0 + (i as f64 * 0.7).sin())
                .collect();
            for s in 0..kv.spans() {
                let poly = SpanPoly::new(&kv, s, &c);
                let (u0, u1) = kv.span_range(s);
                for k in 0..=8 {
                    let u = u0 + (u1 - u0) * k as f64 / 8.0;
                    let spline = kv.eval_in(s, &c, u, 1)[0];
                    assert_relative_eq!(poly.at(u), spline, epsilon = 1e-12, max_relative = 1e-12);
                }
            }
        }
    }

    /// Toward a rest end (g = 0 there) the values keep their relative accuracy.
    #[test]
    fn values_near_a_rest_end_are_accurate_relative_to_themselves() {
        let kv = KnotVector::clamped(0.0, 3.0, &[0.4, 1.0, 1.7, 2.2, 2.9]);
        let n = kv.controls();
        let c: Vec<f64> = (0..n)
            .map(|i| if i == 0 || i == n - 1 { 0.0 } else { 5.0 })
            .collect();
        let last = kv.spans() - 1;
        let poly = SpanPoly::new(&kv, last, &c);
        let first = SpanPoly::new(&kv, 0, &c);
        for d in [1e-3, 1e-6, 1e-9] {
            let (u, v) = (3.0 - d, d);
            let want = kv.eval_in(last, &c, u, 1)[0];
            assert!(want > 0.0);
            assert_relative_eq!(poly.at(u), want, max_relative = 1e-12);
            let want = kv.eval_in(0, &c, v, 1)[0];
            assert_relative_eq!(first.at(v), want, max_relative = 1e-12);
        }
    }
}
