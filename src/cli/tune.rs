//! `nanofeed tune PROGRAM... --stage STAGE.toml --max-contour-error E`: I/O around
//! [`nanofeed::tune::tune`]: read the programs and the stage, run the search with a progress
//! bar, write the tuned stage file, the JSON report and the trade-off plot (all atomically).

use super::Outcome;
use super::plan::{ProgramArgs, job_error, parse_options, progress_bar, read_program, scaling};
use anyhow::{Context, Result};
use nanofeed::emit::atomic::Output;
use nanofeed::pipeline::JobOptions;
use nanofeed::plot::{Chart, Scale, Series, Style};
use nanofeed::stage::Stage;
use nanofeed::tune::{self, Evaluation, Family, Program, TuneError, TuneOptions, Tuned};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Version of the `--report` JSON (keys are only ever added).
const REPORT_VERSION: u32 = 1;

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Programs to tune for (G-code or spline paths); the total cycle time is minimised.
    #[arg(required = true)]
    pub programs: Vec<String>,
    /// Stage file with `[axes.*.piezo]` and `[axes.*.control]` (the loop model).
    #[arg(long)]
    pub stage: PathBuf,
    /// E: largest simulated peak contour error, distance from the program's path (stage units).
    #[arg(long, value_name = "E")]
    pub max_contour_error: f64,
    /// R: largest residual vibration |r_N − y| after the last setpoint (stage units).
    #[arg(long, value_name = "R")]
    pub max_residual: Option<f64>,
    /// Simulated time after the last setpoint, for the residual (s).
    #[arg(long, value_name = "S", default_value_t = 0.05)]
    pub settle_time: f64,
    /// Write the tuned stage file here (default: stdout).
    #[arg(short, long, value_name = "TUNED.toml")]
    pub output: Option<PathBuf>,
    /// Write every evaluation as JSON (version 1) to this file.
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
    /// Write the trade-off (cycle time against contour error, every evaluation) as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub program_args: ProgramArgs,
    /// No summary on stderr.
    #[arg(short, long)]
    pub quiet: bool,
}

/// The `--report` document.
#[derive(Serialize)]
struct Report<'a> {
    version: u32,
    stage: String,
    units: &'a str,
    programs: Vec<&'a str>,
    max_contour_error: f64,
    max_residual: Option<f64>,
    range: Option<tune::TauRange>,
    evaluations: &'a [Evaluation],
    chosen: Option<usize>,
    jerk_only: Option<usize>,
    breaks: &'a [tune::Break],
    error: Option<String>,
}

