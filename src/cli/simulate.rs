//! `nanofeed simulate SETPOINTS|-`: I/O around [`nanofeed::simulate::simulate`]: read the
//! stage, the program (for the contour error) and the setpoints, write the report, the
//! per-sample trace and the recording.

use super::Outcome;
use super::plan::{ProgramArgs, load_stage, parse_options, read_program, scaling};
use anyhow::{Context, Result, bail};
use nanofeed::check::{CheckError, input};
use nanofeed::emit::atomic::AtomicFile;
use nanofeed::simulate::{SampleRecord, SimError, SimOptions, SimReport, simulate};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

/// Default settling band: 1 nm, in micrometres (converted to the stage's unit).
const DEFAULT_BAND_UM: f64 = 1e-3;
/// Default radius of `--near`: 1 µm, in micrometres.
const DEFAULT_NEAR_RADIUS_UM: f64 = 1.0;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Setpoint file (CSV or binary, detected), `-` reads stdin.
    pub setpoints: String,
    /// Stage description (TOML) with `[axes.*.piezo]` (the plant) and optionally
    /// `[axes.*.control]`; the built-in stage when absent.
    #[arg(long)]
    pub stage: Option<PathBuf>,
    /// Measure the contour error from this program's path (else from the setpoint polyline).
    #[arg(long)]
    pub program: Option<String>,
    #[command(flatten)]
    pub program_args: ProgramArgs,
    /// Write the JSON report (version 1, see the `simulate` module docs) to this file.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Print the JSON report on stdout.
    #[arg(long)]
    pub json: bool,
    /// Exit with code 1 when the peak contour error exceeds this (stage units).
    #[arg(long, value_name = "E")]
    pub max_contour_error: Option<f64>,
    /// Also report the peak contour error within --near-radius of this point (x,y[,z], stage
    /// units), e.g. a corner; samples after the last setpoint count.
    #[arg(long, value_name = "X,Y[,Z]", value_delimiter = ',')]
    pub near: Vec<f64>,
    /// Radius of --near (stage units); default 1 µm.
    #[arg(long, value_name = "R")]
    pub near_radius: Option<f64>,
    /// Simulated time after the last setpoint, for the residual vibration (s).
    #[arg(long, value_name = "S", default_value_t = 0.05)]
    pub settle_time: f64,
    /// Settling band (stage units); default 1 nm.
    #[arg(long, value_name = "B")]
    pub settle_band: Option<f64>,
    /// Write every simulated period as CSV: t,settling,rx,ry,rz,x,y,z,contour,fx,fy,fz.
    #[arg(long, value_name = "FILE.csv")]
    pub trace: Option<PathBuf>,
    /// Save a Rerun recording (commanded vs simulated position, errors over time, the
    /// contour error along the path).
    #[arg(long, value_name = "FILE.rrd")]
    pub rerun: Option<PathBuf>,
    /// Largest number of points per time series in the Rerun recording.
    #[arg(long, value_name = "N", default_value_t = 20_000)]
    pub rerun_points: usize,
    /// No summary on stderr.
    #[arg(short, long)]
    pub quiet: bool,
}

