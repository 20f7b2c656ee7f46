//! The JSON report of `nanofeed plan --report FILE.json` (stable, version 1):
//!
//! ```text
//! { "version": 1,
//!   "program": "part.ngc", "units": "um",
//!   "duration_s": D, "optimal_s": D*|null, "ratio": D/D*|null,
//!   "knots": number of feedrate knots, "scans": [{"scan": 1, "duration_s": …}, …],
//!   "samples": N, "period_s": T, "peak_feed": units/s, "util_feed": …|null,
//!   "axes": [{"axis": "x", "peak_v": …, "peak_a": …, "peak_j": …, "peak_s": …, "peak_c": …,
//!             "util_v": …|null, "util_a": …|null, "util_j": …|null, "util_s": …|null,
//!             "util_c": …|null, "util_piezo": …|null}, …],
//!   "max_utilisation": largest utilisation of any limit (every order, piezo, feed),
//!   "blocks": [{"line": 12, "time_s": …, "peak_feed": …}, …],   (order of execution)
//!   "planning_s": wall time of the planner, "warnings": [...], "repairs": [...],
//!   "max_path_deviation": largest measured distance of the planned toolpath from the
//!     programmed one (blends, smoothed runs; 0 on the exact path), stage units,
//!   "deviations": [{"line": 12, "deviation": …}, …] (one per blend or smoothed run) }
//! ```
//! Peaks and utilisations are measured exactly as `nanofeed check` measures them, on the
//! emitted samples (backward differences Δⁿx/Tⁿ; the feed as |Δx|/T): the report and `check`
//! of the same file agree. util = peak / limit (null when the stage does not limit it); a
//! block's time is its samples × T and its peak feed the planned one.

use super::stream::{BlockStat, EmitSummary};
use crate::check::Quantity;
use crate::pipeline::VerifiedPlan;
use crate::stage::{AXIS_NAMES, Stage};
use serde::Serialize;

pub const REPORT_VERSION: u32 = 1;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScanRow {
    pub scan: usize,
    pub duration_s: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxisReport {
    pub axis: &'static str,
    pub peak_v: f64,
    pub peak_a: f64,
    pub peak_j: f64,
    pub peak_s: f64,
    pub peak_c: f64,
    pub util_v: Option<f64>,
    pub util_a: Option<f64>,
    pub util_j: Option<f64>,
    pub util_s: Option<f64>,
    pub util_c: Option<f64>,
    /// Largest force demand as a share of the piezo envelope (null without a piezo block).
    pub util_piezo: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport {
    pub version: u32,
    pub program: String,
    pub units: &'static str,
    pub duration_s: f64,
    pub optimal_s: Option<f64>,
    pub ratio: Option<f64>,
    pub knots: usize,
    pub scans: Vec<ScanRow>,
    pub samples: u64,
    pub period_s: f64,
    pub peak_feed: f64,
    pub util_feed: Option<f64>,
    pub axes: Vec<AxisReport>,
    pub max_utilisation: f64,
    pub blocks: Vec<BlockStat>,
    pub planning_s: f64,
    pub warnings: Vec<String>,
    pub repairs: Vec<String>,
    pub max_path_deviation: f64,
    pub deviations: Vec<crate::path::BlockDeviation>,
}

impl PlanReport {
    /// The report of a verified plan and what its emission wrote.
    pub fn new(
        program: &str,
        stage: &Stage,
        verified: &VerifiedPlan,
        emitted: &EmitSummary,
    ) -> PlanReport {
        let check = verified.check_report();
        let row = |axis: &str, q: Quantity| {
            check
                .rows
                .iter()
                .find(|r| r.axis == axis && r.quantity == q)
        };
        let peak = |axis: &str, q: Quantity| row(axis, q).map_or(0.0, |r| r.peak);
        let util = |axis: &str, q: Quantity| row(axis, q).and_then(|r| r.utilisation);
        let axes: Vec<AxisReport> = stage
            .present_axes()
            .map(|(k, _)| {
                let a = AXIS_NAMES[k];
                let [v, acc, j, sn, c] = Quantity::DERIVATIVES;
                AxisReport {
                    axis: a,
                    peak_v: peak(a, v),
                    peak_a: peak(a, acc),
                    peak_j: peak(a, j),
                    peak_s: peak(a, sn),
                    peak_c: peak(a, c),
                    util_v: util(a, v),
                    util_a: util(a, acc),
                    util_j: util(a, j),
                    util_s: util(a, sn),
                    util_c: util(a, c),
                    util_piezo: util(a, Quantity::PiezoForce),
                }
            })
            .collect();
        let max_utilisation = check
            .rows
            .iter()
            .filter(|r| r.quantity.time_order().is_some())
            .filter_map(|r| r.utilisation)
            .fold(0.0, f64::max);
        let plan = verified.plan();
        let duration_s = verified.duration_s();
        let optimal_s = plan.optimal_s.is_finite().then_some(plan.optimal_s);
        PlanReport {
            version: REPORT_VERSION,
            program: program.to_string(),
            units: stage.units.symbol(),
            duration_s,
            optimal_s,
            ratio: optimal_s.filter(|&o| o > 0.0).map(|o| duration_s / o),
            knots: plan.knots.len(),
            scans: plan
                .scans
                .iter()
                .map(|s| ScanRow {
                    scan: s.scan,
                    duration_s: s.duration_s,
                })
                .collect(),
            samples: emitted.samples,
            period_s: emitted.period_s,
            peak_feed: peak("path", Quantity::Feed),
            util_feed: util("path", Quantity::Feed),
            axes,
            max_utilisation,
            blocks: emitted.blocks.clone(),
            planning_s: plan.planning_s,
            warnings: verified.warnings().to_vec(),
            repairs: verified.repairs().to_vec(),
            max_path_deviation: verified.toolpath().max_deviation(),
            deviations: verified.toolpath().deviations.clone(),
        }
    }

    /// The short summary printed on stderr.
    pub fn summary(&self) -> String {
        let vs_optimal = match (self.optimal_s, self.ratio) {
            (Some(o), Some(r)) => format!(", optimal bound {o:.6} s (ratio {r:.4})"),
            _ => String::new(),
        };
        format!(
            "duration {:.6} s{vs_optimal}; {} samples at {} Hz; peak feed {:.6} {}/s; \
             peak utilisation {:.1} %; planned in {:.3} s",
            self.duration_s,
            self.samples,
            1.0 / self.period_s,
            self.peak_feed,
            self.units,
            100.0 * self.max_utilisation,
            self.planning_s
        )
    }
}
