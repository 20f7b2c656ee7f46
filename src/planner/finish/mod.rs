//! After the search: dense verification at the servo rate, local repair, re-search where the
//! dense check found peaks between the search samples.
//!
//! `verify` (the dense check), `peak` (golden-section maximum of a violation), `repair`
//! (lowering knots locally, tapered), `relearn` (the finishing loop over the three).

pub(crate) mod peak;
pub(crate) mod relearn;
pub(crate) mod repair;
pub(crate) mod verify;
