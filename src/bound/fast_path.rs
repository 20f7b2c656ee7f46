//! The straight-section fast path: a straight rest-to-rest section (see [`super`]) is not
//! searched; its feedrate is the fastest cascade ([`super::cascade::fastest`]) under the
//! limits projected onto its line, stretched by [`STRETCH_MARGIN`] against round-off, and
//! checked against every constraint of the stage (piezo envelope and travel included) on a
//! dense time grid before it is accepted. Where it fails (a piezo envelope that binds before
//! the projected limits do) the caller searches as for any section.

use super::cascade::{TimeLaw, fastest};
use super::profile::{CascadeSource, LawProfile};
use crate::constraints::Constraint;
use crate::path::Toolpath;
use crate::trajectory::Profile;

/// Relative time stretch of the cascade over its exact peaks (round-off of the peaks).
pub const STRETCH_MARGIN: f64 = 1e-9;
/// Check points per servo period of the section's duration…
const CHECKS_PER_PERIOD: f64 = 4.0;
/// …and at least this many.
const MIN_CHECKS: usize = 256;
/// Utilisation accepted by the check (the planner's own feasibility: 1 = at the limit).
const FEASIBLE: f64 = 1.0;

/// The cascade for a section starting at `u0` of length `length` under line bounds
/// `bounds` (B₁ … B₅, ∞ where unbounded; B₁, B₂ finite), or `None` when the bounds are not
/// usable.
pub fn cascade_for(u0: f64, length: f64, bounds: &[f64; 5]) -> Option<CascadeSource> {
    if !(length > 0.0 && bounds[0].is_finite() && bounds[1].is_finite()) {
        return None;
    }
    let n = (1..=5).rev().find(|&k| bounds[k - 1].is_finite())?;
    let durations: Vec<f64> = fastest(length, &bounds[..n])
        .into_iter()
        .map(|t| t * (1.0 + STRETCH_MARGIN))
        .collect();
    durations
        .iter()
        .all(|t| t.is_finite() && *t > 0.0)
        .then_some(CascadeSource {
            u0,
            length,
            durations,
        })
}

/// The largest utilisation of any of `constraints` along `profile` on `toolpath`, on a time
/// grid of 4 points per `period_s` (at least 256) and at every
/// interval start of the law.
pub fn peak_utilisation(
    toolpath: &Toolpath,
    profile: &LawProfile,
    constraints: &[Box<dyn Constraint>],
    period_s: f64,
) -> f64 {
    let law: &TimeLaw = profile.law();
    let d = law.duration_s();
    let count = ((d / period_s * CHECKS_PER_PERIOD).ceil() as usize).max(MIN_CHECKS);
    let times = (0..=count)
        .map(|i| d * i as f64 / count as f64)
        .chain(law.breaks_s().iter().copied());
    let (u0, _) = profile.u_range();
    let mut worst = 0.0f64;
    for t in times {
        let x = law.at(t);
        let u = u0 + x[0];
        let sample = toolpath.sample(u);
        let motion = crate::kinematics::UMotion([x[1], x[2], x[3], x[4], x[5]]);
        for c in constraints {
            let util = c.utilisation(&sample, &motion);
            worst = worst.max(if util.is_nan() { f64::INFINITY } else { util });
        }
    }
    worst
}

/// The fast-path profile of a straight section, or `None` when it fails the check.
pub fn plan_straight(
    toolpath: &Toolpath,
    (a, b): (f64, f64),
    bounds: &[f64; 5],
    constraints: &[Box<dyn Constraint>],
    period_s: f64,
) -> Option<(CascadeSource, f64)> {
    let source = cascade_for(a, b - a, bounds)?;
    let profile = source.profile();
    let peak = peak_utilisation(toolpath, &profile, constraints, period_s);
    (peak <= FEASIBLE).then_some((source, peak))
}
