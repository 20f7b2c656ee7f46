//! One cubic piece in power basis over a local parameter s ∈ [0, len]:
//! P(s) = c₀ + c₁s + c₂s² + c₃s³, P' = c₁ + 2c₂s + 3c₃s², P'' = 2c₂ + 6c₃s, P''' = 6c₃.
//!
//! Built from Bézier control points b₀..b₃ on t ∈ [0, 1] with t = s/len, so that the local
//! parameter length equals the piece's arc length and u̇ is about the path speed.

use crate::quadrature::GL8;
use nalgebra::Vector3;

/// Sub-intervals used for arc length; 8 × 8-point Gauss–Legendre is exact to ~1e-15 relative
/// for the smooth speed |P'| of any non-degenerate cubic.
const ARC_LENGTH_PIECES: usize = 8;

/// One cubic piece P(s) = c₀ + c₁s + c₂s² + c₃s³, s ∈ [0, len].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cubic {
    /// Power-basis coefficients in the local parameter s.
    pub c: [Vector3<f64>; 4],
    /// Local parameter length (the arc length when built by `Cubic::from_bezier`).
    pub len: f64,
}

impl Cubic {
    /// The cubic with Bézier control points `b` reparametrised by its arc length.
    /// Returns `None` for a degenerate (zero-length) piece.
    #[cfg(test)]
    pub(crate) fn from_bezier(b: [Vector3<f64>; 4]) -> Option<Self> {
        let unit = Self::bezier_unit(b);
        let len = unit.arc_length();
        (len > 0.0 && len.is_finite()).then(|| unit.rescaled(len))
    }

    /// A straight line, exact and unit speed.
    pub(crate) fn line(p0: Vector3<f64>, p1: Vector3<f64>) -> Option<Self> {
        let len = (p1 - p0).norm();
        (len > 0.0 && len.is_finite()).then(|| Cubic {
            c: [p0, (p1 - p0) / len, Vector3::zeros(), Vector3::zeros()],
            len,
        })
    }

    /// Bézier on t ∈ [0, 1] in power basis.
    #[cfg(test)]
    fn bezier_unit(b: [Vector3<f64>; 4]) -> Self {
        let c0 = b[0];
        let c1 = 3.0 * (b[1] - b[0]);
        let c2 = 3.0 * (b[2] - 2.0 * b[1] + b[0]);
        let c3 = b[3] - 3.0 * b[2] + 3.0 * b[1] - b[0];
        Cubic {
            c: [c0, c1, c2, c3],
            len: 1.0,
        }
    }

    /// The same curve over s ∈ [0, new_len] (linear reparametrisation).
    #[cfg(test)]
    pub(crate) fn rescaled(&self, new_len: f64) -> Self {
        let k = self.len / new_len;
        Cubic {
            c: [
                self.c[0],
                self.c[1] * k,
                self.c[2] * k * k,
                self.c[3] * k * k * k,
            ],
            len: new_len,
        }
    }

    /// P(s).
    pub fn position(&self, s: f64) -> Vector3<f64> {
        let [c0, c1, c2, c3] = self.c;
        c0 + (c1 + (c2 + c3 * s) * s) * s
    }

    /// `[P, P', P'', P''', 0, 0]` at local parameter s.
    pub fn derivatives(&self, s: f64) -> [Vector3<f64>; 6] {
        let [c0, c1, c2, c3] = self.c;
        let z = Vector3::zeros();
        [
            c0 + (c1 + (c2 + c3 * s) * s) * s,
            c1 + (2.0 * c2 + 3.0 * c3 * s) * s,
            2.0 * c2 + 6.0 * c3 * s,
            6.0 * c3,
            z,
            z,
        ]
    }

    /// P(0).
    pub fn start(&self) -> Vector3<f64> {
        self.c[0]
    }

    /// P(len).
    pub fn end(&self) -> Vector3<f64> {
        self.position(self.len)
    }

