//! The whole job as one call, in the spirit of ruckig's `calculate` and toppra's
//! `compute_trajectory`: a program (or a toolpath) and a stage in, a [`VerifiedPlan`] out.
//!
//! parse → scale or fit into the stage → travel check (located at the offending block) →
//! plan ([`crate::planner`]) → servo-rate check (`servo_check`: the trajectory sampled at
//! t = k·T exactly as the emitter will, run through the independent checker, repaired or
//! refused) → duration cross-check (the trajectory's own ∫du/u̇ against the planner's).
//!
//! A [`VerifiedPlan`] can only be made by passing that check, and it is the only thing the
//! emitter ([`crate::emit::emit`]) accepts: a trajectory that violates a limit at its own
//! servo samples is never written. [`stream`] does the same job batch by batch, each batch
//! verified before it is handed on, for programs too long to hold planned whole.

mod corners;
pub(crate) mod servo_check;
pub mod stream;

use crate::check::CheckReport;
use crate::constraints::travel::check_travel;
use crate::diag::{Diagnostic, Severity};
use crate::path::Toolpath;
use crate::path::builder::CornerVariant;
use crate::planner::{self, Plan, PlanError, PlannerKind, PlannerOptions};
use crate::program::{ParseOptions, parse_program_variant};
use crate::stage::Stage;
use crate::trajectory::{Section, Trajectory};
pub use servo_check::ServoCheckError;

/// The trajectory integrates ∫du/u̇ on its own; a disagreement with the planner's time beyond
/// this relative amount means one of the two integrations is wrong (reported as a warning).
const DURATION_AGREEMENT_REL: f64 = 1e-6;

/// How a program is brought into the stage's coordinates before planning.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Scaling {
    /// As written.
    #[default]
    AsWritten,
    /// Multiplied by a factor about the origin.
    Scale(f64),
    /// Scaled (by the factor, or as large as fits) and centred in the stage's travel.
    Fit(Option<f64>),
}

/// Everything that decides a job besides the program and the stage.
#[derive(Debug, Clone, Default)]
pub struct JobOptions {
    /// How the program text is read.
    pub parse: ParseOptions,
    /// Scaling into the stage.
    pub scaling: Scaling,
    /// The planner's options.
    pub planner: PlannerOptions,
    /// A plan with more servo samples than this is refused before its servo-rate check
    /// samples it (a plan far slower than its feeds promised, e.g. one that crawls into a
    /// piezo's retracted end); `None`: no bound.
    pub max_samples: Option<u64>,
}

/// Why a job produced no plan. Program errors are located diagnostics.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// The program could not be read, or leaves the stage's travel (located).
    #[error("{}", .0.render(Severity::Error))]
    Program(Box<Diagnostic>),
    /// `Scaling` could not be applied.
    #[error("{0}")]
    Scaling(String),
    /// The planner found no feasible profile.
    #[error("planning failed: {0}")]
    Plan(#[from] PlanError),
    /// The servo-rate samples could not be made to pass.
    #[error("the plan failed its servo-rate check: {0}")]
    ServoCheck(#[from] ServoCheckError),
    /// The plan needs more servo samples than allowed.
    #[error(
        "the plan has {samples:.0} samples ({duration_s:.6} s at the servo period), more than the {limit} allowed"
    )]
    TooManySamples {
        /// Samples the plan would need.
        samples: f64,
        /// Its planned duration (s).
        duration_s: f64,
        /// The bound (`JobOptions::max_samples`).
        limit: u64,
    },
}

/// A plan whose servo-rate samples passed every limit of the stage it was planned for.
pub struct VerifiedPlan {
    toolpath: Toolpath,
    trajectory: Trajectory,
    plan: Plan,
    period_s: f64,
    check: CheckReport,
    warnings: Vec<String>,
    repairs: Vec<String>,
}

