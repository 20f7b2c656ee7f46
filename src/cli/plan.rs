//! `nanofeed plan PROGRAM`: I/O around [`nanofeed::pipeline::plan_program`]: read the program
//! and stage, write the verified setpoints atomically, the report and the recording.

use super::Outcome;
use anyhow::{Context, Result, bail};
use nanofeed::emit::report::PlanReport;
use nanofeed::emit::{self, Column, Format, atomic::AtomicFile};
use nanofeed::pipeline::{self, JobError, JobOptions, Scaling, VerifiedPlan};
use nanofeed::planner::{PlannerKind, PlannerOptions};
use nanofeed::program::ParseOptions;
use nanofeed::stage::Stage;
use std::io::{IsTerminal, Read, Write};
use std::path::{Path, PathBuf};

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
pub enum PlannerChoice {
    Heuristic,
    Optimal,
}

/// How the program is read (shared with `check --program`).
#[derive(Debug, Clone, clap::Args)]
pub struct ProgramArgs {
    /// Read program coordinates as stage units (ignore G20/G21 and unit directives).
    #[arg(long)]
    pub program_in_stage_units: bool,
    /// Scale the program by this factor (about the origin; with --fit, about the centre).
    #[arg(long)]
    pub scale: Option<f64>,
    /// Scale the program to fill 90 % of the stage travel and centre it there.
    #[arg(long)]
    pub fit: bool,
    /// Path tolerance (stage units) of G64 without P and of programs that set no path-control
    /// mode; default: the stage file's `blend_tolerance`, else 100 nm.
    #[arg(long)]
    pub blend_tolerance: Option<f64>,
    /// Exact path: no corner blending or smoothing anywhere (every corner stops).
    #[arg(long)]
    pub exact: bool,
}

#[derive(Debug, clap::Args)]
pub struct Args {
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
    /// Extra columns after t,x,y,z: vx,vy,vz,ax,ay,az,jx,jy,jz,feed,u,line.
    #[arg(long, value_delimiter = ',')]
    pub columns: Vec<String>,
    /// Write the JSON report (see the README) to this file.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// No summary, no warnings, no progress bar on stderr.
    #[arg(short, long)]
    pub quiet: bool,
    #[command(flatten)]
    pub program_args: ProgramArgs,
    /// Knot spans per section.
    #[arg(long)]
    pub knots: Option<usize>,
    /// Mean knot spacing in stage units.
    #[arg(long)]
    pub knot_spacing: Option<f64>,
    /// Retraction factor ρ of the knot search (x ← x₀ + ρ(x_max − x₀)).
    #[arg(long)]
    pub retract: Option<f64>,
    /// Relative time improvement that ends the scans.
    #[arg(long)]
    pub tolerance: Option<f64>,
    #[arg(long)]
    pub max_scans: Option<usize>,
    #[arg(long, value_enum, default_value_t = PlannerChoice::Heuristic)]
    pub planner: PlannerChoice,
    /// Save a Rerun recording of the plan (toolpath coloured by feed, per-axis derivatives
    /// against their limits, the u–u̇ phase plane, the scan history); open it with `rerun FILE`.
    #[arg(long, value_name = "FILE.rrd")]
    pub rerun: Option<PathBuf>,
    /// Largest number of points per time series in the Rerun recording (long programs are
    /// decimated, keeping each bucket's extremes).
    #[arg(long, value_name = "N", default_value_t = 20_000)]
    pub rerun_points: usize,
}

pub fn run(args: Args) -> Result<Outcome> {
    let stage = load_stage(args.stage.as_deref())?;
    let columns = parse_columns(&args.columns)?;
    check_rerun(args.rerun.as_deref())?;
    let source = read_program(&args.program)?;
    let options = JobOptions {
        parse: parse_options(&stage, &args.program_args),
        scaling: scaling(&args.program_args),
        planner: planner_options(&args),
    };
    let verified = pipeline::plan_program(&args.program, &source, &stage, &options)
        .map_err(|e| job_error(&args.program, e))?;
    if !args.quiet {
        for w in verified.warnings() {
            eprintln!("{w}");
        }
    }
    let format: Format = args.format.into();
    let target = output_target(args.output.as_deref(), &args.program, format);
    let summary = write_setpoints(&verified, &columns, format, &target, args.quiet)?;
    if let Some(path) = &args.rerun {
        save_recording(path, &args, &verified, &stage)?;
    }
    let report = PlanReport::new(&args.program, &stage, &verified, &summary);
    if let Some(path) = &args.report {
        write_report(path, &report)?;
    }
    if !args.quiet {
        eprintln!("nanofeed: {}", report.summary());
        if let Some(path) = target {
            eprintln!("nanofeed: wrote {}", path.display());
        }
    }
    Ok(Outcome::Ok)
}

