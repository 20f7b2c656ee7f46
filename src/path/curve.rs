//! One toolpath piece over its local parameter s ∈ [0, len]: a polynomial ([`Poly`], degree
//! ≤ 9, coefficients in t = s/len) or an exact arc ([`ArcShape`], uniform in angle).
//!
//! Every consumer (planner samples, reference grid, servo-rate check, deviation, travel) sees a
//! piece only through this interface: `[P, P', …, P⁽⁵⁾]` at s ([`Curve::derivatives`]), its
//! bounds, arc length and the zeros of each axis' P'' (extrema of the axis velocity factor), so
//! a new kind of piece needs no change there. Derivatives are with respect to s:
//! dᵏP/dsᵏ = len⁻ᵏ·dᵏP/dtᵏ for a polynomial, (Σ/len)ᵏ·dᵏP/dφᵏ for an arc.

use super::cubic::Cubic;
use super::exact_arc::ArcShape;
use super::poly::Poly;
use crate::quadrature::GL8;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Gauss–Legendre sub-intervals for the arc length of a polynomial piece (8 × 8 points is exact
/// to ~1e-15 relative for a cubic's smooth speed; twice that for higher degrees).
const ARC_LENGTH_PIECES: usize = 8;
const ARC_LENGTH_PIECES_HIGH: usize = 16;
/// Grid points per degree for isolating roots of an axis' derivative by sign changes.
const ROOT_GRID_PER_DEGREE: usize = 8;
/// Grid points per quarter turn of an arc for the same.
const ROOT_GRID_PER_QUARTER: usize = 16;
/// Bisection steps for a root (reaches rounding from any grid cell).
const BISECTION_STEPS: usize = 60;

/// The geometry of one piece.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A polynomial in t = s/len.
    Poly(Poly),
    /// An exact arc, helix or spiral.
    Arc(ArcShape),
}

/// A piece: its shape and its local parameter length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Curve {
    /// Local parameter length (the arc length when built by the constructors here).
    pub len: f64,
    /// The geometry.
    pub shape: Shape,
}

impl From<Cubic> for Curve {
    fn from(c: Cubic) -> Self {
        let l = c.len;
        Curve {
            len: l,
            shape: Shape::Poly(Poly::new(&[
                c.c[0],
                c.c[1] * l,
                c.c[2] * l * l,
                c.c[3] * l * l * l,
            ])),
        }
    }
}

impl Curve {
    /// Is P'' ≡ 0 (a polynomial of degree at most 1, every sample of it on a line in the
    /// sense of [`crate::constraints::on_line`])?
    pub(crate) fn is_line(&self) -> bool {
        matches!(&self.shape, Shape::Poly(p) if p.degree <= 1)
    }

    /// A polynomial in t reparametrised by its arc length (`None` if degenerate).
    pub fn poly(p: Poly) -> Option<Self> {
        let unit = Curve {
            len: 1.0,
            shape: Shape::Poly(p),
        };
        let len = unit.arc_length();
        (len > 0.0 && len.is_finite()).then_some(Curve { len, ..unit })
    }

    /// The cubic Bézier with control points `b`, by arc length.
    pub fn bezier(b: [V3; 4]) -> Option<Self> {
        Curve::poly(Poly::bezier3(b))
    }

    /// A straight line, exact and unit speed.
    pub fn line(p0: V3, p1: V3) -> Option<Self> {
        Cubic::line(p0, p1).map(Curve::from)
    }

    /// An exact arc whose parameter length is its arc length (`None` for a zero sweep).
    pub fn arc(shape: ArcShape) -> Option<Self> {
        let len = shape.length();
        (len > 0.0 && len.is_finite()).then_some(Curve {
            len,
            shape: Shape::Arc(shape),
        })
    }

    /// Polynomial degree (`None` for an arc).
    pub fn degree(&self) -> Option<usize> {
        match &self.shape {
            Shape::Poly(p) => Some(p.degree),
            Shape::Arc(_) => None,
        }
    }

    /// The same piece in the cubic power basis of s, when it is a polynomial of degree ≤ 3.
    pub fn as_cubic(&self) -> Option<Cubic> {
        let Shape::Poly(p) = &self.shape else {
            return None;
        };
        (p.degree <= 3).then(|| {
            let l = self.len;
            Cubic {
                c: [p.a[0], p.a[1] / l, p.a[2] / (l * l), p.a[3] / (l * l * l)],
                len: l,
            }
        })
    }