impl VerifiedPlan {
    /// The toolpath the plan follows (after scaling).
    pub fn toolpath(&self) -> &Toolpath {
        &self.toolpath
    }
    /// The verified trajectory (evaluate with `at_time`, sample with `samples`).
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }
    /// The planner's record: knots, scans, the reference, per-section statistics.
    /// Its `sections` have moved into [`Self::trajectory`].
    pub fn plan(&self) -> &Plan {
        &self.plan
    }
    /// The servo period the trajectory was verified at (the emitter samples at it).
    pub fn period_s(&self) -> f64 {
        self.period_s
    }
    /// Total time (s).
    pub fn duration_s(&self) -> f64 {
        self.trajectory.duration_s()
    }
    /// The independent checker's report on the very samples the emitter writes.
    pub fn check_report(&self) -> &CheckReport {
        &self.check
    }
    /// Program warnings (rendered) and the pipeline's own notes.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// What the planner and the servo check repaired, one line each.
    pub fn repairs(&self) -> &[String] {
        &self.repairs
    }
    /// The setpoints the emitter writes (t = k·T, positions), as rows for
    /// [`crate::simulate::simulate`] without a file in between.
    pub fn setpoint_rows(&self) -> impl crate::check::input::RowSource + '_ {
        servo_check::TrajectoryRows::new(&self.trajectory, &self.toolpath, self.period_s)
    }
}

/// What a report needs of a verified plan, whole ([`VerifiedPlan`]) or streamed
/// ([`stream::StreamedPlan`]).
pub trait PlanRecord {
    /// The toolpath the plan follows (after scaling).
    fn toolpath(&self) -> &Toolpath;
    /// The planner's record (its sections have moved on).
    fn plan(&self) -> &Plan;
    /// Total time (s).
    fn duration_s(&self) -> f64;
    /// The independent checker's report on the samples the emitter writes.
    fn check_report(&self) -> &CheckReport;
    /// Program warnings (rendered) and the pipeline's own notes.
    fn warnings(&self) -> &[String];
    /// What the planner and the servo check repaired, one line each.
    fn repairs(&self) -> &[String];
}

impl PlanRecord for VerifiedPlan {
    fn toolpath(&self) -> &Toolpath {
        VerifiedPlan::toolpath(self)
    }
    fn plan(&self) -> &Plan {
        VerifiedPlan::plan(self)
    }
    fn duration_s(&self) -> f64 {
        VerifiedPlan::duration_s(self)
    }
    fn check_report(&self) -> &CheckReport {
        VerifiedPlan::check_report(self)
    }
    fn warnings(&self) -> &[String] {
        VerifiedPlan::warnings(self)
    }
    fn repairs(&self) -> &[String] {
        VerifiedPlan::repairs(self)
    }
}

impl std::fmt::Debug for VerifiedPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VerifiedPlan")
            .field("duration_s", &self.duration_s())
            .field("optimal_s", &self.plan.optimal_s)
            .field("period_s", &self.period_s)
            .field("segments", &self.toolpath.segments.len())
            .field("warnings", &self.warnings)
            .field("repairs", &self.repairs)
            .finish_non_exhaustive()
    }
}

/// Parses `source` (named `name` in diagnostics), scales it and plans it on `stage`.
///
/// ```
/// use nanofeed::pipeline::{JobOptions, plan_program};
/// use nanofeed::program::ParseOptions;
/// use nanofeed::stage::Stage;
///
/// let stage = Stage::builtin_default();
/// // Coordinates in the stage's unit (µm); F in µm/min: 6000 µm/min = 100 µm/s.
/// let options = JobOptions {
///     parse: ParseOptions { program_in_stage_units: true, ..Default::default() },
///     ..Default::default()
/// };
/// let source = "G90 G1 X10 Y10 F6000\nG1 X60 Y10\nM2\n";
/// let plan = plan_program("lines.ngc", source, &stage, &options).unwrap();
/// // Every servo sample passed the independent check before the plan was returned.
/// assert!(plan.check_report().ok);
/// // 14.1 + 50 µm at no more than 100 µm/s.
/// assert!(plan.duration_s() > (200f64.sqrt() + 50.0) / 100.0);
///
/// // A program that leaves the travel is a located error, not a plan.
/// let err = plan_program("far.ngc", "G1 X500 F6000\n", &stage, &options);
/// assert!(err.unwrap_err().to_string().starts_with("far.ngc:1:1: error"));
/// ```
pub fn plan_program(
    name: &str,
    source: &str,
    stage: &Stage,
    options: &JobOptions,
) -> Result<VerifiedPlan, JobError> {
    let (toolpath, warnings) = program_toolpath(name, source, stage, options)?;
    plan_parsed((name, source), toolpath, warnings, stage, options)
}

