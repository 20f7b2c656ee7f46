//! A plan streamed batch by batch: planned, verified at the servo rate and handed on (to be
//! written) before the next batch is planned, so that memory holds one batch's sections, not
//! the program's (10⁶ G1 moves: the sections of 4096, not of 10⁶).
//!
//! Batches are the planner's ([`planner::plan_batched`]: whole chains of ≥ 4096 sections,
//! each rest to rest). Each batch is checked alone, exactly as [`super::plan_program`] checks
//! a whole plan; the checker holds rest for 5 samples (its padding) before and after what
//! it reads, so the stream puts [`BATCH_GAP_ROWS`] rest rows between batches: every difference
//! window of the written stream then lies within one batch's check (it cannot reach motion of
//! two batches), and the batches' reports joined ([`CheckReport::append`]) are the report of
//! the stream. The cost is those rows: BATCH_GAP_ROWS · T a batch, 0.3 ms at 20 kHz.
//!
//! The joined report is at least as strict as `check` of the file, not always equal: a row's
//! rounding allowance (2ⁿ·ε·max|x|/Tⁿ) grows with the largest |x| read, which for a batch is
//! at most the file's; a peak between the two allowances fails the batch's row (and is
//! repaired by slowing down) where the file's check would pass it.
//!
//! A batch is written before the next is planned, so an error in a later batch comes after
//! rows were written: stream only into outputs that are committed at the end (the CLI's
//! atomic files), never into a pipe.

use super::{JobError, duration_disagreement, servo_check};
use crate::check::{self, CheckReport};
use crate::path::Toolpath;
use crate::planner::{self, Plan, PlanContext, PlannerKind, PlannerOptions};
use crate::stage::Stage;
use crate::trajectory::Trajectory;
use std::sync::atomic::{AtomicBool, Ordering};

/// Rest rows written between two batches: the checker's padding plus one, so that no
/// difference window (at most the checker's 5 padding rows + 1) touches motion of two batches.
pub const BATCH_GAP_ROWS: u64 = check::PADDING as u64 + 1;

/// Receives each verified batch and the rest rows to write after it.
pub type BatchSink<'s, E> = dyn FnMut(&Trajectory, u64) -> Result<(), E> + 's;

/// Why a streamed plan stopped: the job (planning, verification, a bound) or the sink.
#[derive(Debug, thiserror::Error)]
pub enum StreamError<E: std::error::Error + 'static> {
    /// Planning or verifying a batch failed.
    #[error(transparent)]
    Job(#[from] JobError),
    /// The sink refused a batch.
    #[error(transparent)]
    Sink(E),
}

impl<E: std::error::Error + 'static> From<planner::PlanError> for StreamError<E> {
    fn from(e: planner::PlanError) -> Self {
        StreamError::Job(JobError::Plan(e))
    }
}

/// What a streamed plan leaves once every batch is written: its record (totals, scans,
/// repairs, the joined check report), not its sections or their statistics.
pub struct StreamedPlan<'a> {
    toolpath: &'a Toolpath,
    plan: Plan,
    period_s: f64,
    duration_s: f64,
    samples: u64,
    check: CheckReport,
    warnings: Vec<String>,
    repairs: Vec<String>,
}

impl StreamedPlan<'_> {
    /// Rows the batches and the gaps between them make.
    pub fn sample_count(&self) -> u64 {
        self.samples
    }
    /// The servo period (s).
    pub fn period_s(&self) -> f64 {
        self.period_s
    }
}

impl super::PlanRecord for StreamedPlan<'_> {
    fn toolpath(&self) -> &Toolpath {
        self.toolpath
    }
    fn plan(&self) -> &Plan {
        &self.plan
    }
    fn duration_s(&self) -> f64 {
        self.duration_s
    }
    fn check_report(&self) -> &CheckReport {
        &self.check
    }
    fn warnings(&self) -> &[String] {
        &self.warnings
    }
    fn repairs(&self) -> &[String] {
        &self.repairs
    }
}

