//! `nanofeed tune`: choose a stage's jerk, jounce and crackle limits from its own loop model,
//! for a contour-error budget.
//!
//! Problem: over limits L (per axis jerk j, jounce s, crackle c; v and a stay the stage's),
//! minimise T(L) = Σ_programs planned duration subject to
//! e(L) = max_programs peak contour error ≤ E (simulated, distance from the program's path)
//! and, optionally, r(L) = max_programs residual peak after the last setpoint ≤ R.
//!
//! Structure used (and checked, see [`Break`]): lowering limits lengthens the plan and smooths
//! the force, so T falls and e rises as the limits rise — mostly. The search is therefore
//! one-dimensional first, in one time constant τ per axis (j = a/τ, s = j/τ, c = s/τ, see
//! [`limits`]): the velocity/acceleration-only plan first (if it meets the budget it is the
//! answer and no higher-order limit is written); else a geometric grid of [`GRID_POINTS`] τ in
//! [τ_min, τ_max] = [servo period, [`TAU_MAX_MODE_PERIODS`]/f₁] (f₁ the slowest axis's first
//! mode), evaluated in parallel; then [`BISECT_ROUNDS`] trisections of the bracket between
//! the last infeasible and the first feasible τ; then each order of the best candidate raised
//! by [`RAISE_FACTORS`]. The jerk-only family (j = a/τ, no jounce or crackle) is searched the
//! same way beside it, and its fastest feasible point is reported as the jerk-only answer.
//! The choice is the fastest feasible evaluation of all of them.
//!
//! Preconditions: every present axis has `[axes.*.piezo]` and `[axes.*.control]`
//! ([`TuneError::NoPlant`], [`TuneError::NoControl`]). When no candidate meets the budget the
//! result is [`TuneError::Infeasible`] with the smallest error reached (the floor: the loop's
//! error with the slowest limits, τ = τ_max). At most [`MAX_EVALUATIONS`] evaluations, each
//! one plan + simulate of every program.

mod evaluate;
pub mod limits;
mod search;
pub mod stage_file;

pub use evaluate::{Evaluation, Family, ProgramResult};
pub use limits::{Limits, OrderLimits};
pub use search::{BISECT_ROUNDS, Break, GRID_POINTS, MAX_EVALUATIONS, RAISE_FACTORS};

use crate::pipeline::{JobError, JobOptions};
use crate::simulate::SimError;
use crate::stage::{AXIS_NAMES, Stage};
use evaluate::Candidate;
use search::Search;
use serde::Serialize;

/// τ_max in periods of the slowest axis's first mode: the jerk ramps over this many
/// resonance periods, so the force changes far slower than the flexure rings (jerk-only:
/// j = a·f₁/100, 8·10⁵ µm/s³ on the built-in stage, below the paper's 10⁶).
pub const TAU_MAX_MODE_PERIODS: f64 = 100.0;

/// A program to tune for: its name (for diagnostics) and text.
#[derive(Debug, Clone)]
pub struct Program {
    /// Name in diagnostics and the report.
    pub name: String,
    /// The program text (G-code or spline path).
    pub source: String,
}

/// The budget and how the programs are read.
#[derive(Debug, Clone)]
pub struct TuneOptions {
    /// E: the largest peak contour error allowed (stage units).
    pub max_contour_error: f64,
    /// R: the largest residual peak after the last setpoint (stage units); `None`: any.
    pub max_residual: Option<f64>,
    /// Simulated time after the last setpoint (s), for the residual.
    pub settle_s: f64,
    /// Parsing, scaling and planner options for every plan.
    pub job: JobOptions,
}

/// The searched range of time constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TauRange {
    /// τ_min: the servo period (s); limits this high do not bind.
    pub min_s: f64,
    /// τ_max = [`TAU_MAX_MODE_PERIODS`]/f₁ (s): the slowest sensible limits.
    pub max_s: f64,
    /// f₁: the lowest first-mode frequency over the axes (Hz).
    pub first_mode_hz: f64,
}

impl TauRange {
    /// The range for `stage` (whose axes all have a piezo model).
    pub fn for_stage(stage: &Stage) -> TauRange {
        let first_mode_hz = stage
            .present_axes()
            .filter_map(|(_, a)| a.piezo.as_ref())
            .map(|p| {
                (p.flexure_stiffness_n_per_m / p.moving_mass_kg).sqrt()
                    / (2.0 * std::f64::consts::PI)
            })
            .fold(f64::INFINITY, f64::min);
        TauRange {
            min_s: stage.period_s(),
            max_s: TAU_MAX_MODE_PERIODS / first_mode_hz,
            first_mode_hz,
        }
    }

    /// `n` ≥ 2 time constants spaced geometrically from `min_s` to `max_s`.
    pub fn grid(&self, n: usize) -> impl Iterator<Item = f64> + use<> {
        let (lo, ratio) = (self.min_s, self.max_s / self.min_s);
        (0..n).map(move |k| lo * ratio.powf(k as f64 / (n - 1) as f64))
    }
}

/// The search's outcome: every evaluation, the choice and the jerk-only answer.
#[derive(Debug, Clone, Serialize)]
pub struct Tuned {
    /// Every evaluation, in the order made.
    pub evaluations: Vec<Evaluation>,
    /// Index of the chosen (fastest feasible) evaluation.
    pub chosen: usize,
    /// Index of the fastest feasible jerk-only evaluation (`None` when velocity and
    /// acceleration alone meet the budget, or no jerk limit in range does).
    pub jerk_only: Option<usize>,
    /// The searched time constants.
    pub range: TauRange,
    /// Neighbouring evaluations that broke the monotone structure.
    pub breaks: Vec<Break>,
}