    /// The same curve over s ∈ [0, new_len] (linear reparametrisation).
    pub fn rescaled(&self, new_len: f64) -> Self {
        Curve {
            len: new_len,
            shape: self.shape,
        }
    }

    /// The piece of Q = k·P + b (k > 0), over s ∈ [0, k·len] (still arc length if it was).
    pub fn transformed(&self, k: f64, b: V3) -> Self {
        let shape = match self.shape {
            Shape::Poly(mut p) => {
                p.a[0] = p.a[0] * k + b;
                for a in p.a.iter_mut().skip(1) {
                    *a *= k;
                }
                Shape::Poly(p)
            }
            Shape::Arc(a) => Shape::Arc(ArcShape {
                center: a.center * k + b,
                r0: a.r0 * k,
                rho: a.rho * k,
                nu: a.nu * k,
                ..a
            }),
        };
        Curve {
            len: self.len * k,
            shape,
        }
    }

    /// The part over s ∈ [s0, s1] as a piece over [0, s1 − s0] (the same parametric speed).
    pub fn sub(&self, s0: f64, s1: f64) -> Self {
        let shape = match self.shape {
            Shape::Poly(p) => Shape::Poly(p.sub(s0 / self.len, s1 / self.len)),
            Shape::Arc(a) => {
                let phi0 = a.sweep * s0 / self.len;
                let phi1 = a.sweep * s1 / self.len;
                Shape::Arc(ArcShape {
                    center: a.center + a.axes[2] * (a.nu * phi0),
                    theta0: a.theta0 + phi0,
                    sweep: phi1 - phi0,
                    r0: a.r0 + a.rho * phi0,
                    ..a
                })
            }
        };
        Curve {
            len: s1 - s0,
            shape,
        }
    }

    /// `[P, P', P'', P''', P'''', P⁽⁵⁾]` at local parameter s.
    pub fn derivatives(&self, s: f64) -> [V3; 6] {
        self.jet(s, 6)
    }

    /// The first `count` of [`Curve::derivatives`] (a polynomial computes only those).
    pub fn jet(&self, s: f64, count: usize) -> [V3; 6] {
        let (mut d, k) = match &self.shape {
            Shape::Poly(p) => (p.jet_t(s / self.len, count), 1.0 / self.len),
            Shape::Arc(a) => (
                a.derivatives_phi(a.sweep * s / self.len),
                a.sweep / self.len,
            ),
        };
        let mut f = 1.0;
        for di in d.iter_mut().skip(1) {
            f *= k;
            *di *= f;
        }
        d
    }

    /// P(s) at local parameter s ∈ [0, len].
    pub fn position(&self, s: f64) -> V3 {
        match &self.shape {
            Shape::Poly(p) => p.position_t(s / self.len),
            Shape::Arc(a) => a.position_phi(a.sweep * s / self.len),
        }
    }

    /// Parametric speed |P'(s)|.
    pub fn speed(&self, s: f64) -> f64 {
        self.jet(s, 2)[1].norm()
    }

    /// P(0).
    pub fn start(&self) -> V3 {
        self.position(0.0)
    }

    /// Coordinate `axis` of the derivative of order `order` ≤ 5 at s: that of
    /// [`Curve::derivatives`], bit for bit, computing one coordinate of a polynomial only.
    pub(crate) fn derivative_axis(&self, s: f64, order: usize, axis: usize) -> f64 {
        let Shape::Poly(p) = &self.shape else {
            return self.jet(s, order + 1)[order][axis];
        };
        let v = p.derivative_axis_t(s / self.len, order, axis);
        if order == 0 {
            return v;
        }
        // The scale factor len⁻ᵒʳᵈᵉʳ built as `jet` builds it.
        let k = 1.0 / self.len;
        let mut f = 1.0;
        for _ in 0..order {
            f *= k;
        }
        v * f
    }

    /// P(len).
    pub fn end(&self) -> V3 {
        self.position(self.len)
    }

