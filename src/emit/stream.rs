//! The emission loop: sample the trajectory at the period (in parallel batches), compute each
//! row, hand it to the sink in order. Memory is O(1) in the number of samples (one batch, and
//! the sinks buffer 64 KiB); statistics for the summary are gathered on the way.

use super::RowSink;
use super::columns::{Column, SampleState};
use crate::path::{OutputSignals, Toolpath};
use crate::pipeline::stream::{StreamError, StreamedPlan, plan_streamed};
use crate::pipeline::{PlanRecord, VerifiedPlan};
use crate::planner::PlannerOptions;
use crate::stage::Stage;
use crate::trajectory::Trajectory;
use std::sync::atomic::{AtomicBool, Ordering};

/// Rows between two progress callbacks.
const PROGRESS_EVERY: u64 = 1 << 16;

/// Why emission stopped; no partial file is left behind by the CLI's atomic output.
#[derive(Debug, thiserror::Error)]
pub enum EmitError {
    /// Writing failed; the io error is the source (a closed pipe is `BrokenPipe`).
    #[error("writing setpoints failed")]
    Io(#[from] std::io::Error),
    /// SIGINT or SIGTERM arrived (the cancel flag was set).
    #[error("interrupted by a signal; no output was written")]
    Interrupted,
}

/// Per-block statistics (block = source line).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BlockStat {
    /// 1-based source line of the block.
    pub line: usize,
    /// Samples spent in the block × period.
    pub time_s: f64,
    /// Largest planned |v| in the block (units/s).
    pub peak_feed: f64,
}

/// What was emitted, with the planned (analytic) peaks.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EmitSummary {
    /// Rows written.
    pub samples: u64,
    /// Sample period T (s).
    pub period_s: f64,
    /// Time of the last row (s).
    pub duration_s: f64,
    /// Largest planned tangential speed |v| (stage units/s).
    pub peak_feed: f64,
    /// `peak[order − 1][axis]`: largest |v|, |a|, |j|, |s|, |c| per axis (order 1 … 5).
    pub peak: [[f64; 3]; 5],
    /// In order of first execution.
    pub blocks: Vec<BlockStat>,
    /// Wall time of the emission (sampling, formatting and writing), seconds.
    pub emission_s: f64,
}

/// Emits every servo sample of a verified plan (t = k·T at the period it was verified at) into
/// `sink`. `cancel` is checked per row;
/// `progress(done, total)` is called now and then.
pub fn emit(
    plan: &VerifiedPlan,
    columns: &[Column],
    sink: &mut dyn RowSink,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<EmitSummary, EmitError> {
    let (trajectory, toolpath, period_s) = (plan.trajectory(), plan.toolpath(), plan.period_s());
    let total = trajectory.sample_count(period_s);
    let mut emission = Emission::start(
        toolpath,
        (columns, period_s, total),
        sink,
        (cancel, progress),
    )?;
    emission.write(trajectory, 0..total, 0)?;
    emission.finish(trajectory.duration_s())
}

/// Plans `toolpath` batch by batch ([`crate::pipeline::stream::plan_streamed`]) and writes
/// each verified batch into `sink` as it comes, with the rest rows between batches. The
/// header's count is 0 (unknown): a binary file's is set afterwards
/// ([`super::bin::set_count`], the summary's `samples`).
pub fn emit_streamed<'t>(
    toolpath: &'t Toolpath,
    stage: &Stage,
    job: (&PlannerOptions, Option<u64>, Vec<String>),
    (columns, sink): (&[Column], &mut dyn RowSink),
    (cancel, progress): (&AtomicBool, &mut dyn FnMut(u64, u64)),
) -> Result<(StreamedPlan<'t>, EmitSummary), StreamError<EmitError>> {
    let period_s = stage.period_s();
    let mut emission = Emission::start(toolpath, (columns, period_s, 0), sink, (cancel, progress))
        .map_err(StreamError::Sink)?;
    let (options, max_samples, warnings) = job;
    let streamed = plan_streamed(
        toolpath,
        stage,
        (options, max_samples),
        warnings,
        (cancel, &mut |trajectory, rest_rows| {
            emission.write(trajectory, 0..trajectory.sample_count(period_s), rest_rows)
        }),
    )?;
    let summary = emission
        .finish(streamed.duration_s())
        .map_err(StreamError::Sink)?;
    Ok((streamed, summary))
}

/// A setpoint stream written piece by piece: the samples of one or more verified trajectories
/// on one clock (row k at t = k·T however many pieces came before), with rest rows between
/// pieces where asked. [`emit`] is one piece; a streamed plan writes a piece per batch.
pub struct Emission<'a> {
    toolpath: &'a Toolpath,
    signals: OutputSignals,
    columns: &'a [Column],
    sink: &'a mut dyn RowSink,
    cancel: &'a AtomicBool,
    progress: &'a mut dyn FnMut(u64, u64),
    period_s: f64,
    /// Rows announced in the header (0: unknown).
    total: u64,
    row: Vec<f64>,
    stats: Stats,
    /// Wall time spent sampling and writing (not between pieces, when the next is planned).
    busy_s: f64,
}

