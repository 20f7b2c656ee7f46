//! The feedrate as a function of u: the quintic B-spline in g = u̇^m and what follows from it.
//!
//! One file per mathematical step: `basis` (knot vector, basis functions, evaluation),
//! `rest_power` (u̇ = g^r, r = 1/m), `chain_rule` (g and its u-derivatives → u̇, ü, …),
//! `span_time` (the exact ∫du/u̇ per span), `profile` (the planned feedrate as a trajectory
//! profile), `transfer` (a profile onto other knots), `knot_placement` (where the knots go).

pub(crate) mod basis;
pub(crate) mod chain_rule;
pub(crate) mod knot_placement;
pub(crate) mod profile;
pub(crate) mod rest_power;
pub(crate) mod span_time;
pub(crate) mod transfer;
