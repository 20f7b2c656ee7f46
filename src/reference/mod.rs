//! The time-optimal reference: Dong's bi-directional scan for velocity/acceleration-type
//! constraints (per-axis velocity and acceleration, tangential feed, piezo envelope: every
//! constraint of order ≤ 2), in the reachability form of TOPP-RA on a fine grid.
//!
//! Problem: minimise T = ∫du/u̇ over one section [u₀, u₁] (rest to rest) subject to, at every
//! grid point, ü ∈ [lo(u, u̇), hi(u, u̇)] (`Constraint::ddu_bounds`). With x = u̇², ü = ½dx/du;
//! on each grid interval ü is constant, x linear. Passes (see `scan.rs`): MVC, backward
//! controllable sets from rest at the end, greedy forward pass from rest at the start.
//!
//! Its time is a lower bound for every plan that also obeys higher-order (jerk …) limits, up
//! to the discretisation: constraints are checked at grid points only (with the ü of the
//! interval starting there), joints included with both one-sided samples. The time converges
//! to the continuous optimum from above as the grid is refined, at first order in h where the
//! optimum touches the MVC (one turn of a 30 µm circle at A = 2·10⁵ µm/s², relative to the
//! extrapolated limit: 2.3·10⁻⁵ at the default 4000 intervals, 5.8·10⁻⁶ at 16000); at second
//! order on straight lines (only the switch between two grid points is cut).
//!
//! Piezo damping: the force m·a + c·v + k·δ + F_p has c·v = c·P'·√x, not linear in x. At a
//! grid point it is evaluated exactly (at that point's u̇), like every constraint. What it
//! could break is the root searches' assumption that the admissible x at a point form an interval
//! [0, x_max] (a concave √x term can in principle open a gap of feasible speeds above an
//! infeasible band). That needs c·|v| comparable to the envelope's margin (for the built-in
//! stage c·v ≤ 15 N·s/m · 3 mm/s = 0.045 N against a margin of tens of N). The searches
//! keep the feasible end of their bracket. [`ReferenceProfile::max_grid_utilisation`]
//! re-checks every grid point with the exact utilisation; the tests call it on lines, circles,
//! the piezo closed form and random paths and stages (a violated assumption shows there as a
//! value > 1). It is not called while planning: the reference is a bound for the report, and
//! when it is emitted itself (`--planner optimal`) its servo samples pass the same check as
//! every plan (`pipeline::servo_check`).

mod bounds;
mod grid;
mod profile;
mod rows;
mod scan;

pub use profile::ReferenceProfile;

use crate::constraints::Constraint;
use crate::kinematics::UMotion;
use crate::path::Toolpath;
use crate::trajectory::Profile;

/// Default grid resolution: intervals per section (segment joints add points).
pub(crate) const DEFAULT_GRID_INTERVALS: f64 = 4000.0;

/// Upper bound on grid intervals per section (memory: ~100 bytes per point, ~250 where the
/// path samples are kept for a piezo envelope); a finer requested step is coarsened to this.
pub(crate) const MAX_GRID_INTERVALS: f64 = 1.0e7;

/// The default grid step for a section: its length / `DEFAULT_GRID_INTERVALS`.
pub fn default_grid_step(_toolpath: &Toolpath, section: (f64, f64)) -> f64 {
    (section.1 - section.0).abs() / DEFAULT_GRID_INTERVALS
}

/// The time-optimal rest-to-rest profile over `section` under the order ≤ 2 constraints of
/// `constraints` (others are ignored), on a grid of step at most `grid_step_u` (a non-positive
/// or non-finite step means the default; at most `MAX_GRID_INTERVALS` intervals). An empty
/// section gives a zero-duration profile; a section that cannot be traversed within the limits
/// (u̇ forced to 0 somewhere inside) gives an infinite `duration_s()`. The grid's path samples
/// hold P, P', P'' only (`d[3..]` are zero): a constraint of order ≤ 2 must not read more.
pub fn optimal(
    toolpath: &Toolpath,
    section: (f64, f64),
    constraints: &[Box<dyn Constraint>],
    grid_step_u: f64,
) -> ReferenceProfile {
    let step = if grid_step_u > 0.0 && grid_step_u.is_finite() {
        grid_step_u.max((section.1 - section.0) / MAX_GRID_INTERVALS)
    } else {
        default_grid_step(toolpath, section)
    };
    if toolpath.segments.is_empty() || section.1 <= section.0 || step <= 0.0 {
        return ReferenceProfile::new(vec![section.0, section.1], vec![0.0; 2], vec![0.0; 2]);
    }
    let Some((grid, bounds)) = bounds::Bounds::along(constraints, toolpath, section, step)
        .filter(|(grid, _)| grid.len() >= 2)
    else {
        return ReferenceProfile::new(vec![section.0, section.1], vec![0.0; 2], vec![0.0; 2]);
    };
    let result = scan::scan(&grid, &bounds);
    ReferenceProfile::new(grid.u, result.x, result.mvc)
}

/// The reference for every section of the toolpath (between rest points), in order, each on
/// its default grid; sections are independent and run in parallel (rayon). The toolpath's
/// optimal time is the sum of their `duration_s()` plus its dwells.
pub fn optimal_sections(
    toolpath: &Toolpath,
    constraints: &[Box<dyn Constraint>],
) -> Vec<ReferenceProfile> {
    use rayon::prelude::*;
    toolpath
        .sections()
        .into_par_iter()
        .map(|section| optimal(toolpath, section, constraints, 0.0))
        .collect()
}

impl ReferenceProfile {
    /// The largest utilisation of the order ≤ 2 constraints over the grid points, each with
    /// its (u̇, ü of the interval starting there), both one-sided samples at joints. ≤ 1 up to
    /// round-off for a correct reference.
    pub fn max_grid_utilisation(
        &self,
        toolpath: &Toolpath,
        constraints: &[Box<dyn Constraint>],
    ) -> f64 {
        let curve = self.curve();
        let mut worst: f64 = 0.0;
        for (i, &(u, ud)) in curve.iter().enumerate() {
            let ddu = self.ddu_on(i.min(curve.len().saturating_sub(2)));
            let m = UMotion([ud, ddu, 0.0, 0.0, 0.0]);
            let idx = toolpath.locate(u);
            let mut sides = vec![idx];
            if idx > 0 && toolpath.segments[idx].u_start >= u {
                sides.push(idx - 1);
            }
            for seg in sides {
                let s = toolpath.sample_in(seg, u);
                for c in constraints.iter().filter(|c| c.order() <= 2) {
                    worst = worst.max(c.utilisation(&s, &m));
                }
            }
        }
        worst
    }
}

/// The reference as a boxed [`Profile`] for a `trajectory::Section::Move`.
pub(crate) fn boxed(profile: ReferenceProfile) -> Box<dyn Profile> {
    Box::new(profile)
}
