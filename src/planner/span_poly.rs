//! g on one span as its Taylor polynomial at the span's start, for reading g at many points of
//! the same span.
//!
//! On span s = [u₀, u₁) g is a quintic, so g(u) = Σₖ aₖ·xᵏ exactly, with x = u − u₀ and
//! aₖ = g⁽ᵏ⁾(u₀)/k! (k = 0 … 5). The coefficients cost one basis-derivative table per span;
//! each point then costs five steps of Horner's rule, where a B-spline evaluation runs the
//! Cox–de Boor triangle (fifteen divisions) at every point.
//!
//! Precondition: x ∈ [0, u₁ − u₀]. The two forms agree to rounding (relative ~10⁻¹⁴ of
//! max |g| on the span for spans of ≈ unit or smaller length in u); outside the span the
//! polynomial is that span's, not g.

use super::bspline::{KnotVector, ORDER};

/// g = Σ aₖ (u − u₀)ᵏ on one span.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SpanPoly {
    u0: f64,
    a: [f64; ORDER],
}

impl SpanPoly {
    /// The polynomial of span s of `kv` for control points c.
    pub(crate) fn new(kv: &KnotVector, s: usize, c: &[f64]) -> Self {
        let u0 = kv.span_range(s).0;
        let mut a = kv.eval_in(s, c, u0, ORDER);
        let mut factorial = 1.0;
        for (k, ak) in a.iter_mut().enumerate().skip(1) {
            factorial *= k as f64;
            *ak /= factorial;
        }
        SpanPoly { u0, a }
    }

    /// g(u) for u on the span.
    pub(crate) fn at(&self, u: f64) -> f64 {
        let x = u - self.u0;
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
}