/// Plans `toolpath` (stage coordinates, inside the travel: [`super::program_toolpath`]) batch
/// by batch; each verified batch goes to `on_batch(trajectory, rest_rows)`, which writes the
/// trajectory's samples (t = k·T on its own clock, shifted by the rows before it) and then
/// `rest_rows` copies of its last row (at rest). `warnings` are the program's; once `cancel`
/// is set, planning stops at the next section, or before the batch's verification
/// ([`planner::PlanError::Interrupted`]). The record keeps totals (durations, bounds, knot
/// count, scan durations, repairs), not per-section records, even when `options` record.
pub fn plan_streamed<'a, E: std::error::Error + 'static>(
    toolpath: &'a Toolpath,
    stage: &Stage,
    (options, max_samples): (&PlannerOptions, Option<u64>),
    warnings: Vec<String>,
    (cancel, on_batch): (&AtomicBool, &mut BatchSink<'_, E>),
) -> Result<StreamedPlan<'a>, StreamError<E>> {
    let period_s = stage.period_s();
    let max_order = match options.kind {
        PlannerKind::Heuristic => 5,
        PlannerKind::Optimal => 2,
    };
    let mut out = Streamed {
        plan: Plan::default(),
        duration_s: 0.0,
        samples: 0,
        check: None,
        warnings,
        repairs: Vec::new(),
    };
    // Planned a batch ahead: a batch is written once the next is known, so that the last
    // batch (no gap after it) is recognised.
    let mut pending: Option<(Trajectory, CheckReport)> = None;
    let mut batch_index = 0usize;
    let ctx = PlanContext::from_stage(stage);
    let mut write = |out: &mut Streamed,
                     (trajectory, report): (Trajectory, CheckReport),
                     gap: u64|
     -> Result<(), StreamError<E>> {
        let rows = trajectory.sample_count(period_s);
        let offset_s = out.samples as f64 * period_s;
        match &mut out.check {
            None => out.check = Some(report),
            Some(check) => check.append(&report, offset_s, rows),
        }
        if let Some(check) = &mut out.check {
            // The gap's rows are the next piece's clock too (rest: nothing to check).
            check.samples += gap;
        }
        on_batch(&trajectory, gap).map_err(StreamError::Sink)?;
        out.samples += rows + gap;
        out.duration_s = offset_s + trajectory.duration_s() + gap as f64 * period_s;
        Ok(())
    };
    planner::plan_batched(toolpath, &ctx, options, cancel, &mut |mut batch: Plan| {
        // Rows before this batch: those written, the pending batch's and its gap.
        let before = out.samples
            + pending
                .as_ref()
                .map_or(0, |p| p.0.sample_count(period_s) + BATCH_GAP_ROWS);
        let planned_samples = before as f64 + batch.duration_s / period_s;
        if let Some(limit) =
            max_samples.filter(|&l| planned_samples.is_nan() || planned_samples > l as f64)
        {
            return Err(StreamError::Job(JobError::TooManySamples {
                samples: planned_samples,
                duration_s: planned_samples * period_s,
                limit,
            }));
        }
        if cancel.load(Ordering::Relaxed) {
            return Err(planner::PlanError::Interrupted.into());
        }
        let sections = std::mem::take(&mut batch.sections);
        let verified =
            servo_check::verify(sections, toolpath, stage, max_order).map_err(JobError::from)?;
        // Exactly, once the servo check's slow-downs are in: the rows this batch writes.
        let rows = before + verified.trajectory.sample_count(period_s);
        if let Some(limit) = max_samples.filter(|&l| rows > l) {
            return Err(StreamError::Job(JobError::TooManySamples {
                samples: rows as f64,
                duration_s: rows as f64 * period_s,
                limit,
            }));
        }
        batch.phases.verification_s = verified.elapsed_s;
        let planned_s = batch.duration_s * verified.slowdown;
        out.warnings.extend(
            duration_disagreement(verified.trajectory.duration_s(), planned_s)
                .map(|w| format!("batch {batch_index}: {w}")),
        );
        out.repairs.extend(batch.repairs.iter().cloned());
        out.repairs.extend(
            verified
                .repairs
                .iter()
                .map(|r| format!("batch {batch_index}: {r}")),
        );
        // Totals only: like its sections, a streamed plan's per-section records (statistics,
        // 64 bytes a section; knots, reference curves and scan speeds when recording) are
        // not kept past their batch.
        batch.section_stats = Vec::new();
        batch.knots = Vec::new();
        batch.reference = Vec::new();
        batch.scans.iter_mut().for_each(|s| s.knot_ud = Vec::new());
        out.plan.append_record(&batch);
        batch_index += 1;
        if let Some(previous) = pending.replace((verified.trajectory, verified.report)) {
            write(&mut out, previous, BATCH_GAP_ROWS)?;
        }
        Ok(())
    })?;
    if let Some(last) = pending.take() {
        write(&mut out, last, 0)?;
    }
    // The planner hands on at least one batch; without one there were no samples to check.
    let check = out.check.ok_or_else(|| {
        JobError::ServoCheck(check::CheckError::Empty("planned trajectory".into()).into())
    })?;
    Ok(StreamedPlan {
        toolpath,
        plan: out.plan,
        period_s,
        duration_s: out.duration_s,
        samples: out.samples,
        check,
        warnings: out.warnings,
        repairs: out.repairs,
    })
}

/// A streamed plan's record while its batches are written.
struct Streamed {
    plan: Plan,
    duration_s: f64,
    samples: u64,
    check: Option<CheckReport>,
    warnings: Vec<String>,
    repairs: Vec<String>,
}
