//! `nanofeed check SETPOINTS|-`: verify a setpoint file from its samples alone.

use super::Outcome;
use super::plan::{ProgramArgs, load_stage, parse_options, read_program, scaling};
use anyhow::{Context, Result};
use nanofeed::check::{CheckError, check_stream_planned};
use nanofeed::path::Toolpath;
use nanofeed::pipeline::JobOptions;
use nanofeed::program::ParseOptions;
use std::io::BufRead;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Setpoint file (CSV or binary, detected), `-` reads stdin.
    pub setpoints: String,
    /// Stage description (TOML); the built-in stage when absent.
    #[arg(long)]
    pub stage: Option<PathBuf>,
    /// Also check the largest distance of any sample from this program's path as programmed
    /// (the polyline and arcs as written: blends and smoothing are not applied to it) against
    /// --max-deviation; and that every switch of the file's `tool` and `dout<n>` columns
    /// happens within one servo period of its programmed position (missing or extra switches
    /// are errors naming the program line).
    #[arg(long)]
    pub program: Option<String>,
    /// With --program: the largest distance (stage units) a sample may have from the
    /// programmed path; exit 1 above it. Default: the plan's own tolerance, the blend
    /// tolerance (--blend-tolerance, else the stage file's, else 100 nm) plus the largest
    /// deviation the program's blends and smoothed runs have when planned (G64 P/Q).
    #[arg(long, value_name = "D", value_parser = parse_max_deviation, requires = "program",
        allow_negative_numbers = true)]
    pub max_deviation: Option<f64>,
    /// Print the report as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub program_args: ProgramArgs,
}

/// `--max-deviation`: a finite distance ≥ 0.
fn parse_max_deviation(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(d) if d.is_finite() && d >= 0.0 => Ok(d),
        Ok(d) => Err(format!(
            "{d} is not a distance: expected a finite number ≥ 0 (stage units)"
        )),
        Err(e) => Err(format!("{e}: expected a finite number ≥ 0 (stage units)")),
    }
}

/// The program as `check` needs it.
struct ProgramGeometry {
    /// The path as written (no blends, no smoothing).
    programmed: Toolpath,
    /// The toolpath as `plan` builds and samples it (blends, smoothing, output events).
    planned: Toolpath,
    /// The deviation limit.
    limit: f64,
}

/// The programmed and the planned path and the deviation limit: `--max-deviation`, else the
/// plan's own tolerance (see [`Args::max_deviation`]).
fn program_geometry(
    name: &str,
    args: &Args,
    stage: &nanofeed::stage::Stage,
) -> Result<ProgramGeometry> {
    let parse = parse_options(stage, &args.program_args)?;
    let job = |parse| JobOptions {
        parse,
        scaling: scaling(&args.program_args),
        ..Default::default()
    };
    let source = read_program(name)?;
    let toolpath_of = |parse| {
        nanofeed::pipeline::program_toolpath(name, &source, stage, &job(parse))
            .map(|(toolpath, _warnings)| toolpath)
            .map_err(|e| super::plan::job_error(name, e))
    };
    let programmed = toolpath_of(ParseOptions {
        exact: true,
        ..parse.clone()
    })?;
    let blend_tolerance = parse.blend_tolerance_stage();
    let planned = toolpath_of(parse)?;
    let limit = match args.max_deviation {
        Some(d) => d,
        // The toolpath as `plan` builds it: its blends and smoothed runs, measured.
        None => blend_tolerance + planned.max_deviation(),
    };
    Ok(ProgramGeometry {
        programmed,
        planned,
        limit,
    })
}

pub(crate) fn run(args: Args) -> Result<Outcome> {
    let stage = load_stage(args.stage.as_deref())?;
    let program = args
        .program
        .as_deref()
        .map(|name| program_geometry(name, &args, &stage).map(|g| (name, g)))
        .transpose()?;
    let input: Box<dyn BufRead> = if args.setpoints == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let file = std::fs::File::open(&args.setpoints)
            .with_context(|| format!("cannot open {}", args.setpoints))?;
        Box::new(std::io::BufReader::with_capacity(1 << 16, file))
    };
    let programmed = program.as_ref().map(|(_, g)| &g.programmed);
    let planned = program.as_ref().map(|(_, g)| &g.planned);
    let mut report = check_stream_planned(&args.setpoints, input, &stage, programmed, planned)
        .map_err(|e| match e {
            CheckError::Malformed(d) => anyhow::Error::new(*d),
            other => anyhow::Error::new(other),
        })?;
    if let Some((name, g)) = &program {
        report.limit_path_deviation(g.limit, name);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.table(stage.units.symbol()));
    }
    Ok(if report.ok {
        Outcome::Ok
    } else {
        Outcome::LimitsViolated
    })
}
