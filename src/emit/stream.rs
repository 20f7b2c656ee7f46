//! The emission loop: sample the trajectory at the period (in parallel batches), compute each
//! row, hand it to the sink in order. Memory is O(1) in the number of samples (one batch, and
//! the sinks buffer 64 KiB); statistics for the summary are gathered on the way.

use super::RowSink;
use super::columns::{Column, SampleState};
use crate::pipeline::VerifiedPlan;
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
    let started = std::time::Instant::now();
    let (trajectory, toolpath, period_s) = (plan.trajectory(), plan.toolpath(), plan.period_s());
    let total = trajectory.sample_count(period_s);
    sink.header(columns, period_s, total)?;
    let mut row = vec![0.0; columns.len()];
    let mut stats = Stats::new(period_s);
    // Once: looked up per sample, the switches by a scan of the rest points were quadratic in
    // a program's corners (10⁶ G1 moves: hours).
    let tools = toolpath.tool_switches();
    let mut done = 0u64;
    while done < total {
        if cancel.load(Ordering::Relaxed) {
            return Err(EmitError::Interrupted);
        }
        let end = (done + crate::trajectory::SAMPLE_BATCH).min(total);
        let states = trajectory.sample_batch(period_s, done..end, |t, u, motion| {
            SampleState::at((toolpath, &tools), t, u, motion)
        });
        for state in &states {
            if cancel.load(Ordering::Relaxed) {
                return Err(EmitError::Interrupted);
            }
            state.fill(columns, &mut row);
            sink.row(&row)?;
            stats.add(state);
            done += 1;
            if done.is_multiple_of(PROGRESS_EVERY) {
                progress(done, total);
            }
        }
    }
    sink.finish()?;
    progress(total, total);
    Ok(stats.finish(trajectory.duration_s(), started.elapsed().as_secs_f64()))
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