impl Tuned {
    /// The chosen evaluation.
    pub fn best(&self) -> &Evaluation {
        &self.evaluations[self.chosen]
    }
    /// The fastest feasible jerk-only evaluation.
    pub fn best_jerk_only(&self) -> Option<&Evaluation> {
        self.jerk_only.map(|k| &self.evaluations[k])
    }
}

/// Why tuning produced no limits (exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// An axis has no plant model (its name).
    #[error(
        "axis {0} has no [axes.{0}.piezo] table: tune simulates the stage's plant (moving \
         mass, flexure stiffness, damping)"
    )]
    NoPlant(String),
    /// An axis has no controller model (its name).
    #[error(
        "axis {0} has no [axes.{0}.control] table: tune chooses limits on the stage's own \
         loop model; describe the real controller there (an empty [axes.{0}.control] table \
         accepts the default tuning that `nanofeed simulate` reports)"
    )]
    NoControl(String),
    /// A budget that is not a positive finite number (the message).
    #[error("{0}")]
    Budget(String),
    /// No programs were given.
    #[error("no programs to tune for")]
    NoPrograms,
    /// A program could not be planned on the stage.
    #[error("{program}: {source}")]
    Plan {
        /// The program's name.
        program: String,
        /// The pipeline's error.
        source: Box<JobError>,
    },
    /// A plan could not be simulated.
    #[error("{program}: {source}")]
    Simulate {
        /// The program's name.
        program: String,
        /// The simulation's error.
        source: Box<SimError>,
    },
    /// No limits within range meet the budget.
    #[error(
        "no limits within range meet the budget: the smallest peak contour error reached is \
         {floor_contour:.4e} (residual {floor_residual:.4e}) against E = {max_contour_error:.4e}{residual} \
         (stage units), with the slowest limits tried: j = a/τ, s = j/τ, c = s/τ at \
         τ = {tau_max_s:.4e} s ({periods} periods of the first mode, {first_mode_hz:.1} Hz); \
         {evaluations} evaluations",
        periods = TAU_MAX_MODE_PERIODS,
        residual = max_residual.map_or(String::new(), |r| format!(", R = {r:.4e}"))
    )]
    Infeasible {
        /// The smallest peak contour error of any evaluation.
        floor_contour: f64,
        /// Its residual peak.
        floor_residual: f64,
        /// E.
        max_contour_error: f64,
        /// R.
        max_residual: Option<f64>,
        /// τ_max (s).
        tau_max_s: f64,
        /// f₁ (Hz).
        first_mode_hz: f64,
        /// Evaluations made.
        evaluations: usize,
        /// Every evaluation, for a report.
        record: Vec<Evaluation>,
    },
}

/// Searches the limits for `programs` on `stage`; `progress` is called after each evaluation.
pub fn tune(
    programs: &[Program],
    stage: &Stage,
    options: &TuneOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Tuned, TuneError> {
    check_preconditions(programs, stage, options)?;
    let range = TauRange::for_stage(stage);
    let mut search = Search {
        programs,
        stage,
        options,
        progress,
        evaluations: Vec::new(),
    };
    let va = Candidate {
        family: Family::VelocityAcceleration,
        tau_s: None,
        raised: None,
        limits: Limits::velocity_acceleration(stage),
    };
    // The stage's own v/a plan must plan and simulate: its errors are the program's.
    search.run(&[va], true)?;
    if !search.evaluations[0].feasible {
        search.time_constants(&range)?;
        search.refine()?;
    }
    let Some(chosen) = search.fastest(|_| true) else {
        return Err(infeasible(search.evaluations, options, &range));
    };
    let jerk_only = search.fastest(|e| e.family == Family::JerkOnly);
    let breaks = search.breaks();
    Ok(Tuned {
        evaluations: search.evaluations,
        chosen,
        jerk_only,
        range,
        breaks,
    })
}

fn check_preconditions(
    programs: &[Program],
    stage: &Stage,
    options: &TuneOptions,
) -> Result<(), TuneError> {
    if programs.is_empty() {
        return Err(TuneError::NoPrograms);
    }
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(TuneError::Budget(format!(
                "{name} must be a finite number > 0, got {v}"
            )))
        }
    };
    positive("--max-contour-error", options.max_contour_error)?;
    if let Some(r) = options.max_residual {
        positive("--max-residual", r)?;
    }
    positive("the settling time", options.settle_s)?;
    for (k, axis) in stage.present_axes() {
        let name = AXIS_NAMES[k].to_string();
        if axis.piezo.is_none() {
            return Err(TuneError::NoPlant(name));
        }
        if axis.control.is_none() {
            return Err(TuneError::NoControl(name));
        }
    }
    Ok(())
}

fn infeasible(record: Vec<Evaluation>, options: &TuneOptions, range: &TauRange) -> TuneError {
    let floor = record
        .iter()
        .filter(|e| e.contour_peak.is_finite())
        .min_by(|a, b| a.contour_peak.total_cmp(&b.contour_peak));
    TuneError::Infeasible {
        floor_contour: floor.map_or(f64::NAN, |e| e.contour_peak),
        floor_residual: floor.map_or(f64::NAN, |e| e.residual_peak),
        max_contour_error: options.max_contour_error,
        max_residual: options.max_residual,
        tau_max_s: range.max_s,
        first_mode_hz: range.first_mode_hz,
        evaluations: record.len(),
        record,
    }
}
