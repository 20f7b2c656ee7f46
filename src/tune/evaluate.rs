//! One evaluation: every program planned on the stage with a candidate's limits
//! ([`crate::pipeline::plan_program`]) and its setpoints simulated on the stage's loop model
//! ([`crate::simulate::simulate`], contour error from the program's path), in process.

use super::limits::Limits;
use super::{Program, TuneError, TuneOptions};
use crate::simulate::{SimOptions, simulate};
use crate::stage::Stage;
use rayon::prelude::*;
use serde::Serialize;

/// Which search step made a candidate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// The stage's velocity and acceleration only.
    VelocityAcceleration,
    /// j = a/τ, s = j/τ, c = s/τ.
    TimeConstant,
    /// j = a/τ alone.
    JerkOnly,
    /// One order of the best time-constant candidate raised by a factor.
    Refined,
}

/// One program's result under a candidate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProgramResult {
    /// The program's name.
    pub program: String,
    /// Planned duration (s).
    pub duration_s: f64,
    /// Peak contour error, distance from the program's path (stage units).
    pub contour_peak: f64,
    /// Peak residual |r_N − y| after the last setpoint (stage units).
    pub residual_peak: f64,
}

/// One plan + simulate evaluation of every program, kept whatever its outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Which step made it.
    pub family: Family,
    /// Its time constant (s), for the two time-constant families.
    pub tau_s: Option<f64>,
    /// For [`Family::Refined`]: the raised order (3 jerk … 5 crackle) and its factor.
    pub raised: Option<(usize, f64)>,
    /// The candidate's limits.
    pub limits: Limits,
    /// Total planned duration of the programs (s); NaN when planning failed.
    pub duration_s: f64,
    /// Largest peak contour error over the programs (stage units).
    pub contour_peak: f64,
    /// Largest residual peak over the programs (stage units).
    pub residual_peak: f64,
    /// Meets the contour (and residual) budget.
    pub feasible: bool,
    /// Per program.
    pub programs: Vec<ProgramResult>,
    /// Why the candidate could not be planned or simulated (then infeasible).
    pub error: Option<String>,
}

/// What a candidate is before it runs.
#[derive(Debug, Clone, Copy)]
pub(super) struct Candidate {
    pub(super) family: Family,
    pub(super) tau_s: Option<f64>,
    pub(super) raised: Option<(usize, f64)>,
    pub(super) limits: Limits,
}

/// Evaluates `candidates` in parallel (each one's programs in parallel too), in order.
pub(super) fn evaluate_all(
    candidates: &[Candidate],
    programs: &[Program],
    stage: &Stage,
    options: &TuneOptions,
    progress: &(dyn Fn() + Sync),
) -> Vec<Result<Evaluation, TuneError>> {
    candidates
        .par_iter()
        .map(|c| {
            let e = evaluate(c, programs, stage, options);
            progress();
            e
        })
        .collect()
}

/// Plans and simulates every program under one candidate. A failure is an `Err` (the caller
/// decides whether it ends the search or is kept as an infeasible evaluation).
fn evaluate(
    candidate: &Candidate,
    programs: &[Program],
    stage: &Stage,
    options: &TuneOptions,
) -> Result<Evaluation, TuneError> {
    let tuned = candidate.limits.apply(stage);
    let results: Vec<ProgramResult> = programs
        .par_iter()
        .map(|p| run_program(p, &tuned, options))
        .collect::<Result<_, _>>()?;
    let duration_s = results.iter().map(|r| r.duration_s).sum();
    let contour_peak = results.iter().map(|r| r.contour_peak).fold(0.0, f64::max);
    let residual_peak = results.iter().map(|r| r.residual_peak).fold(0.0, f64::max);
    let feasible = contour_peak <= options.max_contour_error
        && options.max_residual.is_none_or(|r| residual_peak <= r);
    Ok(Evaluation {
        family: candidate.family,
        tau_s: candidate.tau_s,
        raised: candidate.raised,
        limits: candidate.limits,
        duration_s,
        contour_peak,
        residual_peak,
        feasible,
        programs: results,
        error: None,
    })
}

fn run_program(
    program: &Program,
    stage: &Stage,
    options: &TuneOptions,
) -> Result<ProgramResult, TuneError> {
    let plan = crate::pipeline::plan_program(&program.name, &program.source, stage, &options.job)
        .map_err(|e| TuneError::Plan {
        program: program.name.clone(),
        source: Box::new(e),
    })?;
    let sim = SimOptions {
        settle_s: options.settle_s,
        settle_band: options.max_residual.unwrap_or(options.max_contour_error),
        max_contour_error: Some(options.max_contour_error),
        near: None,
    };
    let mut rows = plan.setpoint_rows();
    let report = simulate(
        &program.name,
        &mut rows,
        stage,
        Some(plan.toolpath()),
        &sim,
        &mut |_| Ok(()),
    )
    .map_err(|e| TuneError::Simulate {
        program: program.name.clone(),
        source: Box::new(e),
    })?;
    Ok(ProgramResult {
        program: program.name.clone(),
        duration_s: plan.duration_s(),
        contour_peak: report.contour.peak,
        residual_peak: report.residual.peak,
    })
}

impl Evaluation {
    /// An evaluation that failed, kept in the record as infeasible.
    pub(super) fn failed(candidate: &Candidate, error: &TuneError) -> Evaluation {
        Evaluation {
            family: candidate.family,
            tau_s: candidate.tau_s,
            raised: candidate.raised,
            limits: candidate.limits,
            duration_s: f64::NAN,
            contour_peak: f64::NAN,
            residual_peak: f64::NAN,
            feasible: false,
            programs: Vec::new(),
            error: Some(error.to_string()),
        }
    }
}
