//! Axis crackle: |c_k| ≤ limit_k on every axis that limits it, with
//! c = P⁽⁵⁾u̇⁵ + 10P⁗u̇³ü + P'''(15u̇ü² + 10u̇²u⃛) + P''(10üu⃛ + 5u̇u⁗) + P'u⁽⁵⁾
//! from `kinematics::axis_derivatives`.
//!
//! Order 5: it involves derivatives of u above ü, so it has no ü interval (the
//! time-optimal reference ignores it; the smooth planner checks it).

use super::{Constraint, axis_limits, max_ratio};
use crate::kinematics::{PathSample, UMotion, axis_derivatives};
use crate::stage::Stage;

pub(crate) struct Crackle {
    limits: [Option<f64>; 3],
}

impl Crackle {
    /// `None` when no axis limits the crackle.
    pub(crate) fn new(stage: &Stage) -> Option<Self> {
        let limits = axis_limits(stage, 5);
        limits
            .iter()
            .any(Option::is_some)
            .then_some(Crackle { limits })
    }
}

impl Constraint for Crackle {
    fn name(&self) -> &'static str {
        "crackle"
    }
    fn order(&self) -> usize {
        5
    }
    fn utilisation(&self, sample: &PathSample, motion: &UMotion) -> f64 {
        max_ratio(&axis_derivatives(sample, motion)[5], &self.limits)
    }
}
