//! The heuristic smooth feedrate planner (the paper's algorithm, made sound).
//!
//! Per section between rest points, the feedrate is a clamped quintic B-spline in
//! g = u̇^m over u (C⁴, local support: one knot acts on six spans), m = k/(k−1) for the highest
//! limited derivative order k (2 → m = 2, 3 → 3/2, 4 → 4/3, 5 → 5/4), so that g is linear at
//! the rest ends and starting/stopping takes finite time within every limit.
//! The knots are raised by the paper's scan (doubling/halving search per knot, checking only the
//! samples the knot affects, retraction x ← x₀ + ρ(x_max − x₀)), coarse-to-fine with alternating
//! direction, window moves where single knots stall, knots placed where the motion spends its
//! time; the time is the exact ∫du/u̇; the result is verified at the servo rate and repaired
//! locally, never emitted infeasible.
//!
//! One file per step: [`bspline`] (basis), [`motion`] (chain rule g → u̇, ü, …), [`rest_power`] (u̇ = g^r),
//! [`span_time`] (time, rules from `crate::quadrature`), [`samples`] (where to check), [`joint`] (the sampled-joint term),
//! [`feasibility`], [`state`], [`search`] (scan and window moves), [`exact_raise`] (a knot's
//! largest value in closed form under velocity/acceleration limits), [`sweep`] (their order,
//! in parallel chunks), [`level`] (scans until stalled), [`neighbour`] (starting from a similar section's plan), [`knots`] (placement), [`transfer`] (a profile onto other knots),
//! [`repair`], [`verify`], [`section`] (levels), [`profile`] (the output), [`api`] (types) and
//! [`run`] (the whole program: sections in parallel, holds, reference).

pub mod api;
mod assemble;
pub mod bspline;
pub mod exact_raise;
pub mod feasibility;
pub mod joint;
pub mod knots;
pub mod level;
pub mod motion;
pub mod neighbour;
mod peak;
pub mod profile;
pub mod relearn;
pub mod repair;
pub mod rest_power;
pub mod run;
pub mod samples;
pub mod search;
pub mod section;
mod slope_cache;
pub mod span_time;
pub mod state;
pub mod sweep;
#[cfg(test)]
pub(crate) mod test_support;
pub mod transfer;
pub mod verify;

pub use api::{
    Plan, PlanError, PlannerKind, PlannerOptions, PlanningPhases, ScanRecord, SectionStats,
};
pub use joint::JointLimits;
pub use profile::SplineProfile;
pub use run::{PlanContext, plan, plan_batched, plan_with};
