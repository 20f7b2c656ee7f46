//! `nanofeed check SETPOINTS|-`: verify a setpoint file from its samples alone.

use super::Outcome;
use super::plan::{ProgramArgs, load_stage, parse_options, read_program, scaling};
use anyhow::{Context, Result};
use nanofeed::check::{CheckError, check_stream};
use std::io::BufRead;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Setpoint file (CSV or binary, detected), `-` reads stdin.
    pub setpoints: String,
    /// Stage description (TOML); the built-in stage when absent.
    #[arg(long)]
    pub stage: Option<PathBuf>,
    /// Also report the largest distance of any sample from this program's path as programmed
    /// (the polyline and arcs as written: blends and smoothing are not applied to it).
    #[arg(long)]
    pub program: Option<String>,
    /// Print the report as JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub program_args: ProgramArgs,
}

pub(crate) fn run(args: Args) -> Result<Outcome> {
    let stage = load_stage(args.stage.as_deref())?;
    let toolpath = match &args.program {
        Some(p) => {
            let options = nanofeed::pipeline::JobOptions {
                // The programmed geometry as written: no blends, no smoothing.
                parse: nanofeed::program::ParseOptions {
                    exact: true,
                    ..parse_options(&stage, &args.program_args)
                },
                scaling: scaling(&args.program_args),
                ..Default::default()
            };
            let source = read_program(p)?;
            let (toolpath, _warnings) =
                nanofeed::pipeline::program_toolpath(p, &source, &stage, &options)
                    .map_err(|e| super::plan::job_error(p, e))?;
            Some(toolpath)
        }
        None => None,
    };
    let input: Box<dyn BufRead> = if args.setpoints == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let file = std::fs::File::open(&args.setpoints)
            .with_context(|| format!("cannot open {}", args.setpoints))?;
        Box::new(std::io::BufReader::with_capacity(1 << 16, file))
    };
    let report =
        check_stream(&args.setpoints, input, &stage, toolpath.as_ref()).map_err(|e| match e {
            CheckError::Malformed(d) => anyhow::Error::new(*d),
            other => anyhow::Error::new(other),
        })?;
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
