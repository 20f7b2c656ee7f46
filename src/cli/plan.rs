//! `nanofeed plan PROGRAM`: I/O around [`nanofeed::pipeline::plan_program`]: read the program
//! and stage, write the verified setpoints atomically, the report and the recording.

use super::Outcome;
use anyhow::{Context, Result, bail};
use nanofeed::emit::atomic::{Output, OutputKind};
use nanofeed::emit::report::PlanReport;
use nanofeed::emit::{self, Column, Format};
use nanofeed::path::{RestKind, Toolpath};
use nanofeed::pipeline::{self, JobError, JobOptions, PlanRecord, Scaling, VerifiedPlan};
use nanofeed::planner::{PlannerKind, PlannerOptions};
use nanofeed::program::tool_table::ToolTable;
use nanofeed::program::{ExtraAxes, ParseOptions};
use nanofeed::stage::Stage;
use std::io::{IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `--format`: the setpoint file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// Text: header `t,x,y,z[,…]`, one row per sample.
    Csv,
    /// Binary: documented header, then little-endian f64 frames.
    Bin,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Format {
        match f {
            FormatArg::Csv => Format::Csv,
            FormatArg::Bin => Format::Bin,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum PlannerChoice {
    Heuristic,
    Optimal,
}

/// How the program is read (shared with `check --program` and `simulate --program`); its
/// options are listed under "Input and scaling" and "Toolpath" in `--help`.
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct ProgramArgs {
    /// Scale the program to fill 90 % of the stage travel and centre it there.
    #[arg(long, help_heading = "Input and scaling")]
    pub fit: bool,
    /// Scale the program by this factor (about the origin; with --fit, about the centre).
    #[arg(long, help_heading = "Input and scaling")]
    pub scale: Option<f64>,
    /// Read program coordinates as stage units (ignore G20/G21 and unit directives).
    #[arg(long, help_heading = "Input and scaling")]
    pub program_in_stage_units: bool,
    /// Program axes the stage lacks (Z on an XY stage, A B C U V W): `error` (the stage
    /// file's `extra_axes`, else the default), `ignore` (dropped), `tool` (dropped; Z switches
    /// the `tool` column and every switch is a rest point).
    #[arg(
        long,
        help_heading = "Input and scaling",
        value_enum,
        value_name = "MODE"
    )]
    pub extra_axes: Option<ExtraAxesArg>,
    /// With `--extra-axes tool`: the tool is on while Z ≤ this (program units; a finite
    /// number within ±10⁶).
    #[arg(
        long,
        help_heading = "Input and scaling",
        value_name = "Z",
        default_value_t = 0.0,
        allow_negative_numbers = true,
        value_parser = tool_height
    )]
    pub tool_z: f64,
    /// Exact path: no corner blending or smoothing anywhere (every corner stops).
    #[arg(long, help_heading = "Toolpath")]
    pub exact: bool,
    #[command(flatten)]
    pub tools: ToolTableArgs,
    /// Path tolerance (stage units) of G64 without P and of programs that set no path-control
    /// mode; default: the stage file's `blend_tolerance`, else 100 nm.
    #[arg(long, help_heading = "Toolpath")]
    pub blend_tolerance: Option<f64>,
}

/// `--tool-z`: a finite height within [`MAX_TOOL_Z`] (NaN, ±inf or −1e300 would leave the
/// tool off, or on, for the whole program without a word).
fn tool_height(text: &str) -> Result<f64, String> {
    let z: f64 = text.trim().parse().map_err(|e| format!("{e}"))?;
    nanofeed::program::check_tool_z(z)
}

/// `--tool-table FILE` and its unit (shared by `plan`, `check`, `simulate`, `tune`, `parse`).
#[derive(Debug, Clone, clap::Args)]
pub(crate) struct ToolTableArgs {
    /// LinuxCNC tool table (`T1 P1 D0.125 Z+0.5 ;comment` per line) for cutter compensation
    /// G41/G42 (D), tool length offsets G43 (H) and G10 L1/L10/L11.
    #[arg(long, help_heading = "Toolpath", value_name = "FILE")]
    pub tool_table: Option<std::path::PathBuf>,
    /// The length unit of the tool table's numbers (LinuxCNC's machine unit).
    #[arg(
        long,
        help_heading = "Toolpath",
        value_enum,
        value_name = "UNIT",
        default_value = "mm"
    )]
    pub tool_table_unit: TableUnitArg,
}