pub(super) fn run(args: Args) -> Result<Outcome> {
    check_outputs(&args)?;
    let text = std::fs::read_to_string(&args.stage)
        .with_context(|| format!("cannot read stage file {}", args.stage.display()))?;
    let stage = Stage::from_toml(&args.stage.display().to_string(), &text)
        .map_err(|e| anyhow::Error::new(nanofeed::diag::Diagnostic::from(e)))?;
    let programs = args
        .programs
        .iter()
        .map(|name| {
            Ok(Program {
                name: name.clone(),
                source: read_program(name)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let options = TuneOptions {
        max_contour_error: args.max_contour_error,
        max_residual: args.max_residual,
        settle_s: args.settle_time,
        job: JobOptions {
            parse: parse_options(&stage, &args.program_args)?,
            scaling: scaling(&args.program_args),
            ..Default::default()
        },
    };
    let bar = progress_bar(tune::MAX_EVALUATIONS as u64, args.quiet);
    let result = tune::tune(&programs, &stage, &options, &|| bar.inc(1));
    bar.finish_and_clear();
    let tuned = match result {
        Ok(t) => t,
        Err(TuneError::Infeasible { ref record, .. }) if args.report.is_some() => {
            let err = result.as_ref().err().map(ToString::to_string);
            write_report(&args, &stage, (record, None, err))?;
            return Err(tune_error(result.unwrap_err()));
        }
        Err(e) => return Err(tune_error(e)),
    };
    let header = header(&args, &stage, &tuned);
    let written = tune::stage_file::rewrite(&text, &tuned.best().limits, &header)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.stage.display()))?;
    if args.report.is_some() {
        write_report(&args, &stage, (&tuned.evaluations, Some(&tuned), None))?;
    }
    if let Some(path) = &args.plot {
        write_atomically(
            path,
            "plot",
            trade_off(&args, &stage, &tuned).to_svg().as_bytes(),
        )?;
    }
    match &args.output {
        Some(path) => write_atomically(path, "tuned stage file", written.as_bytes())?,
        None => std::io::stdout().write_all(written.as_bytes())?,
    }
    if !args.quiet {
        eprint!("{}", summary(&args, &stage, &tuned));
    }
    Ok(Outcome::Ok)
}

/// Refuses, before any work, an output that cannot be created, that is an input, or that
/// another output names too.
fn check_outputs(args: &Args) -> Result<()> {
    let files = super::outputs::Files::new().input("the stage file", Some(args.stage.as_path()));
    args.programs
        .iter()
        .fold(files, |files, p| {
            files.input("an input program", super::outputs::named(p))
        })
        .output("-o", args.output.as_deref())
        .output("--report", args.report.as_deref())
        .output("--plot", args.plot.as_deref())
        .check()
}

fn write_atomically(path: &Path, what: &str, bytes: &[u8]) -> Result<()> {
    let mut out = Output::open(path)
        .with_context(|| format!("cannot create the {what} {}", path.display()))?;
    out.file()
        .write_all(bytes)
        .and_then(|()| out.sync())
        .with_context(|| format!("cannot write {}", path.display()))?;
    out.commit()
        .with_context(|| format!("cannot write {}", path.display()))
}

fn write_report(
    args: &Args,
    stage: &Stage,
    (evaluations, tuned, error): (&[Evaluation], Option<&Tuned>, Option<String>),
) -> Result<()> {
    let Some(path) = &args.report else {
        return Ok(());
    };
    let report = Report {
        version: REPORT_VERSION,
        stage: args.stage.display().to_string(),
        units: stage.units.symbol(),
        programs: args.programs.iter().map(String::as_str).collect(),
        max_contour_error: args.max_contour_error,
        max_residual: args.max_residual,
        range: tuned.map(|t| t.range),
        evaluations,
        chosen: tuned.map(|t| t.chosen),
        jerk_only: tuned.and_then(|t| t.jerk_only),
        breaks: tuned.map_or(&[], |t| &t.breaks),
        error,
    };
    let mut text = serde_json::to_string_pretty(&report)?;
    text.push('\n');
    write_atomically(path, "report", text.as_bytes())
}

fn tune_error(e: TuneError) -> anyhow::Error {
    match e {
        TuneError::Plan { program, source } => job_error(&program, *source),
        other => anyhow::Error::new(other),
    }
}

/// The limits of the first axis in one phrase (`jerk 4.83e7, jounce 2.33e11`, or `v/a only`).
fn limits_phrase(e: &Evaluation) -> String {
    let l = e.limits.first_axis();
    let parts: Vec<String> = [
        ("jerk", l.jerk),
        ("jounce", l.jounce),
        ("crackle", l.crackle),
    ]
    .iter()
    .filter_map(|(name, v)| v.map(|v| format!("{name} {v:e}")))
    .collect();
    if parts.is_empty() {
        "v/a only".into()
    } else {
        parts.join(", ")
    }
}

/// How the chosen evaluation was made, in words.
fn how(e: &Evaluation) -> String {
    match (e.family, e.tau_s, e.raised) {
        (Family::VelocityAcceleration, ..) => "velocity and acceleration alone".into(),
        (Family::JerkOnly, Some(t), _) => format!("jerk only, j = a/τ, τ = {t:.4e} s"),
        (Family::Refined, Some(t), Some((order, f))) => format!(
            "j = a/τ, s = j/τ, c = s/τ with τ = {t:.4e} s, then the {} limit ×{f}",
            ["jerk", "jounce", "crackle"][order - 3]
        ),
        (_, Some(t), _) => format!("j = a/τ, s = j/τ, c = s/τ with τ = {t:.4e} s"),
        _ => String::new(),
    }
}

fn header(args: &Args, stage: &Stage, tuned: &Tuned) -> Vec<String> {
    let u = stage.units.symbol();
    let best = tuned.best();
    let residual = args
        .max_residual
        .map_or(String::new(), |r| format!(" and residual ≤ {r} {u}"));
    let names: Vec<&str> = args.programs.iter().map(|p| file_name(p)).collect();
    vec![
        format!(
            "jerk/jounce/crackle chosen for a simulated peak contour error ≤ {} {u}{residual}",
            args.max_contour_error
        ),
        format!(
            "on this file's loop model, for {} ({} plan+simulate evaluations).",
            names.join(", "),
            tuned.evaluations.len()
        ),
        format!(
            "Chosen: {}: {:.5} s, peak contour error {:.4e} {u}, residual {:.4e} {u}.",
            how(best),
            best.duration_s,
            best.contour_peak,
            best.residual_peak
        ),
    ]
}

fn file_name(p: &str) -> &str {
    Path::new(p)
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or(p)
}

fn summary(args: &Args, stage: &Stage, tuned: &Tuned) -> String {
    let u = stage.units.symbol();
    let mut out = format!(
        "nanofeed tune: E = {} {u}, {} evaluations, τ in [{:.3e}, {:.3e}] s\n",
        args.max_contour_error,
        tuned.evaluations.len(),
        tuned.range.min_s,
        tuned.range.max_s
    );
    out.push_str("  family           tau_s       duration_s  contour      residual     ok  limits (axis x)\n");
    for (k, e) in tuned.evaluations.iter().enumerate() {
        let mark = if k == tuned.chosen { "*" } else { " " };
        let tau = e.tau_s.map_or("-".to_string(), |t| format!("{t:.4e}"));
        let family = match (e.family, e.raised) {
            (Family::Refined, Some((o, f))) => {
                format!("{}×{f}", ["jerk", "jounce", "crackle"][o - 3])
            }
            (f, _) => format!("{f:?}"),
        };
        out.push_str(&format!(
            "{mark} {family:<16} {tau:<11} {:<11.5} {:<12.4e} {:<12.4e} {:<3} {}\n",
            e.duration_s,
            e.contour_peak,
            e.residual_peak,
            if e.feasible { "yes" } else { "no" },
            e.error.clone().unwrap_or_else(|| limits_phrase(e))
        ));
    }
    let best = tuned.best();
    out.push_str(&format!(
        "chosen: {} ({}): {:.5} s, contour {:.4e} {u}\n",
        limits_phrase(best),
        how(best),
        best.duration_s,
        best.contour_peak
    ));
    match tuned.best_jerk_only() {
        Some(j) => out.push_str(&format!(
            "fastest jerk-only limit meeting E: {}: {:.5} s, contour {:.4e} {u}\n",
            limits_phrase(j),
            j.duration_s,
            j.contour_peak
        )),
        None if best.family == Family::VelocityAcceleration => {
            out.push_str("velocity and acceleration alone meet E: no higher-order limit\n")
        }
        None => out.push_str("no jerk-only limit in range meets E\n"),
    }
    for b in &tuned.breaks {
        out.push_str(&format!(
            "monotonicity: {:?} τ {:.4e} → {:.4e} s: {} {:.6e} → {:.6e}\n",
            b.family, b.tau_lo_s, b.tau_hi_s, b.quantity, b.at_lo, b.at_hi
        ));
    }
    out
}

/// Cycle time against peak contour error for every evaluation, the budget and the choice.
fn trade_off(args: &Args, stage: &Stage, tuned: &Tuned) -> Chart {
    let u = stage.units.symbol();
    let of = |family: Family| {
        let mut points: Vec<(f64, f64)> = tuned
            .evaluations
            .iter()
            .filter(|e| e.family == family)
            .map(|e| (e.contour_peak, e.duration_s))
            .collect();
        points.sort_by(|a, b| a.1.total_cmp(&b.1));
        points
    };
    let times: Vec<f64> = tuned
        .evaluations
        .iter()
        .map(|e| e.duration_s)
        .filter(|t| t.is_finite())
        .collect();
    let (t_lo, t_hi) = times
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &t| (a.min(t), b.max(t)));
    let best = tuned.best();
    let series = [
        (
            "j = a/τ, s = j/τ, c = s/τ",
            Style::Line,
            of(Family::TimeConstant),
        ),
        ("jerk only, j = a/τ", Style::Line, of(Family::JerkOnly)),
        ("one order raised", Style::Points, of(Family::Refined)),
        ("v/a only", Style::Points, of(Family::VelocityAcceleration)),
        (
            "budget E",
            Style::Dashed,
            vec![
                (args.max_contour_error, t_lo),
                (args.max_contour_error, t_hi),
            ],
        ),
        (
            "chosen",
            Style::Marked,
            vec![(best.contour_peak, best.duration_s)],
        ),
    ];
    Chart {
        title: format!(
            "nanofeed tune: {} on {}",
            args.programs
                .iter()
                .map(|p| file_name(p))
                .collect::<Vec<_>>()
                .join(", "),
            file_name(&args.stage.display().to_string())
        ),
        x_label: format!("simulated peak contour error ({})", u.replace("um", "µm")),
        y_label: "cycle time (s)".into(),
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        series: series
            .into_iter()
            .filter(|(_, _, p)| !p.is_empty())
            .map(|(name, style, points)| Series {
                name: name.into(),
                style,
                points,
            })
            .collect(),
    }
}