/// Program errors are rendered diagnostics already; the rest say which program failed.
pub(super) fn job_error(program: &str, e: JobError) -> anyhow::Error {
    match e {
        JobError::Program(d) => anyhow::Error::new(*d),
        JobError::Scaling(m) => anyhow::anyhow!("{m}"),
        other => anyhow::Error::new(other).context(format!("{program}: no plan")),
    }
}

fn planner_options(args: &Args) -> PlannerOptions {
    let mut o = PlannerOptions {
        knots: args.knots,
        knot_spacing: args.knot_spacing,
        kind: match args.planner {
            PlannerChoice::Heuristic => PlannerKind::Heuristic,
            PlannerChoice::Optimal => PlannerKind::Optimal,
        },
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
    o
}

/// Fails early, before any work, when a recording is asked for but cannot be made.
fn check_rerun(path: Option<&Path>) -> Result<()> {
    match path {
        Some(path) if !cfg!(feature = "rerun") => bail!(
            "--rerun {}: this nanofeed was built without Rerun support \
             (rebuild with the default `rerun` feature)",
            path.display()
        ),
        _ => Ok(()),
    }
}

#[cfg(feature = "rerun")]
fn save_recording(path: &Path, args: &Args, verified: &VerifiedPlan, stage: &Stage) -> Result<()> {
    let recording = super::record::Recording {
        title: args.program.clone(),
        verified,
        stage,
        max_points: args.rerun_points,
    };
    super::record::save(&recording, path)
}

#[cfg(not(feature = "rerun"))]
fn save_recording(
    _path: &Path,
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
                "unknown column `{name}` (expected some of vx,vy,vz,ax,ay,az,jx,jy,jz,feed,u,line)"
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

pub(super) fn parse_options(stage: &Stage, args: &ProgramArgs) -> ParseOptions {
    ParseOptions {
        stage_unit: stage.units,
        program_in_stage_units: args.program_in_stage_units,
        blend_tolerance: args.blend_tolerance.or(stage.blend_tolerance),
        exact: args.exact,
        ..ParseOptions::default()
    }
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

fn write_setpoints(
    verified: &VerifiedPlan,
    columns: &[Column],
    format: Format,
    target: &Option<PathBuf>,
    quiet: bool,
) -> Result<emit::EmitSummary> {
    let total = verified.trajectory().sample_count(verified.period_s());
    let bar = progress_bar(total, quiet);
    let mut progress = |done: u64, _total: u64| bar.set_position(done);
    let cancel = emit::interrupt::install().context("cannot install the signal handlers")?;
    let mut emit_into = |out: &mut dyn Write| {
        let mut sink = emit::sink(format, out);
        emit::emit(verified, columns, &mut *sink, &cancel, &mut progress).map_err(emit_error)
    };
    let summary = match target {
        None => emit_into(&mut std::io::stdout().lock())?,
        Some(path) => {
            let mut file = AtomicFile::create(path)
                .with_context(|| format!("cannot create the output beside {}", path.display()))?;
            let summary = emit_into(file.file())
                .with_context(|| format!("{} was not written", path.display()))?;
            file.commit()
                .with_context(|| format!("cannot write {}", path.display()))?;
            summary
        }
    };
    bar.finish_and_clear();
    Ok(summary)
}

/// Keeps an io error as the error itself (not only its text), so that a closed pipe is
/// recognised by the caller and ends quietly.
fn emit_error(e: emit::EmitError) -> anyhow::Error {
    match e {
        emit::EmitError::Io(io) => anyhow::Error::new(io).context("writing setpoints failed"),
        other => anyhow::Error::new(other),
    }
}

fn progress_bar(total: u64, quiet: bool) -> indicatif::ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    indicatif::ProgressBar::new(total)
}

fn write_report(path: &Path, report: &PlanReport) -> Result<()> {
    let mut file = AtomicFile::create(path)
        .with_context(|| format!("cannot create the report beside {}", path.display()))?;
    serde_json::to_writer_pretty(&mut *file.file(), report)?;
    writeln!(file.file())?;
    file.commit()
        .with_context(|| format!("cannot write {}", path.display()))
}
