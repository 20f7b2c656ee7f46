//! G2/G3 arcs: centre (IJK or R form, LinuxCNC's rules and tolerances), the exact arc piece
//! the toolpath uses ([`Arc::shape`], see [`crate::path::exact_arc`]: every derivative analytic
//! and continuous along the whole arc, arc length exact), and, kept for comparison and for
//! consumers that need polynomials, an approximation by cubic Bézier pieces within a stated
//! tolerance ([`Arc::pieces`]; their P'' and P''' jump at the internal joints).
//!
//! The curve. In the arc plane (axes a, b; normal n) with centre c, start angle θ₀ and signed
//! sweep Σ (CCW > 0), at fraction f ∈ [0, 1] of the sweep:
//!   P(f) = c + r(f)·(cos ψ, sin ψ) + n(f)·ê_n,  ψ = θ₀ + fΣ,
//! with r(f) = r₀ + f(r₁ − r₀) (LinuxCNC's spiral when the start and end radii differ within
//! tolerance) and n(f) = n₀ + f(n₁ − n₀) (helix: the normal coordinate linear in the angle).
//!
//! The pieces. The sweep is cut into N equal pieces of Δ = Σ/N. Piece k has Bézier points
//!   b₀ = P(ψₖ), b₁ = b₀ + h·dP/dψ(ψₖ), b₂ = b₃ − h·dP/dψ(ψₖ₊₁), b₃ = P(ψₖ₊₁),
//!   h = 4/3·tan(Δ/4),
//! the standard circular handle (exact at both ends and the middle of a circular piece). Its
//! radial error is known in closed form (Goldapp 1991): for a circle of radius r,
//!   max |B(t) − c| − r = r · (2/27) · sin⁶(Δ/4) / cos²(Δ/4)   (always outward),
//! which picks N. A helix's normal coordinate (and a spiral's radius) is linear in the angle
//! ψ but the Bézier moves it as the cubic with control values n₀, n₀ + h·n', n₁ − h·n', n₁
//! in t, while B(t)'s angle runs slightly non-uniformly in t; the mismatch is
//!   max |n_B(t) − n(ψ(t))| ≈ [`HELIX_ERROR_COEFF`] · |dn/dψ| · |Δ|⁵
//! (the same for r with |dr/dψ|; the coefficient is evaluated numerically in the tests:
//! 1.118e-4 as Δ → 0, 1.14e-4 at a quarter turn). N is chosen so that the radial term plus
//! these stay within the tolerance; then every piece is also checked: at [`CHECK_SAMPLES`]
//! parameters t the distance from B(t) to the true curve point at B(t)'s own angle (an upper
//! bound of the distance to the curve) is measured, and N grows until the largest is within
//! the tolerance. First and last control points are the programmed start and end exactly.

use crate::path::exact_arc::ArcShape;
use nalgebra::Vector3;
use std::f64::consts::{FRAC_PI_2, TAU};

/// Share of the tolerance given to the estimated error when choosing N (the rest is headroom
/// for the sampled check).
const ESTIMATE_SHARE: f64 = 0.5;
/// max |n_B(t) − n(ψ(t))| / (|dn/dψ|·|Δ|⁵) for a standard-handle piece, rounded up from the
/// values 1.118e-4 (Δ → 0) … 1.139e-4 (Δ = π/2).
pub(crate) const HELIX_ERROR_COEFF: f64 = 1.15e-4;
/// No piece sweeps more than a quarter turn (handles stay short and well-conditioned).
const MAX_PIECE_SWEEP_RAD: f64 = FRAC_PI_2;
/// Points per piece at which the approximation error is measured.
pub(crate) const CHECK_SAMPLES: usize = 16;
/// More pieces than this for one arc means the tolerance is unreasonably small for its size.
pub(crate) const MAX_ARC_PIECES: usize = 1 << 17;
/// Positions are doubles: a tolerance below this fraction of the coordinates' size cannot be
/// verified (rounding alone is about 1e-16 of it; the sampled check needs headroom).
const FLOAT_RESOLUTION_REL: f64 = 1e-13;
/// Turns (`P` word) beyond this are surely a mistake.
pub(crate) const MAX_TURNS: i64 = 10_000;
/// LinuxCNC arc_data_r: when half the chord exceeds |R| by less than TINY relative, it is a
/// semicircle.
const SEMICIRCLE_TINY: f64 = 1e-12;

