//! Where and how a trial feedrate is checked against the stage's limits.
//!
//! `samples` (the u at which the search checks, and the rows precomputed there), `joint` (the
//! sampled-joint term between pieces), `checker` (a sample's utilisations ≤ 1 for a u-motion), `margin` (what counts as
//! feasible, and the search's margin below the limits).

pub(crate) mod checker;
pub(crate) mod joint;
pub(crate) mod margin;
pub(crate) mod samples;
