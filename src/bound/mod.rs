//! Lower bounds on the cycle time under every limit, and the exact 1-D answer for straight
//! rest-to-rest sections.
//!
//! A *straight section* is a section (rest to rest) made only of line pieces with one and the
//! same P' (collinear, same parametrisation). On it x(u) = P₀ + P'·(u − u₀), so every axis
//! derivative is P'ᵢ·u⁽ᵏ⁾ and the per-axis limits become bounds on the 1-D motion u(t):
//!
//!   |u⁽ᵏ⁾| ≤ Bₖ = minᵢ limitᵢₖ / |P'ᵢ|   (k = 1 … 5; for k = 1 also feed cap / |P'|).
//!
//! What [`section_bound_s`] bounds: the duration of every plan of the section that obeys the
//! stage's limits. On a straight section it is max(reference, double-S):
//! - the double-S ([`double_s_s`]) is the exact minimum time under B₁, B₂, B₃ alone, a
//!   relaxation of the full problem (it drops jounce, crackle and the piezo envelope, which is
//!   position dependent), so every feasible plan takes at least as long;
//! - the reference (velocity/acceleration optimum with the piezo envelope) is the exact
//!   minimum of another relaxation (it drops jerk … crackle), up to its grid (it converges
//!   from above, at second order on lines: see [`crate::reference`]).
//!
//! Elsewhere it is the reference alone. Jounce and crackle are *not* in the bound: the exact
//! 1-D optimum under five limits is not known in closed form, and the cascade of moving
//! averages ([`cascade`]) that the straight-section fast path plays is a feasible profile, not
//! a proven optimum. The test suite measures both against an LP relaxation over finite
//! differences (`tests/bound_line.rs`).

pub mod cascade;
mod double_s;
pub mod fast_path;
pub mod profile;

pub use double_s::double_s_s;

use crate::path::Toolpath;
use crate::stage::Stage;
use nalgebra::Vector3;

/// Relative difference of P' below which two line pieces count as one straight line.
const SAME_DIRECTION_REL: f64 = 1e-9;

/// The per-axis limits that project onto a line: `[axis][order]` for orders 1 … 5 (index
/// order − 1; `None` where unlimited or the axis is absent) and the stage's feed cap.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisLimits {
    /// Per-axis limit of each order (stage units/sᵏ).
    pub per_axis: [[Option<f64>; 5]; 3],
    /// The stage's tangential feed cap (stage units/s), ∞ if none.
    pub feed: f64,
}

impl AxisLimits {
    /// The limits of `stage`.
    pub fn of_stage(stage: &Stage) -> AxisLimits {
        let mut per_axis = [[None; 5]; 3];
        for order in 1..=5 {
            let l = crate::constraints::axis_limits(stage, order);
            for axis in 0..3 {
                per_axis[axis][order - 1] = l[axis];
            }
        }
        AxisLimits {
            per_axis,
            feed: stage.feed.unwrap_or(f64::INFINITY),
        }
    }

    /// Bounds B₁ … B₅ on u̇ … u⁽⁵⁾ along a line with derivative `d1` = P' under the block
    /// feed cap `feed_cap` (∞ where nothing limits that order).
    pub fn on_line(&self, d1: &Vector3<f64>, feed_cap: f64) -> [f64; 5] {
        let mut b = [f64::INFINITY; 5];
        for (order, bk) in b.iter_mut().enumerate() {
            for axis in 0..3 {
                if let Some(limit) = self.per_axis[axis][order]
                    && d1[axis] != 0.0
                {
                    *bk = bk.min(limit / d1[axis].abs());
                }
            }
        }
        let speed = d1.norm();
        if speed > 0.0 {
            b[0] = b[0].min(feed_cap.min(self.feed) / speed);
        }
        b
    }
}

/// A straight section's line: P' (the same on every piece) and the lowest block feed cap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StraightLine {
    /// dP/du along the section.
    pub d1: Vector3<f64>,
    /// Lowest tangential feed cap of its pieces (stage units/s; ∞ for rapids).
    pub feed_cap: f64,
}

/// The line of the section [a, b] if it is straight (see the module docs), else `None`.
pub fn straight_line(toolpath: &Toolpath, (a, b): (f64, f64)) -> Option<StraightLine> {
    if b <= a || toolpath.segments.is_empty() {
        return None;
    }
    let first = toolpath.locate(a);
    let mut line: Option<StraightLine> = None;
    for seg in toolpath.segments.iter().skip(first.saturating_sub(1)) {
        if seg.u_start >= b {
            break;
        }
        if seg.u_end() <= a {
            continue;
        }
        if !seg.curve.is_line() {
            return None;
        }
        let d1 = seg.curve.derivatives(0.0)[1];
        match &mut line {
            None => {
                line = Some(StraightLine {
                    d1,
                    feed_cap: seg.meta.feed_cap,
                })
            }
            Some(l) => {
                if (d1 - l.d1).norm() > SAME_DIRECTION_REL * l.d1.norm() {
                    return None;
                }
                l.feed_cap = l.feed_cap.min(seg.meta.feed_cap);
            }
        }
    }
    line.filter(|l| l.d1.norm() > 0.0)
}

/// The lower bound of the section [a, b] (see the module docs): on a straight section the
/// larger of `reference_s` (its v/a optimum; NaN if unknown) and the double-S under the
/// projected limits, elsewhere `reference_s`.
pub fn section_bound_s(
    toolpath: &Toolpath,
    limits: &AxisLimits,
    section: (f64, f64),
    reference_s: f64,
) -> f64 {
    let Some(line) = straight_line(toolpath, section) else {
        return reference_s;
    };
    let b = limits.on_line(&line.d1, line.feed_cap);
    let l = section.1 - section.0;
    let one_d = if b[0].is_finite() && b[1].is_finite() {
        double_s_s(l, b[0], b[1], b[2])
    } else {
        f64::NAN
    };
    match (reference_s.is_finite(), one_d.is_finite()) {
        (true, true) => reference_s.max(one_d),
        (false, true) => one_d,
        _ => reference_s,
    }
}