/// The closed-form maximum radial error of one standard-handle Bézier piece of sweep `delta`
/// on a circle of `radius`.
pub(crate) fn radial_error(radius: f64, delta: f64) -> f64 {
    let q = delta.abs() / 4.0;
    radius * 2.0 / 27.0 * q.sin().powi(6) / q.cos().powi(2)
}

/// An arc in 3-D, in stage units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Arc {
    pub(crate) start: Vector3<f64>,
    pub(crate) end: Vector3<f64>,
    /// Centre in plane coordinates (a, b).
    pub(crate) center: [f64; 2],
    /// Plane axes (a, b, normal) as indices 0 = x, 1 = y, 2 = z.
    pub(crate) axes: [usize; 3],
    /// Signed sweep in radians (CCW, seen from the positive normal, is positive).
    pub(crate) sweep: f64,
}

impl Arc {
    fn planar(&self, p: &Vector3<f64>) -> [f64; 2] {
        [
            p[self.axes[0]] - self.center[0],
            p[self.axes[1]] - self.center[1],
        ]
    }
    pub(crate) fn r_start(&self) -> f64 {
        let [x, y] = self.planar(&self.start);
        x.hypot(y)
    }
    pub(crate) fn r_end(&self) -> f64 {
        let [x, y] = self.planar(&self.end);
        x.hypot(y)
    }
    fn theta0(&self) -> f64 {
        let [x, y] = self.planar(&self.start);
        y.atan2(x)
    }

    /// The curve point and its derivative with respect to the angle ψ, at angle offset
    /// `dpsi` = ψ − θ₀ from the start.
    pub(crate) fn point_and_tangent(&self, dpsi: f64) -> (Vector3<f64>, Vector3<f64>) {
        let [a, b, n] = self.axes;
        let f = dpsi / self.sweep;
        let (r0, r1) = (self.r_start(), self.r_end());
        let r = r0 + f * (r1 - r0);
        let dr = (r1 - r0) / self.sweep;
        let (n0, n1) = (self.start[n], self.end[n]);
        let psi = self.theta0() + dpsi;
        let (s, c) = psi.sin_cos();
        let mut p = Vector3::zeros();
        p[a] = self.center[0] + r * c;
        p[b] = self.center[1] + r * s;
        p[n] = n0 + f * (n1 - n0);
        let mut d = Vector3::zeros();
        d[a] = dr * c - r * s;
        d[b] = dr * s + r * c;
        d[n] = (n1 - n0) / self.sweep;
        (p, d)
    }

    /// The exact piece: centre, plane axes, start angle, sweep, start radius and the rates of
    /// radius and normal coordinate per radian.
    pub(crate) fn shape(&self) -> ArcShape {
        let [a, b, n] = self.axes;
        let unit = |i: usize| {
            let mut v = Vector3::zeros();
            v[i] = 1.0;
            v
        };
        let mut center = Vector3::zeros();
        center[a] = self.center[0];
        center[b] = self.center[1];
        center[n] = self.start[n];
        ArcShape {
            center,
            axes: [unit(a), unit(b), unit(n)],
            theta0: self.theta0(),
            sweep: self.sweep,
            r0: self.r_start(),
            rho: (self.r_end() - self.r_start()) / self.sweep,
            nu: (self.end[n] - self.start[n]) / self.sweep,
        }
    }

    /// Distance from `q` to the true curve point at `q`'s own angle, `guess` being the angle
    /// offset q should be near (resolves the 2π ambiguity).
    fn deviation(&self, q: &Vector3<f64>, guess: f64) -> f64 {
        let [x, y] = self.planar(q);
        let g = self.theta0() + guess;
        let (gs, gc) = g.sin_cos();
        let off = (gc * y - gs * x).atan2(gc * x + gs * y);
        let (p, _) = self.point_and_tangent(guess + off);
        (p - q).norm()
    }