impl<'a> Emission<'a> {
    /// Writes the header (`total` rows, 0 when unknown) of a stream on `toolpath`.
    pub fn start(
        toolpath: &'a Toolpath,
        (columns, period_s, total): (&'a [Column], f64, u64),
        sink: &'a mut dyn RowSink,
        (cancel, progress): (&'a AtomicBool, &'a mut dyn FnMut(u64, u64)),
    ) -> Result<Self, EmitError> {
        sink.header(columns, period_s, total)?;
        Ok(Emission {
            toolpath,
            // Once: looked up per sample, the switches by a scan of the rest points were
            // quadratic in a program's corners (10⁶ G1 moves: hours).
            signals: toolpath.output_signals(),
            columns,
            sink,
            cancel,
            progress,
            period_s,
            total,
            row: vec![0.0; columns.len()],
            stats: Stats::new(period_s),
            busy_s: 0.0,
        })
    }

    /// Writes the samples `range` of `trajectory` (its own indices) as the next rows, then
    /// `rest_rows` more copies of the last one at rest (the trajectory must end at rest).
    pub fn write(
        &mut self,
        trajectory: &Trajectory,
        range: std::ops::Range<u64>,
        rest_rows: u64,
    ) -> Result<(), EmitError> {
        let started = std::time::Instant::now();
        let mut done = range.start;
        let mut last = None;
        while done < range.end {
            if self.cancel.load(Ordering::Relaxed) {
                return Err(EmitError::Interrupted);
            }
            let end = (done + crate::trajectory::SAMPLE_BATCH).min(range.end);
            let (toolpath, signals) = (self.toolpath, &self.signals);
            let states = trajectory.sample_batch(self.period_s, done..end, |t, u, motion| {
                SampleState::at((toolpath, signals), t, u, motion)
            });
            for state in states {
                self.put(state)?;
                last = Some(state);
            }
            done = end;
        }
        if let Some(rest) = last {
            debug_assert!(rest.d[1..].iter().all(|d| d.norm() == 0.0), "ends at rest");
            for _ in 0..rest_rows {
                self.put(rest)?;
            }
        }
        self.busy_s += started.elapsed().as_secs_f64();
        Ok(())
    }

    fn put(&mut self, mut state: SampleState) -> Result<(), EmitError> {
        if self.cancel.load(Ordering::Relaxed) {
            return Err(EmitError::Interrupted);
        }
        // The stream's clock: the same t = k·T the trajectory's sampler gives piece 0.
        state.t = self.stats.samples as f64 * self.period_s;
        state.fill(self.columns, &self.signals, &mut self.row);
        self.sink.row(&self.row)?;
        self.stats.add(&state);
        if self.stats.samples.is_multiple_of(PROGRESS_EVERY) {
            (self.progress)(self.stats.samples, self.total);
        }
        Ok(())
    }

    /// Flushes the sink; the summary's duration is `duration_s`.
    pub fn finish(self, duration_s: f64) -> Result<EmitSummary, EmitError> {
        let started = std::time::Instant::now();
        self.sink.finish()?;
        (self.progress)(self.stats.samples, self.total.max(self.stats.samples));
        let busy_s = self.busy_s + started.elapsed().as_secs_f64();
        Ok(self.stats.finish(duration_s, busy_s))
    }
}

struct Stats {
    period_s: f64,
    samples: u64,
    peak_feed: f64,
    peak: [[f64; 3]; 5],
    blocks: Vec<BlockStat>,
    index_of_line: std::collections::HashMap<usize, usize>,
    current: Option<usize>,
}

impl Stats {
    fn new(period_s: f64) -> Self {
        Stats {
            period_s,
            samples: 0,
            peak_feed: 0.0,
            peak: [[0.0; 3]; 5],
            blocks: Vec::new(),
            index_of_line: std::collections::HashMap::new(),
            current: None,
        }
    }

    fn add(&mut self, s: &SampleState) {
        self.samples += 1;
        let feed = s.d[1].norm();
        self.peak_feed = self.peak_feed.max(feed);
        for order in 1..=5 {
            for axis in 0..3 {
                let p = &mut self.peak[order - 1][axis];
                *p = p.max(s.d[order][axis].abs());
            }
        }
        let index = match self.current {
            Some(i) if self.blocks[i].line == s.line => i,
            _ => self.block_index(s.line),
        };
        self.current = Some(index);
        let block = &mut self.blocks[index];
        block.time_s += self.period_s;
        block.peak_feed = block.peak_feed.max(feed);
    }

    fn block_index(&mut self, line: usize) -> usize {
        if let Some(&i) = self.index_of_line.get(&line) {
            return i;
        }
        self.index_of_line.insert(line, self.blocks.len());
        self.blocks.push(BlockStat {
            line,
            time_s: 0.0,
            peak_feed: 0.0,
        });
        self.blocks.len() - 1
    }

    fn finish(self, duration_s: f64, emission_s: f64) -> EmitSummary {
        EmitSummary {
            emission_s,
            samples: self.samples,
            period_s: self.period_s,
            duration_s,
            peak_feed: self.peak_feed,
            peak: self.peak,
            blocks: self.blocks,
        }
    }
}
