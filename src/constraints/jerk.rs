//! Axis jerk: |j_k| ≤ limit_k on every axis that limits it, with
//! j = P'''u̇³ + 3P''u̇ü + P'u⃛
//! from `kinematics::axis_derivatives`.
//!
//! Order 3: it involves derivatives of u above ü, so it has no ü interval (the
//! time-optimal reference ignores it; the smooth planner checks it).

use super::{Constraint, axis_limits, max_ratio};
use crate::kinematics::{PathSample, UMotion, axis_derivatives};
use crate::stage::Stage;

pub(crate) struct Jerk {
    limits: [Option<f64>; 3],
}

impl Jerk {
    /// `None` when no axis limits the jerk.
    pub(crate) fn new(stage: &Stage) -> Option<Self> {
        let limits = axis_limits(stage, 3);
        limits
            .iter()
            .any(Option::is_some)
            .then_some(Jerk { limits })
    }
}

impl Constraint for Jerk {
    fn name(&self) -> &'static str {
        "jerk"
    }
    fn order(&self) -> usize {
        3
    }
    fn utilisation(&self, sample: &PathSample, motion: &UMotion) -> f64 {
        max_ratio(&axis_derivatives(sample, motion)[3], &self.limits)
    }
}