    /// The Bézier control points of N pieces.
    fn pieces_n(&self, n: usize) -> Vec<[Vector3<f64>; 4]> {
        let delta = self.sweep / n as f64;
        let h = 4.0 / 3.0 * (delta / 4.0).tan();
        (0..n)
            .map(|k| {
                let (mut p0, d0) = self.point_and_tangent(k as f64 * delta);
                let (mut p3, d3) = self.point_and_tangent((k + 1) as f64 * delta);
                if k == 0 {
                    p0 = self.start;
                }
                if k + 1 == n {
                    p3 = self.end;
                }
                [p0, p0 + d0 * h, p3 - d3 * h, p3]
            })
            .collect()
    }

    /// Largest sampled deviation of the pieces from the curve.
    fn max_deviation(&self, pieces: &[[Vector3<f64>; 4]]) -> f64 {
        let delta = self.sweep / pieces.len() as f64;
        let mut worst = 0.0_f64;
        for (k, b) in pieces.iter().enumerate() {
            for i in 1..CHECK_SAMPLES {
                let t = i as f64 / CHECK_SAMPLES as f64;
                let q = bezier_point(b, t);
                worst = worst.max(self.deviation(&q, (k as f64 + t) * delta));
            }
        }
        worst
    }

    /// Cubic Bézier pieces within `tolerance` (stage units) of the arc.
    pub(crate) fn pieces(&self, tolerance: f64) -> Result<Vec<[Vector3<f64>; 4]>, String> {
        let r = self.r_start().max(self.r_end());
        let size = [
            self.start.amax(),
            self.end.amax(),
            self.center[0].abs(),
            self.center[1].abs(),
            r,
        ]
        .into_iter()
        .fold(0.0, f64::max);
        if tolerance < FLOAT_RESOLUTION_REL * size {
            return Err(format!(
                "the arc tolerance {tolerance} is below what double precision resolves at \
                 coordinates of size {size:e}; use a larger --arc-tolerance"
            ));
        }
        let n_rate = (self.end[self.axes[2]] - self.start[self.axes[2]]).abs() / self.sweep.abs();
        let r_rate = (self.r_end() - self.r_start()).abs() / self.sweep.abs();
        let estimate = |n: usize| {
            let delta = self.sweep / n as f64;
            radial_error(r, delta) + HELIX_ERROR_COEFF * (n_rate + r_rate) * delta.abs().powi(5)
        };
        let mut n = (self.sweep.abs() / MAX_PIECE_SWEEP_RAD).ceil().max(1.0) as usize;
        while estimate(n) > ESTIMATE_SHARE * tolerance {
            n = next_count(n)?;
        }
        loop {
            let pieces = self.pieces_n(n);
            if self.max_deviation(&pieces) <= tolerance {
                return Ok(pieces);
            }
            n = next_count(n)?;
        }
    }
}

fn next_count(n: usize) -> Result<usize, String> {
    let next = (n + n.div_ceil(4)).max(n + 1);
    if next > MAX_ARC_PIECES {
        Err(format!(
            "this arc needs more than {MAX_ARC_PIECES} cubic pieces to meet the arc tolerance; \
             use a larger --arc-tolerance"
        ))
    } else {
        Ok(next)
    }
}

pub(crate) fn bezier_point(b: &[Vector3<f64>; 4], t: f64) -> Vector3<f64> {
    let s = 1.0 - t;
    b[0] * (s * s * s) + b[1] * (3.0 * s * s * t) + b[2] * (3.0 * s * t * t) + b[3] * (t * t * t)
}

/// Signed sweep from the start angle to the end angle (LinuxCNC's rule): `turns` > 0 CCW,
/// < 0 CW; equal angles make a full turn; each extra turn adds 2π.
pub(crate) fn sweep(theta_start: f64, theta_end: f64, turns: i64) -> f64 {
    let mut t2 = theta_end;
    if turns > 0 {
        if t2 <= theta_start {
            t2 += TAU;
        }
        t2 - theta_start + TAU * (turns - 1) as f64
    } else {
        if t2 >= theta_start {
            t2 -= TAU;
        }
        t2 - theta_start - TAU * (-turns - 1) as f64
    }
}

