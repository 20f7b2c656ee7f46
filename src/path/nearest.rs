//! Distance from a point q to a piece C over a parameter interval [s₀, s₁]: the best of
//! [`NEAREST_GRID`] + 1 evenly spaced points, refined by Newton on
//! f(s) = (C(s) − q)·C'(s), f'(s) = |C'|² + (C − q)·C'' (clamped to the interval; it stops
//! where f' ≤ 0 or the step no longer moves s). A line is projected exactly.
//!
//! The blend and smoothing checks ask for the distance of many points to one stretch of one
//! piece: [`Nearest`] evaluates the grid once and answers each query from it, with the same
//! arithmetic (and so the same result) as a fresh search.
//!
//! Those checks want only the largest of many such distances. [`Nearest::distance_above`]
//! answers a query whose distance cannot exceed the running maximum m from one grid point:
//! the search's result is at most its best grid point's distance, so a grid point within m of
//! q shows that the query cannot raise m, and the grid scan and Newton are skipped. The
//! maximum comes out bit for bit as with [`Nearest::distance`] for every query.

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
    /// A line's C(0) and C' (constant), for the exact projection.
    line: Option<(V3, V3)>,
}

impl<'c> Nearest<'c> {
    /// The stretch [s0, s1] of `curve`.
    pub(crate) fn new(curve: &'c Curve, s0: f64, s1: f64) -> Self {
        let line =
            (curve.degree() == Some(1)).then(|| (curve.position(0.0), curve.derivatives(0.0)[1]));
        let grid = if line.is_some() {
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
            line,
        }
    }

    /// [`distance`](Self::distance) where it exceeds `floor`; otherwise some value ≤ `floor`
    /// (so `floor.max(self.distance_above(q, floor, hint))` is `floor.max(self.distance(q))`
    /// exactly). `hint` ∈ [0, 1] says where on the stretch the nearest point is expected: the
    /// grid point there is tried first, then the whole grid, and Newton only when no grid
    /// point is within `floor`.
    pub(crate) fn distance_above(&self, q: V3, floor: f64, hint: f64) -> f64 {
        let Some(line) = self.line else {
            if let Some(d) = self.grid_within(q, floor, hint) {
                return d;
            }
            let best = self.grid_best(q);
            return if best.0 <= floor {
                best.0
            } else {
                self.refine(q, best)
            };
        };
        self.line_distance(line, q)
    }

    /// min over s ∈ [s₀, s₁] of |C(s) − q| (to the search's accuracy).
    pub(crate) fn distance(&self, q: V3) -> f64 {
        match self.line {
            Some(line) => self.line_distance(line, q),
            None => self.refine(q, self.grid_best(q)),
        }
    }

    /// The exact distance from the line through `p0` with derivative `d` over the stretch.
    fn line_distance(&self, (p0, d): (V3, V3), q: V3) -> f64 {
        let s = ((q - p0).dot(&d) / d.norm_squared()).clamp(self.s0, self.s1);
        (p0 + d * s - q).norm()
    }

    /// The distance of the grid point at `hint` when it is within `floor` of q.
    fn grid_within(&self, q: V3, floor: f64, hint: f64) -> Option<f64> {
        let last = self.grid.len() - 1;
        // Nearest index (a hint: its rounding does not matter).
        let i = ((hint.clamp(0.0, 1.0) * last as f64 + 0.5) as usize).min(last);
        let d = (self.grid[i].1 - q).norm();
        (d <= floor).then_some(d)
    }

    /// (distance, s) of the grid point nearest to q (the first of equals).
    fn grid_best(&self, q: V3) -> (f64, f64) {
        let mut best = (f64::INFINITY, self.s0);
        for &(s, p) in &self.grid {
            let d = (p - q).norm();
            if d < best.0 {
                best = (d, s);
            }
        }
        best
    }

    /// Newton from the grid's best point; the lesser of its result and the grid's.
    fn refine(&self, q: V3, best: (f64, f64)) -> f64 {
        let c = self.curve;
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
