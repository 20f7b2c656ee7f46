//! The JSON report of `nanofeed plan --report FILE.json` (stable, version 1):
//!
//! ```text
//! { "version": 1,
//!   "program": "part.ngc", "units": "um",
//!   "duration_s": D, "optimal_s": D*|null, "ratio": D/D*|null,
//!   "bound_s": B|null, "bound_ratio": D/B|null  (B: lower bound under every limit),
//!   "knots": number of feedrate knots, "scans": [{"scan": 1, "duration_s": …}, …],
//!   "samples": N, "period_s": T, "peak_feed": units/s, "util_feed": …|null,
//!   "axes": [{"axis": "x", "peak_v": …, "peak_a": …, "peak_j": …, "peak_s": …, "peak_c": …,
//!             "util_v": …|null, "util_a": …|null, "util_j": …|null, "util_s": …|null,
//!             "util_c": …|null, "util_piezo": …|null}, …],
//!   "max_utilisation": largest utilisation of any limit (every order, piezo, feed) that the
//!     samples can verify (an order whose rounding hides its limit at this rate is left out;
//!     its `util_*` shows the noise and the warnings name it),
//!   "blocks": [{"line": 12, "time_s": …, "peak_feed": …}, …],   (order of execution)
//!   "planning_s": wall time of the whole job (reading the program to writing the report),
//!   "phases": {"reading_s": …, "reference_s": …, "search_s": …, "verification_s": …,
//!              "emission_s": …, "other_s": …}   (disjoint; they add up to planning_s),
//!   "warnings": [...], "repairs": [...],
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
use crate::pipeline::PlanRecord;
use crate::stage::{AXIS_NAMES, Stage};
use serde::Serialize;

/// Value of the report's `version` field.
pub const REPORT_VERSION: u32 = 1;

/// The planned duration after one scan of the planner's search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScanRow {
    /// Scan number, from 1.
    pub scan: usize,
    /// Planned duration after that scan (s).
    pub duration_s: f64,
}

/// Peaks and utilisations of one axis, measured on the emitted samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxisReport {
    /// `x`, `y` or `z`.
    pub axis: &'static str,
    /// Largest |velocity| (stage units/s).
    pub peak_v: f64,
    /// Largest |acceleration| (stage units/s²).
    pub peak_a: f64,
    /// Largest |jerk| (stage units/s³).
    pub peak_j: f64,
    /// Largest |jounce| (stage units/s⁴).
    pub peak_s: f64,
    /// Largest |crackle| (stage units/s⁵).
    pub peak_c: f64,
    /// `peak_v` / velocity limit.
    pub util_v: Option<f64>,
    /// `peak_a` / acceleration limit.
    pub util_a: Option<f64>,
    /// `peak_j` / jerk limit (`None` when the stage sets none).
    pub util_j: Option<f64>,
    /// `peak_s` / jounce limit (`None` when the stage sets none).
    pub util_s: Option<f64>,
    /// `peak_c` / crackle limit (`None` when the stage sets none).
    pub util_c: Option<f64>,
    /// Largest force demand as a share of the piezo envelope (null without a piezo block).
    pub util_piezo: Option<f64>,
}

/// Wall time (s) of a job phase by phase: disjoint spans of the job's wall time, so that
/// they add up to the report's `planning_s` ([`JobPhases::total_s`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct JobPhases {
    /// Reading the program: the file, parsing, interpreting, blending and smoothing into the
    /// toolpath, scaling into the stage (`--fit` reads it twice), the travel check.
    pub reading_s: f64,
    /// The time-optimal reference of every section ([`crate::planner::PlanningPhases`]).
    pub reference_s: f64,
    /// The knot search of every section, with the planner's dense check and local repairs.
    pub search_s: f64,
    /// Sampling at the servo rate, the independent check and its repairs.
    pub verification_s: f64,
    /// Sampling, formatting and writing the setpoints.
    pub emission_s: f64,
    /// Everything else of the job's wall time: loading the stage, opening and committing
    /// outputs, the recording, assembling the plan and the report (the wall time less the
    /// other phases; never negative, since the phases are disjoint spans of it).
    pub other_s: f64,
}

impl JobPhases {
    /// The sum of the phases (the job's wall time once [`PlanReport::with_wall_time`] set
    /// `other_s`).
    pub fn total_s(&self) -> f64 {
        self.reading_s
            + self.reference_s
            + self.search_s
            + self.verification_s
            + self.emission_s
            + self.other_s
    }
}