/// The second half of [`plan_program`]: plans and verifies the toolpath (and its warnings)
/// that [`program_toolpath`] read from `program` (its name and text: corners are chosen by
/// planning variants of it, `corners`), so that a caller that needs the toolpath before
/// planning (to bound its samples, to choose streaming) does not read the program twice.
pub fn plan_parsed(
    (name, source): (&str, &str),
    toolpath: Toolpath,
    warnings: Vec<String>,
    stage: &Stage,
    options: &JobOptions,
) -> Result<VerifiedPlan, JobError> {
    let (toolpath, plan) = corners::fastest(name, source, stage, options, toolpath)?;
    verify_plan(
        toolpath,
        plan,
        stage,
        (&options.planner, options.max_samples),
        warnings,
    )
}

/// The toolpath a plan of the program follows: [`program_toolpath`]'s with its corners chosen
/// by time, as [`plan_program`] chooses them (blend or stop per section). This
/// plans the program (with `options.planner`); a caller that measures a setpoint file against
/// its program (the contour error of `simulate`) needs the path the plan took.
pub fn planned_toolpath(
    name: &str,
    source: &str,
    stage: &Stage,
    options: &JobOptions,
) -> Result<Toolpath, JobError> {
    let (toolpath, _warnings) = program_toolpath(name, source, stage, options)?;
    Ok(corners::fastest(name, source, stage, options, toolpath)?.0)
}

/// The toolpath of a program in stage coordinates (parsed, scaled, inside the travel), with
/// its rendered warnings: the first half of [`plan_program`].
pub fn program_toolpath(
    name: &str,
    source: &str,
    stage: &Stage,
    options: &JobOptions,
) -> Result<(Toolpath, Vec<String>), JobError> {
    program_toolpath_as(name, source, stage, options, Some(CornerVariant::default()))
}

/// [`program_toolpath`] building `variant` of the blended path; `None`: the exact path.
pub(crate) fn program_toolpath_as(
    name: &str,
    source: &str,
    stage: &Stage,
    options: &JobOptions,
    variant: Option<CornerVariant>,
) -> Result<(Toolpath, Vec<String>), JobError> {
    let parse = ParseOptions {
        exact: options.parse.exact || variant.is_none(),
        stage_unit: stage.units,
        stage_axes: std::array::from_fn(|k| stage.axes[k].is_some()),
        homes: [stage.homes.g28, stage.homes.g30],
        ..options.parse.clone()
    };
    let read_variant = |opts: &ParseOptions, v: CornerVariant| {
        parse_program_variant(name, source, opts, v).map_err(|d| JobError::Program(Box::new(d)))
    };
    // The default blend tolerance is the stage's (stage coordinates, after scaling): when the
    // program is scaled by k, it is blended at tolerance / k, with the map found on the exact
    // path (explicit G64 P/Q stay in program units and scale with the geometry).
    let blended_and_scaled = options.scaling != Scaling::AsWritten && !parse.exact;
    let first = read_variant(
        &ParseOptions {
            exact: parse.exact || blended_and_scaled,
            ..parse.clone()
        },
        variant.unwrap_or_default(),
    )?;
    let map = scale_map(&first.toolpath, stage, options.scaling)?;
    let parsed = match map {
        Some((k, _)) if blended_and_scaled => read_variant(
            &ParseOptions {
                blend_tolerance: Some(parse.blend_tolerance_stage() / k),
                ..parse
            },
            variant.unwrap_or_default(),
        )?,
        _ => first,
    };
    let toolpath = match map {
        Some((k, b)) => crate::path::fit::transform(&parsed.toolpath, k, b),
        None => parsed.toolpath,
    };
    if let Err(e) = check_travel(&toolpath, stage) {
        return Err(JobError::Program(Box::new(at_line(
            name,
            source,
            e.line(),
            e.to_string(),
        ))));
    }
    let warnings = parsed
        .warnings
        .iter()
        .map(|w| w.render(Severity::Warning))
        .collect();
    Ok((toolpath, warnings))
}

/// Plans a toolpath already in stage coordinates (travel errors name the block's line only).
pub fn plan_toolpath(
    toolpath: Toolpath,
    stage: &Stage,
    options: &PlannerOptions,
) -> Result<VerifiedPlan, JobError> {
    if let Err(e) = check_travel(&toolpath, stage) {
        return Err(JobError::Scaling(e.to_string()));
    }
    plan_checked(toolpath, stage, (options, None), Vec::new())
}

