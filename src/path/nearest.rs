//! Distance from a point q to a piece C over a parameter interval [s₀, s₁]: the best of
//! [`NEAREST_GRID`] + 1 evenly spaced points, refined by Newton on
//! f(s) = (C(s) − q)·C'(s), f'(s) = |C'|² + (C − q)·C'' (clamped to the interval; it stops
//! where f' ≤ 0 or the step no longer moves s). A line is projected exactly.
//!
//! The blend and smoothing checks ask for the distance of many points to one stretch of one
//! piece: [`Nearest`] evaluates the grid once and answers each query from it, with the same
//! arithmetic (and so the same result) as a fresh search.

use super::curve::Curve;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Grid intervals on the stretch for the nearest-point search before Newton.
pub(crate) const NEAREST_GRID: usize = 32;
/// Most Newton steps after the grid.
const NEWTON_STEPS: usize = 30;
/// Steps below this share of the stretch are at the rounding floor of f: there Newton stops
/// as soon as a step is no shorter than the one before (it used to oscillate between two
/// points ~10⁻¹⁴ of the stretch apart until the step cap, in almost every search of the
/// blend and smoothing checks; the distance is stationary there, so it changes by rounding).
const NEWTON_FLOOR_REL: f64 = 1e-9;

/// One stretch of one piece, its grid evaluated.
pub(crate) struct Nearest<'c> {
    curve: &'c Curve,
    s0: f64,
    s1: f64,
    /// (s, C(s)) at the grid points; empty for a line (projected exactly).
    grid: Vec<(f64, V3)>,
}

impl<'c> Nearest<'c> {
    /// The stretch [s0, s1] of `curve`.
    pub(crate) fn new(curve: &'c Curve, s0: f64, s1: f64) -> Self {
        let grid = if curve.degree() == Some(1) {
            Vec::new()
        } else {
            (0..=NEAREST_GRID)
                .map(|i| {
                    let s = s0 + (s1 - s0) * i as f64 / NEAREST_GRID as f64;
                    (s, curve.position(s))
                })
                .collect()
        };
        Nearest {
            curve,
            s0,
            s1,
            grid,
        }
    }

    /// min over s ∈ [s₀, s₁] of |C(s) − q| (to the search's accuracy).
    pub(crate) fn distance(&self, q: V3) -> f64 {
        let c = self.curve;
        if self.grid.is_empty() {
            let (p0, d) = (c.position(0.0), c.derivatives(0.0)[1]);
            let s = ((q - p0).dot(&d) / d.norm_squared()).clamp(self.s0, self.s1);
            return (p0 + d * s - q).norm();
        }
        let mut best = (f64::INFINITY, self.s0);
        for &(s, p) in &self.grid {
            let d = (p - q).norm();
            if d < best.0 {
                best = (d, s);
            }
        }
        let mut s = best.1;
        let floor = NEWTON_FLOOR_REL * (self.s1 - self.s0);
        let mut last_step = f64::INFINITY;
        for _ in 0..NEWTON_STEPS {
            let d = c.jet(s, 3);
            let r = d[0] - q;
            let (f, fp) = (r.dot(&d[1]), d[1].norm_squared() + r.dot(&d[2]));
            if fp <= 0.0 {
                break;
            }
            let next = (s - f / fp).clamp(self.s0, self.s1);
            let step = (next - s).abs();
            if step == 0.0 || (step < floor && step >= last_step) {
                break;
            }
            last_step = step;
            s = next;
        }
        best.0.min((c.position(s) - q).norm())
    }
}