/// `--tool-table-unit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TableUnitArg {
    Nm,
    Um,
    Mm,
    #[value(name = "in")]
    Inch,
}

impl From<TableUnitArg> for nanofeed::units::LengthUnit {
    fn from(a: TableUnitArg) -> Self {
        use nanofeed::units::LengthUnit;
        match a {
            TableUnitArg::Nm => LengthUnit::Nm,
            TableUnitArg::Um => LengthUnit::Um,
            TableUnitArg::Mm => LengthUnit::Mm,
            TableUnitArg::Inch => LengthUnit::Inch,
        }
    }
}

/// `--tool-table FILE` read in `--tool-table-unit`; a bad line is a located error.
pub(super) fn load_tool_table(args: &ToolTableArgs) -> Result<Option<std::sync::Arc<ToolTable>>> {
    let (Some(path), unit) = (&args.tool_table, args.tool_table_unit) else {
        return Ok(None);
    };
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read tool table {}", path.display()))?;
    let table = ToolTable::parse(&path.display().to_string(), &text, unit.into())?;
    Ok(Some(std::sync::Arc::new(table)))
}

/// `--extra-axes` (see [`ExtraAxes`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExtraAxesArg {
    Error,
    Ignore,
    Tool,
}

impl From<ExtraAxesArg> for ExtraAxes {
    fn from(a: ExtraAxesArg) -> ExtraAxes {
        match a {
            ExtraAxesArg::Error => ExtraAxes::Error,
            ExtraAxesArg::Ignore => ExtraAxes::Ignore,
            ExtraAxesArg::Tool => ExtraAxes::Tool,
        }
    }
}

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// G-code or spline-path program; `-` reads stdin.
    pub program: String,
    /// Stage description (TOML); the built-in 100 µm XY stage when absent.
    #[arg(long)]
    pub stage: Option<PathBuf>,
    /// Output file, `-` for stdout. Default: stdout when it is not a terminal, else
    /// `<program stem>.csv|.bin` in the current directory.
    #[arg(short = 'o', long = "output")]
    pub output: Option<String>,
    #[arg(long, value_enum, default_value_t = FormatArg::Csv)]
    pub format: FormatArg,
    /// Write the JSON report (see docs/guide.md) to this file.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// No summary, no warnings, no progress bar on stderr.
    #[arg(short, long)]
    pub quiet: bool,
    #[command(flatten)]
    pub program_args: ProgramArgs,
    /// Extra columns after t,x,y,z: vx,vy,vz,ax,ay,az,jx,jy,jz,feed,u,line,tool,power,dout<n>,aout<n>
    /// (n = 0 … 63).
    #[arg(long, help_heading = "Output", value_delimiter = ',')]
    pub columns: Vec<String>,
    /// Largest number of setpoint rows to write; longer plans (and dwells) are refused.
    #[arg(long, help_heading = "Output", value_name = "N", default_value_t = DEFAULT_MAX_SAMPLES)]
    pub max_samples: u64,
    /// Knot spans per section.
    #[arg(long, help_heading = "Planner tuning")]
    pub knots: Option<usize>,
    /// Mean knot spacing in stage units.
    #[arg(long, help_heading = "Planner tuning")]
    pub knot_spacing: Option<f64>,
    /// Relative time improvement that ends the scans (on velocity/acceleration stages also
    /// caps the search's margin under the limits at 5× this, at least 5e-6).
    #[arg(long, help_heading = "Planner tuning")]
    pub tolerance: Option<f64>,
    /// Refine every section up to its knot count (`--knots`) even where a finer level no
    /// longer buys time (by default a section stops refining once a level bought less than the
    /// tolerance; on velocity/acceleration stages from about 1,200 spans on).
    #[arg(long, help_heading = "Planner tuning")]
    pub all_levels: bool,
    /// No window moves (the smooth bumps tried where single-knot scans stall): cheaper, and on
    /// coarse plans (a few hundred knots) often as good; at 1k knots they halve the error.
    #[arg(long, help_heading = "Planner tuning")]
    pub no_window_moves: bool,
    /// Intervals of each section's time-optimal reference (it places the first knots and gives
    /// `optimal_s`); default 40,000 (fewer for short moves). 4,000 are within ~1e-5 on smooth
    /// paths, 0.9 % high on a sharp airfoil.
    #[arg(long, help_heading = "Planner tuning", value_name = "N")]
    pub reference_intervals: Option<usize>,
    /// Retraction factor ρ of the knot search (x ← x₀ + ρ(x_max − x₀)).
    #[arg(long, help_heading = "Planner tuning")]
    pub retract: Option<f64>,
    /// Scans per level at most (default 200).
    #[arg(long, help_heading = "Planner tuning")]
    pub max_scans: Option<usize>,
    /// Sections planned together. A program of more than one batch written into a file (not
    /// stdout, not with --rerun) is planned, verified and written batch by batch, holding
    /// one batch's sections in memory; batches are separated by 6 rest samples.
    #[arg(long, help_heading = "Planner tuning", value_name = "N", default_value_t = nanofeed::planner::DEFAULT_BATCH_SECTIONS)]
    pub batch_sections: usize,
    /// `heuristic` (the jerk-limited plan) or `optimal` (emit the time-optimal reference: its
    /// jerk is unbounded, so only velocity/acceleration-type limits are verified for it).
    #[arg(long, help_heading = "Planner tuning", value_enum, default_value_t = PlannerChoice::Heuristic)]
    pub planner: PlannerChoice,
    /// Save a Rerun recording of the plan (toolpath coloured by feed, per-axis derivatives
    /// against their limits, the u–u̇ phase plane, the scan history); open it with `rerun FILE`.
    #[arg(long, help_heading = "Recording", value_name = "FILE.rrd")]
    pub rerun: Option<PathBuf>,
    /// Largest number of points per time series in the Rerun recording (long programs are
    /// decimated, keeping each bucket's extremes).
    #[arg(
        long,
        help_heading = "Recording",
        value_name = "N",
        default_value_t = 20_000
    )]
    pub rerun_points: usize,
}