fn plan_checked(
    toolpath: Toolpath,
    stage: &Stage,
    limits: (&PlannerOptions, Option<u64>),
    warnings: Vec<String>,
) -> Result<VerifiedPlan, JobError> {
    let plan = planner::plan(&toolpath, stage, limits.0)?;
    verify_plan(toolpath, plan, stage, limits, warnings)
}

/// Checks `plan` of `toolpath` at the servo rate (the second half of [`plan_checked`]).
fn verify_plan(
    toolpath: Toolpath,
    mut plan: Plan,
    stage: &Stage,
    (options, max_samples): (&PlannerOptions, Option<u64>),
    mut warnings: Vec<String>,
) -> Result<VerifiedPlan, JobError> {
    let samples = plan.duration_s / stage.period_s();
    if let Some(limit) = max_samples.filter(|&l| samples.is_nan() || samples > l as f64) {
        return Err(JobError::TooManySamples {
            samples,
            duration_s: plan.duration_s,
            limit,
        });
    }
    // The reference's jerk is unbounded by design: only its own orders are held to the limits.
    let max_order = match options.kind {
        PlannerKind::Heuristic => 5,
        PlannerKind::Optimal => 2,
    };
    let sections = std::mem::take(&mut plan.sections);
    let verified = servo_check::verify(sections, &toolpath, stage, max_order)?;
    plan.phases.verification_s = verified.elapsed_s;
    let planned_s = plan.duration_s * verified.slowdown;
    warnings.extend(duration_disagreement(
        verified.trajectory.duration_s(),
        planned_s,
    ));
    let mut repairs = plan.repairs.clone();
    repairs.extend(verified.repairs);
    Ok(VerifiedPlan {
        toolpath,
        trajectory: verified.trajectory,
        plan,
        period_s: stage.period_s(),
        check: verified.report,
        warnings,
        repairs,
    })
}

/// Verifies hand-made sections (e.g. a closed-form profile) on `toolpath` at `stage`'s servo
/// rate, exactly as a planned one: repaired by slow-down when needed, else refused.
pub fn verify_sections(
    sections: Vec<Section>,
    toolpath: Toolpath,
    stage: &Stage,
) -> Result<VerifiedPlan, JobError> {
    let verified = servo_check::verify(sections, &toolpath, stage, 5)?;
    let duration_s = verified.trajectory.duration_s();
    Ok(VerifiedPlan {
        toolpath,
        plan: Plan {
            duration_s,
            optimal_s: f64::NAN,
            bound_s: f64::NAN,
            ..Plan::default()
        },
        trajectory: verified.trajectory,
        period_s: stage.period_s(),
        check: verified.report,
        warnings: Vec::new(),
        repairs: verified.repairs,
    })
}

/// The map Q = k·P + b that `scaling` asks for (`None`: as written).
fn scale_map(
    toolpath: &Toolpath,
    stage: &Stage,
    scaling: Scaling,
) -> Result<Option<(f64, nalgebra::Vector3<f64>)>, JobError> {
    let factor = match scaling {
        Scaling::AsWritten => return Ok(None),
        Scaling::Scale(k) => Some(k),
        Scaling::Fit(k) => k,
    };
    if let Some(k) = factor
        && !(k.is_finite() && k > 0.0)
    {
        return Err(JobError::Scaling(format!(
            "--scale {k}: the factor must be positive and finite"
        )));
    }
    match scaling {
        Scaling::Fit(k) => crate::path::fit::fit(toolpath, stage, k)
            .map(Some)
            .ok_or_else(|| {
                JobError::Scaling(
                    "--fit: the program has no extent along any stage axis".to_string(),
                )
            }),
        _ => Ok(Some((factor.unwrap_or(1.0), nalgebra::Vector3::zeros()))),
    }
}

fn duration_disagreement(trajectory_s: f64, planned_s: f64) -> Option<String> {
    let rel = (trajectory_s / planned_s - 1.0).abs();
    (planned_s > 0.0 && rel > DURATION_AGREEMENT_REL).then(|| {
        format!(
            "the trajectory's time {trajectory_s:.9} s differs from the planner's \
             {planned_s:.9} s by {rel:.2e} (relative)"
        )
    })
}

/// A located error on a whole source line (1-based), e.g. the block that leaves the travel.
fn at_line(file: &str, source: &str, line: usize, message: String) -> Diagnostic {
    let offset: usize = source
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    let offset = offset.min(source.len());
    let len = source[offset..].find('\n').unwrap_or(source.len() - offset);
    Diagnostic::at_offset(file, source, offset, len, message, "this block")
}