    /// Unit tangent at s (falls back to the direction of P'' where P' vanishes).
    pub fn tangent(&self, s: f64) -> Vector3<f64> {
        let d = self.derivatives(s);
        let t = if d[1].norm() > 0.0 { d[1] } else { d[2] };
        t.normalize()
    }

    /// Arc length ∫|P'(s)| ds over [0, len].
    pub fn arc_length(&self) -> f64 {
        self.arc_length_between(0.0, self.len)
    }

    pub(crate) fn arc_length_between(&self, s0: f64, s1: f64) -> f64 {
        let h = (s1 - s0) / ARC_LENGTH_PIECES as f64;
        let mut total = 0.0;
        for k in 0..ARC_LENGTH_PIECES {
            let mid = s0 + (k as f64 + 0.5) * h;
            for &(x, w) in &GL8 {
                total += w * self.derivatives(mid + 0.5 * h * x)[1].norm();
            }
        }
        total * 0.5 * h
    }

    /// Axis-aligned bounds (exact: extrema of each coordinate from P' = 0).
    pub(crate) fn bounds(&self) -> (Vector3<f64>, Vector3<f64>) {
        let mut lo = self.start().inf(&self.end());
        let mut hi = self.start().sup(&self.end());
        for axis in 0..3 {
            let (a, b, c) = (
                3.0 * self.c[3][axis],
                2.0 * self.c[2][axis],
                self.c[1][axis],
            );
            for s in quadratic_roots(a, b, c) {
                if s > 0.0 && s < self.len {
                    let p = self.position(s);
                    lo = lo.inf(&p);
                    hi = hi.sup(&p);
                }
            }
        }
        (lo, hi)
    }
}

/// Real roots of a s² + b s + c (any degenerate case).
fn quadratic_roots(a: f64, b: f64, c: f64) -> Vec<f64> {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 {
        return vec![];
    }
    if a.abs() <= 1e-14 * scale {
        return if b != 0.0 { vec![-c / b] } else { vec![] };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return vec![];
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let mut r = vec![q / a];
    if q != 0.0 {
        r.push(c / q);
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn line_is_unit_speed_and_exact() {
        let c = Cubic::line(Vector3::new(1.0, 2.0, 3.0), Vector3::new(4.0, 6.0, 3.0)).unwrap();
        assert_relative_eq!(c.len, 5.0);
        assert_relative_eq!(c.arc_length(), 5.0, max_relative = 1e-14);
        assert_relative_eq!(c.end(), Vector3::new(4.0, 6.0, 3.0), epsilon = 1e-14);
        assert_relative_eq!(c.derivatives(2.0)[1].norm(), 1.0, epsilon = 1e-15);
    }

    #[test]
    fn bezier_reparametrised_by_arc_length_keeps_end_points() {
        let b = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(10.0, 0.0, 0.0),
            Vector3::new(10.0, 10.0, 0.0),
            Vector3::new(20.0, 10.0, 0.0),
        ];
        let c = Cubic::from_bezier(b).unwrap();
        assert_relative_eq!(c.end(), b[3], epsilon = 1e-12);
        assert_relative_eq!(c.arc_length(), c.len, max_relative = 1e-12);
        // Tangent at the start points at b1.
        assert_relative_eq!(c.tangent(0.0), Vector3::new(1.0, 0.0, 0.0), epsilon = 1e-12);
    }

    #[test]
    fn degenerate_pieces_are_rejected() {
        let p = Vector3::new(1.0, 1.0, 1.0);
        assert!(Cubic::line(p, p).is_none());
        assert!(Cubic::from_bezier([p; 4]).is_none());
    }

    #[test]
    fn bounds_include_interior_extrema() {
        let b = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.0, 10.0, 0.0),
            Vector3::new(10.0, 10.0, 0.0),
            Vector3::new(10.0, 0.0, 0.0),
        ];
        let (lo, hi) = Cubic::from_bezier(b).unwrap().bounds();
        assert_relative_eq!(hi.y, 7.5, epsilon = 1e-12);
        assert_relative_eq!(lo.x, 0.0, epsilon = 1e-12);
    }
}