/// Default `--max-samples`: 10⁹ rows, 13.9 h at 20 kHz, about 40 GB of CSV.
const DEFAULT_MAX_SAMPLES: u64 = 1_000_000_000;
/// Largest `--knots`: each knot span costs memory and time in every scan (10⁵ knots plan in
/// about 23 s); beyond 10⁶ the allocation alone can fail.
const MAX_KNOTS: usize = 1_000_000;

/// When the job started and how long reading the program took: the report's `planning_s` is
/// the wall time from `started` until the report is made, `phases.reading_s` the reading.
#[derive(Debug, Clone, Copy)]
pub(super) struct JobClock {
    started: Instant,
    reading_s: f64,
}

pub(super) fn run(args: Args) -> Result<Outcome> {
    let started = Instant::now();
    let stage = load_stage(args.stage.as_deref())?;
    let mut columns = parse_columns(&args.columns)?;
    check_rerun(args.rerun.as_deref())?;
    let format: Format = args.format.into();
    let target = output_target(args.output.as_deref(), &args.program, format);
    super::outputs::Files::new()
        .input("the input program", super::outputs::named(&args.program))
        .input("the stage file", args.stage.as_deref())
        .output("-o", target.as_deref())
        .output("--report", args.report.as_deref())
        .output("--rerun", args.rerun.as_deref())
        .check()?;
    let reading = Instant::now();
    let source = read_program(&args.program)?;
    let parse = parse_options(&stage, &args.program_args)?;
    if parse.extra_axes == ExtraAxes::Tool && !columns.contains(&Column::Tool) {
        columns.push(Column::Tool);
    }
    let options = JobOptions {
        parse,
        scaling: scaling(&args.program_args),
        planner: planner_options(&args)?,
        max_samples: Some(args.max_samples),
    };
    let (toolpath, warnings) = pipeline::program_toolpath(&args.program, &source, &stage, &options)
        .map_err(|e| job_error(&args.program, e))?;
    let clock = JobClock {
        started,
        reading_s: reading.elapsed().as_secs_f64(),
    };
    // Before planning: a dwell of days is refused before it is planned and sampled.
    check_sample_bound(&args, &toolpath, &stage)?;
    if let Some(h) = args.knot_spacing {
        let spans = toolpath.length() / h;
        if spans > MAX_KNOTS as f64 {
            bail!(
                "--knot-spacing {h}: {spans:.3e} knot spans over the path's length {}, more \
                 than {MAX_KNOTS}",
                toolpath.length()
            );
        }
    }
    if streams(&args, target.as_deref(), &toolpath, &options.planner) {
        let streamed = super::plan_stream::Streamed {
            args: &args,
            stage: &stage,
            columns: &columns,
            format,
            options: &options,
        };
        // A streamed plan keeps its corners as blended (no variants are read again): the
        // program's text is not needed any more.
        drop(source);
        let setpoints = target.clone();
        return streamed.run(&toolpath, warnings, (setpoints.as_deref(), target), clock);
    }
    let sections = toolpath.sections().len();
    let verified = with_section_bar(&options.planner, sections, args.quiet, |_| {
        pipeline::plan_parsed(
            (&args.program, &source),
            toolpath,
            warnings,
            &stage,
            &options,
        )
    })
    .map_err(|e| job_error(&args.program, e))?;
    let samples = verified.trajectory().sample_count(verified.period_s());
    if samples > args.max_samples {
        bail!(
            "{}: the plan has {samples} samples ({:.1} s at {} Hz), more than --max-samples {}",
            args.program,
            verified.duration_s(),
            stage.sample_rate_hz,
            args.max_samples
        );
    }
    if !args.quiet {
        print_warnings(&verified, &stage);
    }
    // From here on a signal sets a flag that every phase checks: the outputs are committed
    // together at the end, or not at all.
    emit::interrupt::install().context("cannot install the signal handlers")?;
    let mut pending = Vec::new();
    let setpoints = target
        .as_deref()
        .map(|p| open_output(p, "output"))
        .transpose()?;
    let summary = match setpoints {
        None => write_setpoints(&verified, &columns, format, None, args.quiet)?,
        Some((path, mut out)) => {
            let summary = write_setpoints(&verified, &columns, format, Some(&mut out), args.quiet)
                .with_context(|| format!("{} was not written", path.display()))?;
            pending.push((path, out));
            summary
        }
    };
    stop_if_interrupted("before the recording and report were written")?;
    if let Some(path) = &args.rerun {
        let (path, mut out) = open_output(path, "recording")?;
        save_recording(out.file(), &args, &verified, &stage)?;
        pending.push((path, out));
        stop_if_interrupted("while the recording was saved")?;
    }
    finish(
        &args,
        (&stage, &verified, &summary),
        pending,
        (target.as_deref(), clock),
    )
}