/// Centre of an R-form arc from `start` to `end` (plane coordinates), LinuxCNC's construction:
/// on the chord's perpendicular bisector, on the side that makes the arc ≤ 180° for R > 0 and
/// > 180° for R < 0. `tolerance`: how much too short |R| may be (then it is a semicircle).
pub(crate) fn center_from_radius(
    start: [f64; 2],
    end: [f64; 2],
    radius: f64,
    clockwise: bool,
    tolerance: f64,
) -> Result<[f64; 2], String> {
    if start == end {
        return Err(
            "an R-form arc needs an end point different from its start (a full circle needs I/J/K)"
                .into(),
        );
    }
    let abs_r = radius.abs();
    let mid = [(start[0] + end[0]) / 2.0, (start[1] + end[1]) / 2.0];
    let mut half = (end[0] - mid[0]).hypot(end[1] - mid[1]);
    if half - abs_r > tolerance {
        return Err(format!(
            "arc radius {abs_r} is too small to reach the end point (half the chord is {half})"
        ));
    }
    if half / abs_r > 1.0 - SEMICIRCLE_TINY {
        half = abs_r;
    }
    let chord_dir = (end[1] - start[1]).atan2(end[0] - start[0]);
    let theta = if clockwise == (radius > 0.0) {
        chord_dir - FRAC_PI_2
    } else {
        chord_dir + FRAC_PI_2
    };
    let offset = abs_r * (half / abs_r).asin().cos();
    Ok([mid[0] + offset * theta.cos(), mid[1] + offset * theta.sin()])
}

/// LinuxCNC's IJK radius check: start and end radii may differ by `abs_tol` (always fine),
/// and up to 100·`abs_tol` when also within [`SPIRAL_RELATIVE_TOLERANCE`] relative.
pub(crate) fn radii_mismatch(r1: f64, r2: f64, abs_tol: f64) -> bool {
    let abs_err = (r1 - r2).abs();
    let rel_err = abs_err / r1.max(r2);
    abs_err > 100.0 * abs_tol || (abs_err > abs_tol && rel_err > SPIRAL_RELATIVE_TOLERANCE)
}