pub fn run(args: Args) -> Result<Outcome> {
    if let Some(path) = &args.rerun {
        bail!(
            "--rerun {}: recordings of simulations are not available in this nanofeed",
            path.display()
        );
    }
    let stage = load_stage(args.stage.as_deref())?;
    let options = sim_options(&args, &stage)?;
    let toolpath = match &args.program {
        Some(p) => {
            let job = nanofeed::pipeline::JobOptions {
                parse: parse_options(&stage, &args.program_args),
                scaling: scaling(&args.program_args),
                ..Default::default()
            };
            let source = read_program(p)?;
            let (toolpath, _warnings) =
                nanofeed::pipeline::program_toolpath(p, &source, &stage, &job)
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
    let mut source = input::open(&args.setpoints, input).map_err(check_error)?;
    let mut trace = args.trace.as_deref().map(Trace::create).transpose()?;
    let mut observer = |s: &SampleRecord| match &mut trace {
        Some(t) => t.write(s),
        None => Ok(()),
    };
    let report = simulate(
        &args.setpoints,
        &mut *source,
        &stage,
        toolpath.as_ref(),
        &options,
        &mut observer,
    )
    .map_err(sim_error)?;
    if let Some(t) = trace {
        t.commit()?;
    }
    finish(&args, &report)
}

fn finish(args: &Args, report: &SimReport) -> Result<Outcome> {
    if let Some(path) = &args.report {
        let mut file = AtomicFile::create(path)
            .with_context(|| format!("cannot create the report beside {}", path.display()))?;
        serde_json::to_writer_pretty(&mut *file.file(), report)?;
        writeln!(file.file())?;
        file.commit()
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(report)?);
    }
    if !args.quiet {
        for w in &report.warnings {
            eprintln!("nanofeed: warning: {w}");
        }
        eprint!("{}", report.table());
    }
    Ok(if report.ok {
        Outcome::Ok
    } else {
        Outcome::LimitsViolated
    })
}

fn sim_options(args: &Args, stage: &nanofeed::stage::Stage) -> Result<SimOptions> {
    let band = args
        .settle_band
        .unwrap_or(DEFAULT_BAND_UM / stage.units.in_um());
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            bail!("{name} must be a finite number > 0, got {v}")
        }
    };
    Ok(SimOptions {
        settle_s: positive("--settle-time", args.settle_time)?,
        settle_band: positive("--settle-band", band)?,
        max_contour_error: args
            .max_contour_error
            .map(|m| positive("--max-contour-error", m))
            .transpose()?,
        near: match args.near.as_slice() {
            [] => None,
            p if p.len() > 3 || p.len() < 2 => {
                bail!("--near takes x,y or x,y,z, got {} values", p.len())
            }
            p => {
                let radius = args
                    .near_radius
                    .unwrap_or(DEFAULT_NEAR_RADIUS_UM / stage.units.in_um());
                let point = [p[0], p[1], p.get(2).copied().unwrap_or(0.0)];
                if point.iter().any(|c| !c.is_finite()) {
                    bail!("--near must be finite coordinates, got {p:?}");
                }
                Some((point, positive("--near-radius", radius)?))
            }
        },
    })
}

/// Located input errors print as diagnostics; the rest as they are.
fn check_error(e: CheckError) -> anyhow::Error {
    match e {
        CheckError::Malformed(d) => anyhow::Error::new(*d),
        other => anyhow::Error::new(other),
    }
}

fn sim_error(e: SimError) -> anyhow::Error {
    match e {
        SimError::Input(c) => check_error(c),
        SimError::Io(io) => anyhow::Error::new(io).context("writing the trace failed"),
        other => anyhow::Error::new(other),
    }
}

/// The per-sample CSV, written atomically.
struct Trace {
    file: AtomicFile,
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
}

impl Trace {
    fn create(path: &Path) -> Result<Trace> {
        let mut file = AtomicFile::create(path)
            .with_context(|| format!("cannot create the trace beside {}", path.display()))?;
        let handle = file
            .file()
            .try_clone()
            .with_context(|| format!("cannot write {}", path.display()))?;
        let mut out = std::io::BufWriter::with_capacity(1 << 16, handle);
        writeln!(out, "t,settling,rx,ry,rz,x,y,z,contour,fx,fy,fz")?;
        Ok(Trace {
            file,
            path: path.to_path_buf(),
            out,
        })
    }

    fn write(&mut self, s: &SampleRecord) -> std::io::Result<()> {
        let [rx, ry, rz] = s.commanded;
        let [x, y, z] = s.simulated;
        let [fx, fy, fz] = s.force_n;
        let contour = s.contour.map_or(String::new(), |c| c.to_string());
        writeln!(
            self.out,
            "{},{},{rx},{ry},{rz},{x},{y},{z},{contour},{fx},{fy},{fz}",
            s.t_s, s.settling as u8
        )
    }

    fn commit(mut self) -> Result<()> {
        self.out
            .flush()
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        drop(self.out);
        self.file
            .commit()
            .with_context(|| format!("cannot write {}", self.path.display()))
    }
}