/// Writes the report, commits every output and prints the summary.
pub(super) fn finish(
    args: &Args,
    (stage, verified, summary): (&Stage, &dyn PlanRecord, &emit::EmitSummary),
    mut pending: Vec<(PathBuf, Output)>,
    (target, clock): (Option<&Path>, JobClock),
) -> Result<Outcome> {
    let report = PlanReport::new(&args.program, stage, verified, summary)
        .with_wall_time(clock.reading_s, clock.started.elapsed().as_secs_f64());
    if let Some(path) = &args.report {
        let (path, mut out) = open_output(path, "report")?;
        write_report(out.file(), &report)
            .with_context(|| format!("cannot write {}", path.display()))?;
        pending.push((path, out));
    }
    commit_all(pending)?;
    if !args.quiet {
        eprintln!("nanofeed: {}", report.summary());
        if let Some(path) = target {
            eprintln!("nanofeed: wrote {}", path.display());
        }
    }
    Ok(Outcome::Ok)
}

/// Whether the plan is written batch by batch ([`pipeline::stream`]): a program of more than
/// one batch of sections, written into a file that is replaced at the end (a failure in a
/// later batch then leaves nothing behind; a pipe or a device would keep the rows already
/// written), without a recording (which shows the whole trajectory), by the heuristic planner.
fn streams(
    args: &Args,
    setpoints: Option<&Path>,
    toolpath: &Toolpath,
    planner: &PlannerOptions,
) -> bool {
    let replaced = setpoints.is_some_and(|p| OutputKind::of(p).is_ok_and(|k| k.is_replaced()));
    // The time-optimal planner plans in one batch: nothing to stream.
    let heuristic = planner.kind == PlannerKind::Heuristic;
    replaced
        && heuristic
        && args.rerun.is_none()
        && toolpath.sections().len() > planner.batch_sections
}