/// The JSON report of a plan (the module docs list its stable fields).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport {
    /// [`REPORT_VERSION`].
    pub version: u32,
    /// Program name as given (file name or `<stdin>`).
    pub program: String,
    /// The stage's length unit (`nm`, `um`, `mm`).
    pub units: &'static str,
    /// Planned duration D (s).
    pub duration_s: f64,
    /// Time-optimal reference duration D* (s), when computed.
    pub optimal_s: Option<f64>,
    /// D / D*.
    pub ratio: Option<f64>,
    /// Lower bound B on the duration under every limit (s, see [`crate::bound`]), when known.
    pub bound_s: Option<f64>,
    /// D / B.
    pub bound_ratio: Option<f64>,
    /// Number of feedrate knots over all sections.
    pub knots: usize,
    /// Duration after each scan of the search.
    pub scans: Vec<ScanRow>,
    /// Number of emitted samples.
    pub samples: u64,
    /// Sample period T (s).
    pub period_s: f64,
    /// Largest tangential speed |Δx|/T (stage units/s).
    pub peak_feed: f64,
    /// `peak_feed` / the stage's feed cap (`None` without one).
    pub util_feed: Option<f64>,
    /// Per-axis peaks, for the stage's present axes.
    pub axes: Vec<AxisReport>,
    /// Largest utilisation of any limit (every order, piezo, feed).
    pub max_utilisation: f64,
    /// Time and peak feed per source block, in order of execution.
    pub blocks: Vec<BlockStat>,
    /// Wall time of the job (s): the sum of [`Self::phases`].
    pub planning_s: f64,
    /// Wall time per phase (reading, reference, search, servo-rate verification, emission,
    /// the rest), adding up to `planning_s`.
    pub phases: JobPhases,
    /// Parser and pipeline warnings, rendered.
    pub warnings: Vec<String>,
    /// Slow-downs applied to pass the servo-rate check, described.
    pub repairs: Vec<String>,
    /// Largest measured distance of the planned toolpath from the programmed one (stage
    /// units; 0 on the exact path).
    pub max_path_deviation: f64,
    /// One entry per blend or smoothed run: its block and measured deviation.
    pub deviations: Vec<crate::path::BlockDeviation>,
}

impl PlanReport {
    /// The report of a verified plan and what its emission wrote.
    pub fn new(
        program: &str,
        stage: &Stage,
        verified: &dyn PlanRecord,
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
            .filter(|r| r.quantity.time_order().is_some() && r.verifiable)
            .filter_map(|r| r.utilisation)
            .fold(0.0, f64::max);
        let plan = verified.plan();
        let duration_s = verified.duration_s();
        let optimal_s = plan.optimal_s.is_finite().then_some(plan.optimal_s);
        let bound_s = plan.bound_s.is_finite().then_some(plan.bound_s);
        PlanReport {
            version: REPORT_VERSION,
            program: program.to_string(),
            units: stage.units.symbol(),
            duration_s,
            optimal_s,
            ratio: optimal_s.filter(|&o| o > 0.0).map(|o| duration_s / o),
            bound_s,
            bound_ratio: bound_s.filter(|&b| b > 0.0).map(|b| duration_s / b),
            knots: plan.knot_count,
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
            planning_s: 0.0,
            phases: JobPhases {
                reference_s: plan.phases.reference_s,
                search_s: plan.phases.search_s,
                verification_s: plan.phases.verification_s,
                emission_s: emitted.emission_s,
                ..JobPhases::default()
            },
            warnings: verified.warnings().to_vec(),
            repairs: verified.repairs().to_vec(),
            max_path_deviation: verified.toolpath().max_deviation(),
            deviations: verified.toolpath().deviations.clone(),
        }
        .with_wall_time(0.0, 0.0)
    }

    /// Sets the phases the plan cannot know: `reading_s`, the time the program took to read,
    /// and `other_s`, what `wall_s` (the job's wall time, measured around every phase) leaves
    /// over; `planning_s` becomes their sum, `wall_s` up to rounding. With a `wall_s` below
    /// the phases' sum (e.g. 0: unknown), `other_s` is 0 and `planning_s` the phases' sum.
    pub fn with_wall_time(mut self, reading_s: f64, wall_s: f64) -> PlanReport {
        self.phases.reading_s = reading_s;
        self.phases.other_s = 0.0;
        self.phases.other_s = (wall_s - self.phases.total_s()).max(0.0);
        self.planning_s = self.phases.total_s();
        self
    }

    /// The short summary printed on stderr.
    pub fn summary(&self) -> String {
        let vs_optimal = match (self.optimal_s, self.ratio) {
            (Some(o), Some(r)) => format!(", optimal bound {o:.6} s (ratio {r:.4})"),
            _ => String::new(),
        };
        let vs_bound = match (self.bound_s, self.bound_ratio) {
            (Some(b), Some(r)) => format!(", bound under every limit {b:.6} s (ratio {r:.4})"),
            _ => String::new(),
        };
        let deviation = match self
            .deviations
            .iter()
            .max_by(|a, b| a.deviation.total_cmp(&b.deviation))
        {
            Some(worst) => format!(
                "largest deviation from the programmed path {:.6} {} (line {})",
                self.max_path_deviation, self.units, worst.line
            ),
            None => "exact path (no deviation from the programmed path)".to_string(),
        };
        format!(
            "duration {:.6} s{vs_optimal}{vs_bound}; {} samples at {} Hz; peak feed {:.6} {}/s; \
             peak utilisation {:.1} %; {deviation}; planned in {:.3} s",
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