/// LinuxCNC SPIRAL_RELATIVE_TOLERANCE.
pub(crate) const SPIRAL_RELATIVE_TOLERANCE: f64 = 0.001;
/// LinuxCNC CENTER_ARC_RADIUS_TOLERANCE_INCH = 2·0.001·√2 (start/end radius mismatch, IJK).
pub(crate) const CENTER_ARC_RADIUS_TOLERANCE_INCH: f64 = 2.0 * 0.001 * std::f64::consts::SQRT_2;
/// LinuxCNC CENTER_ARC_RADIUS_TOLERANCE_MM = 2·0.01·√2.
pub(crate) const CENTER_ARC_RADIUS_TOLERANCE_MM: f64 = 2.0 * 0.01 * std::f64::consts::SQRT_2;
/// LinuxCNC RADIUS_TOLERANCE_INCH (zero radius; R too short to reach the end).
pub(crate) const RADIUS_TOLERANCE_INCH: f64 = 0.00005;
/// LinuxCNC RADIUS_TOLERANCE_MM = RADIUS_TOLERANCE_INCH · 25.4.
pub(crate) const RADIUS_TOLERANCE_MM: f64 = RADIUS_TOLERANCE_INCH * 25.4;

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    fn xy_arc(r: f64, sweep: f64, dz: f64) -> Arc {
        let end_angle = sweep;
        Arc {
            start: Vector3::new(r, 0.0, 0.0),
            end: Vector3::new(r * end_angle.cos(), r * end_angle.sin(), dz),
            center: [0.0, 0.0],
            axes: [0, 1, 2],
            sweep,
        }
    }

    #[test]
    fn closed_form_radial_error_matches_sampling() {
        for &(delta, r) in &[(FRAC_PI_2, 1.0), (0.3, 50.0), (1.0, 2.0)] {
            let a = xy_arc(r, delta, 0.0);
            let b = a.pieces_n(1);
            let sampled = (0..=2000)
                .map(|i| (bezier_point(&b[0], i as f64 / 2000.0).xy().norm() - r).abs())
                .fold(0.0, f64::max);
            assert_relative_eq!(sampled, radial_error(r, delta), max_relative = 1e-3);
        }
        // The classic quarter-circle figure: 2.7e-4 of the radius.
        assert_relative_eq!(radial_error(1.0, FRAC_PI_2), 2.725e-4, max_relative = 1e-3);
    }

    #[test]
    fn helix_coefficient_matches_evaluation() {
        // One piece of a unit-pitch helix (dn/dψ = 1) of radius 1: the z mismatch at B(t)'s
        // own angle, sampled finely, against the stated coefficient.
        for delta in [FRAC_PI_2, 0.5, 0.1] {
            let a = xy_arc(1.0, delta, delta);
            let b = a.pieces_n(1)[0];
            let worst = (1..2000)
                .map(|i| {
                    let q = bezier_point(&b, i as f64 / 2000.0);
                    (q.z - q.y.atan2(q.x)).abs()
                })
                .fold(0.0, f64::max);
            let c = worst / delta.powi(5);
            assert!(
                c <= HELIX_ERROR_COEFF && c > 0.95 * HELIX_ERROR_COEFF,
                "{delta}: {c}"
            );
        }
    }

    #[test]
    fn unreachable_tolerance_is_an_error_not_a_hang() {
        let a = xy_arc(1e12, 1.0, 0.0);
        assert!(a.pieces(1e-4).unwrap_err().contains("double precision"));
    }

    #[test]
    fn sweep_table() {
        let table = [
            (0.0, FRAC_PI_2, 1, FRAC_PI_2),
            (0.0, FRAC_PI_2, -1, FRAC_PI_2 - TAU),
            (1.0, 1.0, 1, TAU),
            (1.0, 1.0, -1, -TAU),
            (0.0, PI, 2, PI + TAU),
        ];
        for (a, b, turns, want) in table {
            assert_relative_eq!(sweep(a, b, turns), want, epsilon = 1e-12);
        }
    }

    #[test]
    fn r_form_centres() {
        // Quarter circle (1,0) → (0,1) CCW, R = 1: centre at origin; R = −1: centre (1, 1).
        let c = center_from_radius([1.0, 0.0], [0.0, 1.0], 1.0, false, 1e-6).unwrap();
        assert_relative_eq!(c[0], 0.0, epsilon = 1e-12);
        assert_relative_eq!(c[1], 0.0, epsilon = 1e-12);
        let c = center_from_radius([1.0, 0.0], [0.0, 1.0], -1.0, false, 1e-6).unwrap();
        assert_relative_eq!(c[0], 1.0, epsilon = 1e-12);
        assert_relative_eq!(c[1], 1.0, epsilon = 1e-12);
        assert!(center_from_radius([0.0, 0.0], [3.0, 0.0], 1.0, true, 1e-6).is_err());
        assert!(center_from_radius([0.0, 0.0], [0.0, 0.0], 1.0, true, 1e-6).is_err());
    }

    #[test]
    fn mismatch_rule() {
        let tol = CENTER_ARC_RADIUS_TOLERANCE_MM;
        assert!(!radii_mismatch(10.0, 10.0 + 0.9 * tol, tol));
        assert!(radii_mismatch(10.0, 10.0 + 1.1 * tol, tol));
        // Large arcs may differ by more than the absolute tolerance if relatively close.
        assert!(!radii_mismatch(1000.0, 1000.0 + 5.0 * tol, tol));
        assert!(radii_mismatch(1e6, 1e6 + 101.0 * tol, tol));
    }

    #[test]
    fn pieces_meet_tolerance_and_endpoints() {
        for &(r, sweep, dz, tol) in &[
            (50.0, TAU, 0.0, 1e-4),
            (50.0, -3.0, 20.0, 1e-4),
            (1e6, 0.01, 0.0, 1e-4),
            (0.01, 1.0, 0.001, 1e-9),
        ] {
            let a = xy_arc(r, sweep, dz);
            let pieces = a.pieces(tol).unwrap();
            assert_eq!(pieces[0][0], a.start);
            assert_eq!(pieces.last().unwrap()[3], a.end);
            assert!(a.max_deviation(&pieces) <= tol);
        }
    }
}