/// The program's warnings and the rows the samples cannot verify, on stderr.
pub(super) fn print_warnings(verified: &dyn PlanRecord, stage: &Stage) {
    for w in verified.warnings() {
        eprintln!("{w}");
    }
    for row in verified
        .check_report()
        .rows
        .iter()
        .filter(|r| !r.verifiable)
    {
        eprintln!(
            "nanofeed: warning: {} of axis {} cannot be verified from the samples at {} Hz \
             (the rounding of the positions is above 1 % of its limit); the planner's \
             own constraints hold it, `nanofeed check` will report it unverifiable",
            row.quantity, row.axis, stage.sample_rate_hz
        );
    }
}

pub(super) fn open_output(path: &Path, what: &str) -> Result<(PathBuf, Output)> {
    let out = Output::open(path)
        .with_context(|| format!("cannot create the {what} {}", path.display()))?;
    Ok((path.to_path_buf(), out))
}

pub(super) fn stop_if_interrupted(when: &str) -> Result<()> {
    if emit::interrupt::interrupted() {
        bail!("interrupted by a signal {when}; no output was written");
    }
    Ok(())
}

/// Flushes every output to disk, then renames them onto their targets: a full disk or a signal
/// before the renames leaves every target untouched.
fn commit_all(mut pending: Vec<(PathBuf, Output)>) -> Result<()> {
    for (path, out) in &mut pending {
        out.sync()
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    stop_if_interrupted("before the outputs were committed")?;
    for (path, out) in pending {
        out.commit()
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if emit::interrupt::interrupted() {
        bail!("interrupted by a signal after the outputs were written (they are complete)");
    }
    Ok(())
}

/// Refuses, before planning, a program whose dwells and feeds alone need more than
/// `--max-samples` samples: `G4 P100000` is 2·10⁹ rows at 20 kHz, and a 10 µm move at
/// `F0.000000001` (mm/min) lasts 6·10⁸ s. Each move takes at least its length over its feed
/// cap (the F word's, or the stage's `feed`); the bound is checked in program order, so the
/// error names the line where it is crossed.
fn check_sample_bound(args: &Args, toolpath: &Toolpath, stage: &Stage) -> Result<()> {
    let stage_feed = stage.feed.unwrap_or(f64::INFINITY);
    let mut rests = toolpath.rest_points.iter().peekable();
    let mut total_s = 0.0;
    let over = |total_s: f64, line: usize, what: &str| -> Result<()> {
        let samples = total_s * stage.sample_rate_hz;
        if samples > args.max_samples as f64 {
            bail!(
                "{}:{line}: the {what} up to this line last at least {total_s:.6e} s, \
                 {samples:.3e} samples at {} Hz: more than --max-samples {}",
                args.program,
                stage.sample_rate_hz,
                args.max_samples
            );
        }
        Ok(())
    };
    for seg in &toolpath.segments {
        while let Some(rest) = rests.next_if(|r| r.u <= seg.u_start) {
            if let RestKind::Dwell { seconds } = rest.kind {
                total_s += seconds;
                over(total_s, rest.line, "dwells and moves")?;
            }
        }
        total_s += seg.curve.arc_length() / seg.meta.feed_cap.min(stage_feed);
        over(total_s, seg.meta.line, "moves (at their feed) and dwells")?;
    }
    for rest in rests {
        if let RestKind::Dwell { seconds } = rest.kind {
            total_s += seconds;
            over(total_s, rest.line, "dwells and moves")?;
        }
    }
    Ok(())
}

/// Program errors are rendered diagnostics already; the rest say which program failed.
pub(super) fn job_error(program: &str, e: JobError) -> anyhow::Error {
    match e {
        JobError::Program(d) => anyhow::Error::new(*d),
        JobError::Scaling(m) => anyhow::anyhow!("{m}"),
        other => anyhow::Error::new(other).context(format!("{program}: no plan")),
    }
}

fn planner_options(args: &Args) -> Result<PlannerOptions> {
    if let Some(k) = args.knots.filter(|&k| k == 0 || k > MAX_KNOTS) {
        bail!("--knots {k}: expected 1 … {MAX_KNOTS} knot spans per section");
    }
    let mut o = PlannerOptions {
        knots: args.knots,
        knot_spacing: args.knot_spacing,
        kind: match args.planner {
            PlannerChoice::Heuristic => PlannerKind::Heuristic,
            PlannerChoice::Optimal => PlannerKind::Optimal,
        },
        // The scan history is only shown by a recording.
        record_scans: args.rerun.is_some(),
        batch_sections: args.batch_sections,
        window_moves: !args.no_window_moves,
        all_levels: args.all_levels,
        reference_intervals: args.reference_intervals,
        ..PlannerOptions::default()
    };
    if let Some(r) = args.retract {
        o.retract = r;
    }
    if let Some(t) = args.tolerance {
        o.tolerance = t;
    }
    if let Some(m) = args.max_scans {
        o.max_scans = m;
    }
    Ok(o)
}

/// Fails early, before any work, when a recording is asked for but cannot be made.
fn check_rerun(path: Option<&Path>) -> Result<()> {
    match path {
        Some(path) if !cfg!(feature = "rerun") => bail!(
            "--rerun {}: this nanofeed was built without Rerun support \
             (install with `cargo install --path . --features rerun`)",
            path.display()
        ),
        _ => Ok(()),
    }
}

#[cfg(feature = "rerun")]
fn save_recording(
    out: &mut std::fs::File,
    args: &Args,
    verified: &VerifiedPlan,
    stage: &Stage,
) -> Result<()> {
    let recording = super::record::Recording {
        title: args.program.clone(),
        verified,
        stage,
        max_points: args.rerun_points,
    };
    let bytes = super::record::encode(&recording)?;
    out.write_all(&bytes).context("writing the Rerun recording")
}

#[cfg(not(feature = "rerun"))]
fn save_recording(
    _out: &mut std::fs::File,
    _args: &Args,
    _verified: &VerifiedPlan,
    _stage: &Stage,
) -> Result<()> {
    unreachable!("check_rerun refuses --rerun without the feature before planning")
}

/// The stage file, or the built-in default.
pub(super) fn load_stage(path: Option<&Path>) -> Result<Stage> {
    let Some(path) = path else {
        return Ok(Stage::builtin_default());
    };
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read stage file {}", path.display()))?;
    Stage::from_toml(&path.display().to_string(), &text)
        .map_err(|e| anyhow::Error::new(nanofeed::diag::Diagnostic::from(e)))
}

fn parse_columns(names: &[String]) -> Result<Vec<Column>> {
    let mut extra = Vec::new();
    for name in names.iter().map(|n| n.trim()).filter(|n| !n.is_empty()) {
        match Column::from_name(name) {
            Some(c) => extra.push(c),
            None => bail!(
                "unknown column `{name}` (expected some of vx,vy,vz,ax,ay,az,jx,jy,jz,feed,u,line,tool,power,dout<n>,aout<n>)"
            ),
        }
    }
    Ok(Column::with_extras(&extra))
}

/// The program text, from a file or (`-`) stdin.
pub(super) fn read_program(name: &str) -> Result<String> {
    if name == "-" {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .context("cannot read the program from stdin")?;
        return Ok(s);
    }
    std::fs::read_to_string(name).with_context(|| format!("cannot read program {name}"))
}

pub(super) fn parse_options(stage: &Stage, args: &ProgramArgs) -> Result<ParseOptions> {
    Ok(ParseOptions {
        stage_unit: stage.units,
        program_in_stage_units: args.program_in_stage_units,
        extra_axes: args
            .extra_axes
            .map(ExtraAxes::from)
            .or(stage.extra_axes)
            .unwrap_or_default(),
        tool_z: args.tool_z,
        blend_tolerance: args.blend_tolerance.or(stage.blend_tolerance),
        exact: args.exact,
        tool: stage.tool,
        tool_table: load_tool_table(&args.tools)?,
        ..ParseOptions::default()
    })
}

pub(super) fn scaling(args: &ProgramArgs) -> Scaling {
    match (args.fit, args.scale) {
        (true, k) => Scaling::Fit(k),
        (false, Some(k)) => Scaling::Scale(k),
        (false, None) => Scaling::AsWritten,
    }
}

/// `None` = stdout.
fn output_target(output: Option<&str>, program: &str, format: Format) -> Option<PathBuf> {
    match output {
        Some("-") => None,
        Some(path) => Some(PathBuf::from(path)),
        None if !std::io::stdout().is_terminal() => None,
        None => {
            let stem = Path::new(program)
                .file_stem()
                .filter(|_| program != "-")
                .map_or("setpoints".into(), |s| s.to_string_lossy().into_owned());
            let ext = match format {
                Format::Csv => "csv",
                Format::Bin => "bin",
            };
            Some(PathBuf::from(format!("{stem}.{ext}")))
        }
    }
}

/// Emits into `out`, or stdout when `None`.
fn write_setpoints(
    verified: &VerifiedPlan,
    columns: &[Column],
    format: Format,
    out: Option<&mut Output>,
    quiet: bool,
) -> Result<emit::EmitSummary> {
    let total = verified.trajectory().sample_count(verified.period_s());
    let bar = progress_bar(total, quiet);
    let mut progress = |done: u64, _total: u64| bar.set_position(done);
    let cancel = emit::interrupt::install().context("cannot install the signal handlers")?;
    let mut emit_into = |out: &mut dyn Write| {
        let mut sink = emit::sink(format, out);
        emit::emit(verified, columns, &mut *sink, cancel, &mut progress).map_err(emit_error)
    };
    let summary = match out {
        None => emit_into(&mut std::io::stdout().lock())?,
        Some(out) => emit_into(out.file())?,
    };
    bar.finish_and_clear();
    Ok(summary)
}

/// Keeps an io error as the error itself (not only its text), so that a closed pipe is
/// recognised by the caller and ends quietly.
pub(super) fn emit_error(e: emit::EmitError) -> anyhow::Error {
    match e {
        emit::EmitError::Io(io) => anyhow::Error::new(io).context("writing setpoints failed"),
        other => anyhow::Error::new(other),
    }
}

/// Runs `work` (which plans with `planner`) under a progress bar over the `sections` the
/// heuristic plans, with an ETA, on a terminal only: a thread reads the planner's section
/// count a few times a second while the work runs. `work` gets the bar (to show a message).
pub(super) fn with_section_bar<T>(
    planner: &PlannerOptions,
    sections: usize,
    quiet: bool,
    work: impl FnOnce(&indicatif::ProgressBar) -> T,
) -> T {
    let heuristic = planner.kind == PlannerKind::Heuristic;
    if quiet || !heuristic || !std::io::stderr().is_terminal() {
        return work(&indicatif::ProgressBar::hidden());
    }
    let bar = indicatif::ProgressBar::new(sections as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "planning {bar:30} {pos}/{len} sections, {elapsed} elapsed, ETA {eta} {msg}",
    ) {
        bar.set_style(style);
    }
    let counter = &planner.sections_done;
    let done = std::sync::atomic::AtomicBool::new(false);
    let out = std::thread::scope(|scope| {
        let poller = scope.spawn(|| {
            while !done.load(std::sync::atomic::Ordering::Relaxed) {
                bar.set_position(counter.get() as u64);
                std::thread::park_timeout(SECTION_BAR_PERIOD);
            }
        });
        let out = work(&bar);
        done.store(true, std::sync::atomic::Ordering::Relaxed);
        poller.thread().unpark();
        out
    });
    bar.finish_and_clear();
    out
}

/// How often the section bar reads the planner's count.
const SECTION_BAR_PERIOD: std::time::Duration = std::time::Duration::from_millis(100);

pub(super) fn progress_bar(total: u64, quiet: bool) -> indicatif::ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    indicatif::ProgressBar::new(total)
}

fn write_report(out: &mut std::fs::File, report: &PlanReport) -> Result<()> {
    serde_json::to_writer_pretty(&mut *out, report)?;
    writeln!(out)?;
    Ok(())
}
