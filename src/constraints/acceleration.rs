//! Axis acceleration: |a_k| = |P''_k u̇² + P'_k ü| ≤ A_k on every present axis.
//!
//! Linear in (x, ü) with x = u̇²: at speed u̇ each axis admits the ü interval
//! [(−A_k − P''_k u̇²)/P'_k, (A_k − P''_k u̇²)/P'_k] (ends swapped when P'_k < 0; all ü or none
//! when P'_k = 0, depending on |P''_k|u̇² ≤ A_k); the constraint's interval is their
//! intersection.

use super::{
    Constraint, PhaseRow, UNBOUNDED, axis_acceleration, axis_limits, intersect, line_axis_weight,
    linear_ddu_interval, max_ratio, reciprocals,
};
use crate::kinematics::{PathSample, UMotion};
use crate::stage::Stage;

pub(crate) struct Acceleration {
    limits: [Option<f64>; 3],
    /// 1/limit per axis.
    inverse_limits: [Option<f64>; 3],
}

impl Acceleration {
    pub(crate) fn new(stage: &Stage) -> Self {
        Acceleration {
            limits: axis_limits(stage, 2),
            inverse_limits: reciprocals(&axis_limits(stage, 2)),
        }
    }
}

impl Constraint for Acceleration {
    fn name(&self) -> &'static str {
        "acceleration"
    }
    fn order(&self) -> usize {
        2
    }
    fn utilisation(&self, sample: &PathSample, motion: &UMotion) -> f64 {
        let a = axis_acceleration(sample, motion.0[0], motion.0[1]);
        max_ratio(&a, &self.inverse_limits)
    }
    fn line_weight(&self, sample: &PathSample) -> Option<f64> {
        Some(line_axis_weight(sample, &self.inverse_limits))
    }
    /// One row per limited axis: (P''ₖ/Aₖ, P'ₖ/Aₖ).
    fn phase_rows(&self, sample: &PathSample, rows: &mut Vec<PhaseRow>) -> bool {
        for k in 0..3 {
            if let Some(inv) = self.inverse_limits[k] {
                rows.push([sample.d[2][k] * inv, sample.d[1][k] * inv]);
            }
        }
        true
    }
    fn ddu_bounds(&self, sample: &PathSample, ud: f64) -> Option<(f64, f64)> {
        let x = ud * ud;
        let mut out = UNBOUNDED;
        for k in 0..3 {
            if let Some(limit) = self.limits[k] {
                let rest = sample.d[2][k] * x;
                let slope = sample.d[1][k];
                out = intersect(out, linear_ddu_interval(rest, slope, -limit, limit));
            }
        }
        Some(out)
    }
}