    /// Unit tangent at s (falls back to the direction of P'' where P' vanishes).
    pub fn tangent(&self, s: f64) -> V3 {
        let d = self.jet(s, 3);
        let t = if d[1].norm() > 0.0 { d[1] } else { d[2] };
        t.normalize()
    }

    /// Arc length ∫|P'(s)| ds over [0, len].
    pub fn arc_length(&self) -> f64 {
        self.arc_length_between(0.0, self.len)
    }

    /// Arc length over [s0, s1]: closed form for arcs, Gauss–Legendre for polynomials.
    pub fn arc_length_between(&self, s0: f64, s1: f64) -> f64 {
        if let Shape::Arc(a) = &self.shape {
            let phi = |s: f64| a.sweep * s / self.len;
            return a.length_to(phi(s1)) - a.length_to(phi(s0));
        }
        let pieces = if self.degree().unwrap_or(0) <= 3 {
            ARC_LENGTH_PIECES
        } else {
            ARC_LENGTH_PIECES_HIGH
        };
        let h = (s1 - s0) / pieces as f64;
        let mut total = 0.0;
        for k in 0..pieces {
            let mid = s0 + (k as f64 + 0.5) * h;
            for &(x, w) in &GL8 {
                total += w * self.speed(mid + 0.5 * h * x);
            }
        }
        total * 0.5 * h
    }

    /// Grid for isolating the roots of one coordinate of a derivative by sign changes.
    fn root_grid(&self) -> usize {
        match &self.shape {
            Shape::Poly(p) => ROOT_GRID_PER_DEGREE * p.degree.max(1),
            Shape::Arc(a) => {
                let quarters = (a.sweep.abs() / std::f64::consts::FRAC_PI_2).ceil() as usize;
                ROOT_GRID_PER_QUARTER * quarters.max(1)
            }
        }
    }

    /// Local parameters in (0, len) where coordinate `axis` of the derivative of order `order`
    /// changes sign.
    pub fn derivative_zeros(&self, order: usize, axis: usize) -> Vec<f64> {
        if let Shape::Poly(p) = &self.shape
            && p.a.iter().all(|a| a[axis] == 0.0)
        {
            // Every value below would be zero (a path in a plane).
            return Vec::new();
        }
        let f = |s: f64| self.derivative_axis(s, order, axis);
        let n = self.root_grid();
        let h = self.len / n as f64;
        let mut out = Vec::new();
        // The last grid point with a non-zero value (an identically zero coordinate has no
        // sign changes and gives no points).
        let mut prev: Option<(f64, f64)> = None;
        for i in 0..=n {
            let s = if i == n { self.len } else { i as f64 * h };
            let v = f(s);
            if v == 0.0 {
                continue;
            }
            if let Some((ps, pv)) = prev
                && (pv < 0.0) != (v < 0.0)
            {
                out.push(bisect(&f, ps, s, pv));
            }
            prev = Some((s, v));
        }
        out
    }

    /// Zeros in (0, len) of every axis' P'' (extrema of the axis velocity factor |P'ᵢ|).
    pub fn axis_acceleration_zeros(&self) -> Vec<f64> {
        if let Some(c) = self.as_cubic() {
            // P''ᵢ(s) = 2c₂ + 6c₃s: exact.
            return (0..3)
                .filter(|&i| c.c[3][i] != 0.0)
                .map(|i| -c.c[2][i] / (3.0 * c.c[3][i]))
                .filter(|&s| s > 0.0 && s < c.len)
                .collect();
        }
        (0..3).flat_map(|i| self.derivative_zeros(2, i)).collect()
    }

    /// Axis-aligned bounds (extrema of each coordinate where P'ᵢ = 0; exact for cubics).
    pub fn bounds(&self) -> (V3, V3) {
        if let Some(c) = self.as_cubic() {
            return c.bounds();
        }
        let mut lo = self.start().inf(&self.end());
        let mut hi = self.start().sup(&self.end());
        for axis in 0..3 {
            for s in self.derivative_zeros(1, axis) {
                let p = self.position(s);
                lo = lo.inf(&p);
                hi = hi.sup(&p);
            }
        }
        (lo, hi)
    }
}

