//! `nanofeed plan` for programs of more than one batch of sections: planned, verified and
//! written batch by batch ([`nanofeed::pipeline::stream`]) into the atomically replaced
//! output, so that memory holds one batch's sections. A binary file's sample count is written
//! into its header once the last batch is known.

use super::Outcome;
use super::plan::{
    Args, JobClock, emit_error, finish, job_error, open_output, print_warnings,
    stop_if_interrupted, with_section_bar,
};
use anyhow::{Context, Result};
use nanofeed::emit::{self, Column, Format};
use nanofeed::path::Toolpath;
use nanofeed::pipeline::JobOptions;
use nanofeed::pipeline::stream::StreamError;
use nanofeed::stage::Stage;
use std::path::{Path, PathBuf};

/// One streamed run's settings.
pub(super) struct Streamed<'a> {
    pub(super) args: &'a Args,
    pub(super) stage: &'a Stage,
    pub(super) columns: &'a [Column],
    pub(super) format: Format,
    pub(super) options: &'a JobOptions,
}

impl Streamed<'_> {
    /// Plans and writes `toolpath` into `setpoints` (a file replaced at the end), then the
    /// report; `target` is named in the summary, `clock` times the report's phases.
    pub(super) fn run(
        &self,
        toolpath: &Toolpath,
        warnings: Vec<String>,
        (setpoints, target): (Option<&Path>, Option<PathBuf>),
        clock: JobClock,
    ) -> Result<Outcome> {
        let args = self.args;
        let cancel = emit::interrupt::install().context("cannot install the signal handlers")?;
        let path = setpoints.context("a streamed plan needs an output file")?;
        let (path, mut out) = open_output(path, "output")?;
        emit::interrupt::test_point("stream-open");
        let planner = &self.options.planner;
        // Planning is the long part: the bar counts sections, the rows written are its message.
        let sections = toolpath.sections().len();
        let (streamed, summary) = with_section_bar(planner, sections, args.quiet, |bar| {
            let mut progress = |done: u64, _total: u64| bar.set_message(format!("{done} rows"));
            let mut sink = emit::sink(self.format, out.file());
            emit::emit_streamed(
                toolpath,
                self.stage,
                (planner, self.options.max_samples, warnings),
                (self.columns, &mut *sink),
                (cancel, &mut progress),
            )
        })
        .map_err(|e| match e {
            StreamError::Job(e) => job_error(&args.program, e),
            StreamError::Sink(e) => emit_error(e),
        })
        .with_context(|| format!("{} was not written", path.display()))?;
        if self.format == Format::Bin {
            emit::bin::set_count(out.file(), summary.samples)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        if !args.quiet {
            print_warnings(&streamed, self.stage);
        }
        stop_if_interrupted("before the report was written")?;
        finish(
            args,
            (self.stage, &streamed, &summary),
            vec![(path, out)],
            (target.as_deref(), clock),
        )
    }
}
