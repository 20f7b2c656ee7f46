//! The planned trajectory: feedrate profiles u̇(u) per section, integrated in time
//! (t(u) = ∫du/u̇), evaluated with `at_time`. This module only evaluates; the planner plans.
//!
//! - `table`: per-move time table, Gauss–Legendre with the rest-end substitution, inversion.
//! - `timeline`: [`Trajectory`] (sections in order, `at_time`, streaming `samples`).
//! - [`closed_form`]: profiles with exact time laws, for tests and benchmarks.

pub mod closed_form;

mod part;
mod refine;
pub(crate) mod table;
#[cfg(test)]
mod tests;
pub(crate) mod timeline;

pub use timeline::{
    LAST_SAMPLE_SNAP_REL, SAMPLE_BATCH, SAMPLE_RUN, Samples, Trajectory, TrajectoryError,
};

use crate::kinematics::UMotion;

/// A feedrate profile over one section [u₀, u₁], at rest (u̇ = 0) at both ends and positive
/// inside.
pub trait Profile: Send + Sync {
    /// The section's parameter interval.
    fn u_range(&self) -> (f64, f64);

    /// `[u̇, ü, u⃛, u⁗, u⁽⁵⁾]` at u ∈ [u₀, u₁].
    fn motion(&self, u: f64) -> UMotion;

    /// u̇ at u alone (= `motion(u).ud()`): the time tables need only this, so profiles whose
    /// full motion is expensive override it.
    fn speed(&self, u: f64) -> f64 {
        self.motion(u).ud()
    }

    /// Interior parameters where the profile's pieces meet (a spline's knots), increasing: the
    /// time table starts with one piece per profile piece, on which u̇ is smooth. Empty (the
    /// default): the table starts from a uniform grid graded toward the rest ends.
    fn breaks(&self) -> Vec<f64> {
        Vec::new()
    }

    /// Exponent m such that g = u̇^m is linear in u at the rest ends (u̇ ∝ (u − u₀)^(1/m));
    /// lets time integration treat the singular ends of ∫du/u̇ exactly.
    fn rest_exponent(&self) -> f64;
}

/// A profile kept in a compact form (e.g. a B-spline's knots and coefficients) and built only
/// while it is played: a program of 10⁶ sections would otherwise keep every section's
/// evaluation form and time table (~3 kB each) until its file is written.
///
/// Precondition: `build` is deterministic (the same profile, bit for bit, on every call), so
/// the samples the servo check verified are the samples the emitter writes.
pub trait ProfileSource: Send + Sync {
    /// The profile, ready to evaluate.
    fn build(&self) -> Box<dyn Profile>;
    /// Its parameter interval (= `build().u_range()`).
    fn u_range(&self) -> (f64, f64);
}

/// One piece of the timeline: a move along a section, or a hold at a point.
pub enum Section {
    /// Motion along a section's profile, from rest to rest.
    Move(Box<dyn Profile>),
    /// The same, its profile and time table built when sampled (see [`ProfileSource`]).
    Compact(std::sync::Arc<dyn ProfileSource>),
    /// Held still at u for a time (dwells; pauses have zero duration).
    Hold {
        /// Where (path parameter).
        u: f64,
        /// How long (s).
        duration_s: f64,
    },
}