/// A root of f in [a, b] where f(a) = fa and f(b) have opposite signs.
fn bisect(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64, mut fa: f64) -> f64 {
    for _ in 0..BISECTION_STEPS {
        let m = 0.5 * (a + b);
        if m == a || m == b {
            // Adjacent floats: no later step changes a or b.
            break;
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm < 0.0) == (fa < 0.0) {
            (a, fa) = (m, fm);
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn cubic_round_trip_keeps_derivatives() {
        let b = [
            V3::new(0.0, 0.0, 0.0),
            V3::new(10.0, 0.0, 0.0),
            V3::new(10.0, 10.0, 0.0),
            V3::new(20.0, 10.0, 1.0),
        ];
        let cubic = Cubic::from_bezier(b).unwrap();
        let curve = Curve::from(cubic);
        for s in [0.0, 0.3 * cubic.len, cubic.len] {
            let (a, c) = (cubic.derivatives(s), curve.derivatives(s));
            for k in 0..4 {
                assert_relative_eq!(a[k], c[k], epsilon = 1e-12);
            }
        }
        assert_relative_eq!(curve.arc_length(), cubic.len, max_relative = 1e-12);
        let back = curve.as_cubic().unwrap();
        assert_relative_eq!(back.c[3], cubic.c[3], epsilon = 1e-15);
        let ((a, b), (c, d)) = (curve.bounds(), cubic.bounds());
        assert_relative_eq!(a, c, epsilon = 1e-12);
        assert_relative_eq!(b, d, epsilon = 1e-12);
    }

    #[test]
    fn sub_pieces_are_the_same_curve() {
        let p = Curve::poly(hermite_sample()).unwrap();
        let arc = Curve::arc(ArcShape {
            center: V3::new(1.0, 2.0, 3.0),
            axes: [V3::y(), V3::z(), V3::x()],
            theta0: 0.5,
            sweep: 2.0,
            r0: 4.0,
            rho: 0.002,
            nu: 0.3,
        })
        .unwrap();
        for c in [p, arc] {
            let (s0, s1) = (0.2 * c.len, 0.7 * c.len);
            let sub = c.sub(s0, s1);
            for f in [0.0, 0.3, 1.0] {
                let (a, b) = (
                    sub.derivatives(f * sub.len),
                    c.derivatives(s0 + f * (s1 - s0)),
                );
                for k in 0..6 {
                    assert_relative_eq!(a[k], b[k], epsilon = 1e-9 * b[k].norm().max(1.0));
                }
            }
        }
    }

    fn hermite_sample() -> Poly {
        let v = |x: f64, y: f64| V3::new(x, y, x * y);
        crate::path::poly::hermite9(
            &[
                v(0.0, 0.0),
                v(1.0, 0.2),
                v(0.0, 1.0),
                v(0.3, 0.0),
                v(0.0, 0.0),
            ],
            &[
                v(1.0, 1.0),
                v(0.0, 1.0),
                v(-1.0, 0.0),
                v(0.0, 0.0),
                v(0.1, 0.0),
            ],
        )
    }

    #[test]
    fn full_circle_bounds_and_unit_speed() {
        let r = 30.0;
        let c = Curve::arc(ArcShape {
            center: V3::new(50.0, 50.0, 0.0),
            axes: [V3::x(), V3::y(), V3::z()],
            theta0: 0.2,
            sweep: -std::f64::consts::TAU,
            r0: r,
            rho: 0.0,
            nu: 0.0,
        })
        .unwrap();
        assert_relative_eq!(c.len, std::f64::consts::TAU * r, max_relative = 1e-15);
        let (lo, hi) = c.bounds();
        assert_relative_eq!(lo, V3::new(20.0, 20.0, 0.0), epsilon = 1e-9);
        assert_relative_eq!(hi, V3::new(80.0, 80.0, 0.0), epsilon = 1e-9);
        for s in [0.0, 1.0, 100.0] {
            let d = c.derivatives(s);
            assert_relative_eq!(d[1].norm(), 1.0, epsilon = 1e-14);
            assert_relative_eq!(d[2].norm(), 1.0 / r, epsilon = 1e-14);
            assert_relative_eq!(d[4].norm(), 1.0 / r.powi(3), epsilon = 1e-14);
        }
        assert_eq!(c.axis_acceleration_zeros().len(), 4);
    }
}
