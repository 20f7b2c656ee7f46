//! Tangential feed: |P'|·u̇ ≤ min(feed cap of the block at the sample, stage feed cap).
//!
//! The block's cap comes from its F word (∞ for rapids, which use the stage limits); the
//! stage's optional `feed` caps everything. Order 1, like `super::velocity`.

use super::{Constraint, EMPTY, PhaseRow, UNBOUNDED};
use crate::kinematics::{PathSample, UMotion};
use crate::stage::Stage;

pub(crate) struct Feed {
    stage_cap: f64,
}

impl Feed {
    pub(crate) fn new(stage: &Stage) -> Self {
        Feed {
            stage_cap: stage.feed.unwrap_or(f64::INFINITY),
        }
    }

    fn cap(&self, sample: &PathSample) -> f64 {
        sample.feed_cap.min(self.stage_cap)
    }
}

impl Constraint for Feed {
    fn name(&self) -> &'static str {
        "feed"
    }
    fn order(&self) -> usize {
        1
    }
    fn utilisation(&self, sample: &PathSample, motion: &UMotion) -> f64 {
        let cap = self.cap(sample);
        if cap.is_infinite() {
            return 0.0;
        }
        sample.d[1].norm() * motion.ud().abs() / cap
    }
    fn line_weight(&self, sample: &PathSample) -> Option<f64> {
        let cap = self.cap(sample);
        Some(if cap.is_infinite() {
            0.0
        } else {
            sample.d[1].norm() / cap
        })
    }
    /// One row: U² = (|P'|/cap)²·u̇² (0 without a cap).
    fn phase_rows(&self, sample: &PathSample, rows: &mut Vec<PhaseRow>) -> bool {
        let cap = self.cap(sample);
        let w = if cap.is_infinite() {
            0.0
        } else {
            sample.d[1].norm() / cap
        };
        rows.push([w * w, 0.0]);
        true
    }
    /// cap / |P'|.
    fn ud_max(&self, sample: &PathSample) -> Option<f64> {
        Some(self.cap(sample) / sample.d[1].norm())
    }
    fn ddu_bounds(&self, sample: &PathSample, ud: f64) -> Option<(f64, f64)> {
        let ok = sample.d[1].norm() * ud.abs() <= self.cap(sample);
        Some(if ok { UNBOUNDED } else { EMPTY })
    }
}
