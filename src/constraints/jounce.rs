//! Axis jounce: |s_k| ≤ limit_k on every axis that limits it, with
//! s = P⁗u̇⁴ + 6P'''u̇²ü + P''(3ü² + 4u̇u⃛) + P'u⁗
//! from `kinematics::axis_derivatives`.
//!
//! Order 4: it involves derivatives of u above ü, so it has no ü interval (the
//! time-optimal reference ignores it; the smooth planner checks it).

use super::{Constraint, axis_limits, max_ratio};
use crate::kinematics::{PathSample, UMotion, axis_derivatives};
use crate::stage::Stage;

pub(crate) struct Jounce {
    limits: [Option<f64>; 3],
}

impl Jounce {
    /// `None` when no axis limits the jounce.
    pub(crate) fn new(stage: &Stage) -> Option<Self> {
        let limits = axis_limits(stage, 4);
        limits
            .iter()
            .any(Option::is_some)
            .then_some(Jounce { limits })
    }
}

impl Constraint for Jounce {
    fn name(&self) -> &'static str {
        "jounce"
    }
    fn order(&self) -> usize {
        4
    }
    fn utilisation(&self, sample: &PathSample, motion: &UMotion) -> f64 {
        max_ratio(&axis_derivatives(sample, motion)[4], &self.limits)
    }
}
