//! The heuristic smooth feedrate planner (the paper's algorithm, made sound).
//!
//! Per section between rest points, the feedrate is a clamped quintic B-spline in g = u̇^m over
//! u (C⁴, local support: one knot acts on six spans), m = k/(k−1) for the highest limited
//! derivative order k, so that g is linear at the rest ends and starting/stopping takes finite
//! time within every limit. Its knots are raised by the paper's scan, coarse to fine, checked
//! only on the samples each knot affects; the result is verified at the servo rate and repaired
//! locally, never emitted infeasible.
//!
//! # Map
//!
//! ```text
//! driver::program   plan / plan_with / plan_batched: sections in parallel, references, holds
//!  └ driver::section      one section: coarse-to-fine levels (knots placed, warm starts)
//!     └ search::level_scans    one level: scans until the time stops improving
//!        └ search::knot_moves      one scan: single-knot and window moves (doubling, bisection)
//!           └ search::scan_order       the order of the moves, distant chunks in parallel
//!              └ search::state, feasibility::checker   trial values checked on their samples
//!     └ finish::relearn       dense verification, repair, re-search where peaks hid
//!  └ driver::assemble     section outcomes → one Plan
//! ```
//!
//! `spline/` holds the feedrate's mathematics (basis, chain rule g → u̇, ü, …, time), and
//! `feasibility/` where and how the limits are checked. The full map, a glossary and the design
//! log are in `docs/planner.md`.

mod driver;
mod feasibility;
mod finish;
mod search;
mod section_types;
mod spline;
#[cfg(test)]
pub(crate) mod test_support;
mod types;

pub use driver::program::{PlanContext, plan, plan_batched, plan_with};
pub use feasibility::joint::JointLimits;
pub use spline::profile::SplineProfile;
pub use types::{
    DEFAULT_BATCH_SECTIONS, Plan, PlanError, PlannerKind, PlannerOptions, PlanningPhases,
    ScanRecord, SectionCounter, SectionStats,
};
