//! Axis jerk, jounce and crackle (orders n = 3, 4, 5): |x⁽ⁿ⁾_k| ≤ limit_k on every axis that
//! limits order n, one parameterised constraint per limited order, with
//! - j = P'''u̇³ + 3P''u̇ü + P'u⃛
//! - s = P⁗u̇⁴ + 6P'''u̇²ü + P''(3ü² + 4u̇u⃛) + P'u⁗
//! - c = P⁽⁵⁾u̇⁵ + 10P⁗u̇³ü + P'''(15u̇ü² + 10u̇²u⃛) + P''(10üu⃛ + 5u̇u⁗) + P'u⁽⁵⁾
//!
//! from `kinematics::axis_derivatives`. The planner computes those derivatives once per sample
//! and hands them to every order through [`Constraint::utilisation_with`].
//!
//! Orders above 2 involve derivatives of u above ü, so they have no ü interval (the
//! time-optimal reference ignores them; the smooth planner checks them).

use super::{Constraint, axis_limits, line_axis_weight, max_ratio, reciprocals};
use crate::kinematics::{PathSample, UMotion, axis_derivatives};
use crate::stage::Stage;
use nalgebra::Vector3;

/// The limit on one derivative order n ∈ {3, 4, 5} of every axis that limits it.
pub struct AxisOrderLimit {
    order: usize,
    /// 1/limit per axis that limits this order.
    inverse_limits: [Option<f64>; 3],
}

impl AxisOrderLimit {
    /// `None` when no axis limits order `order` (3 = jerk, 4 = jounce, 5 = crackle; other
    /// orders have their own constraints and give `None` too).
    pub fn new(stage: &Stage, order: usize) -> Option<Self> {
        if !(3..=5).contains(&order) {
            return None;
        }
        let limits = axis_limits(stage, order);
        limits
            .iter()
            .any(Option::is_some)
            .then_some(AxisOrderLimit {
                order,
                inverse_limits: reciprocals(&limits),
            })
    }
}

impl Constraint for AxisOrderLimit {
    fn name(&self) -> &'static str {
        match self.order {
            3 => "jerk",
            4 => "jounce",
            _ => "crackle",
        }
    }
    fn order(&self) -> usize {
        self.order
    }
    fn utilisation(&self, sample: &PathSample, motion: &UMotion) -> f64 {
        max_ratio(
            &axis_derivatives(sample, motion)[self.order],
            &self.inverse_limits,
        )
    }
    fn uses_axis_derivatives(&self) -> bool {
        true
    }
    fn line_weight(&self, sample: &PathSample) -> Option<f64> {
        Some(line_axis_weight(sample, &self.inverse_limits))
    }
    fn utilisation_with(
        &self,
        _sample: &PathSample,
        _motion: &UMotion,
        axis: &[Vector3<f64>; 6],
    ) -> f64 {
        max_ratio(&axis[self.order], &self.inverse_limits)
    }
}
