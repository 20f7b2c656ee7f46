//! Axis velocity: |v_k| = |P'_k u̇| ≤ V_k on every present axis.
//!
//! Order 1: it bounds u̇ only, so its ü interval is all of ℝ when u̇|P'_k| ≤ V_k on every
//! axis, else empty.

use super::{
    Constraint, EMPTY, PhaseRow, UNBOUNDED, axis_limits, axis_velocity, line_axis_weight,
    max_ratio, reciprocals,
};
use crate::kinematics::{PathSample, UMotion};
use crate::stage::Stage;

pub(crate) struct Velocity {
    limits: [Option<f64>; 3],
    /// 1/limit per axis.
    inverse_limits: [Option<f64>; 3],
}

impl Velocity {
    pub(crate) fn new(stage: &Stage) -> Self {
        Velocity {
            limits: axis_limits(stage, 1),
            inverse_limits: reciprocals(&axis_limits(stage, 1)),
        }
    }
}

impl Constraint for Velocity {
    fn name(&self) -> &'static str {
        "velocity"
    }
    fn order(&self) -> usize {
        1
    }
    fn utilisation(&self, sample: &PathSample, motion: &UMotion) -> f64 {
        max_ratio(&axis_velocity(sample, motion.ud()), &self.inverse_limits)
    }
    fn line_weight(&self, sample: &PathSample) -> Option<f64> {
        Some(line_axis_weight(sample, &self.inverse_limits))
    }
    /// One row: U² = (max over limited axes of |P'ₖ|/Vₖ)²·u̇².
    fn phase_rows(&self, sample: &PathSample, rows: &mut Vec<PhaseRow>) -> bool {
        let w = max_ratio(&sample.d[1], &self.inverse_limits);
        rows.push([w * w, 0.0]);
        true
    }
    /// min over limited axes of V_k / |P'_k|.
    fn ud_max(&self, sample: &PathSample) -> Option<f64> {
        Some(
            (0..3)
                .filter_map(|k| self.limits[k].map(|l| l / sample.d[1][k].abs()))
                .fold(f64::INFINITY, f64::min),
        )
    }
    fn ddu_bounds(&self, sample: &PathSample, ud: f64) -> Option<(f64, f64)> {
        let v = axis_velocity(sample, ud);
        let ok = (0..3).all(|k| self.limits[k].is_none_or(|l| v[k].abs() <= l));
        Some(if ok { UNBOUNDED } else { EMPTY })
    }
}
