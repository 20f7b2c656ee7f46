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
pub(crate) struct Args {
    /// Setpoint file (CSV or binary, detected), `-` reads stdin.
    pub setpoints: String,
    /// Stage description (TOML) with `[axes.*.piezo]` (the plant) and optionally
    /// `[axes.*.control]`; the built-in stage when absent.
    #[arg(long)]
    pub stage: Option<PathBuf>,
    /// Measure the contour error from this program's path (else from the setpoint polyline).
    #[arg(long)]
    pub program: Option<String>,
    /// Write the JSON report (version 1, see the `simulate` module docs) to this file.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Print the JSON report on stdout.
    #[arg(long)]
    pub json: bool,
    /// No summary on stderr.
    #[arg(short, long)]
    pub quiet: bool,
    /// Exit with code 1 when the peak contour error exceeds this (stage units).
    #[arg(long, value_name = "E")]
    pub max_contour_error: Option<f64>,
    /// Also report the peak contour error within --near-radius of this point (x,y[,z], stage
    /// units), e.g. a corner; samples after the last setpoint count.
    #[arg(
        long,
        help_heading = "Contour and settling",
        value_name = "X,Y[,Z]",
        value_delimiter = ','
    )]
    pub near: Vec<f64>,
    /// Radius of --near (stage units); default 1 µm.
    #[arg(long, help_heading = "Contour and settling", value_name = "R")]
    pub near_radius: Option<f64>,
    /// Simulated time after the last setpoint, for the residual vibration (s).
    #[arg(
        long,
        help_heading = "Contour and settling",
        value_name = "S",
        default_value_t = 0.05
    )]
    pub settle_time: f64,
    /// Settling band (stage units); default 1 nm.
    #[arg(long, help_heading = "Contour and settling", value_name = "B")]
    pub settle_band: Option<f64>,
    #[command(flatten)]
    pub program_args: ProgramArgs,
    /// Write every simulated period as CSV: t,settling,rx,ry,rz,x,y,z,contour,fx,fy,fz.
    #[arg(long, help_heading = "Output", value_name = "FILE.csv")]
    pub trace: Option<PathBuf>,
    /// Save a Rerun recording (commanded vs simulated position, errors over time, the
    /// contour error along the path).
    #[arg(long, help_heading = "Recording", value_name = "FILE.rrd")]
    pub rerun: Option<PathBuf>,
    /// Largest number of points per time series in the Rerun recording.
    #[arg(
        long,
        help_heading = "Recording",
        value_name = "N",
        default_value_t = 20_000
    )]
    pub rerun_points: usize,
}

pub(super) fn run(args: Args) -> Result<Outcome> {
    super::outputs::Files::new()
        .input("the setpoint file", super::outputs::named(&args.setpoints))
        .input("the stage file", args.stage.as_deref())
        .input(
            "the program",
            args.program.as_deref().and_then(super::outputs::named),
        )
        .output("--trace", args.trace.as_deref())
        .output("--report", args.report.as_deref())
        .output("--rerun", args.rerun.as_deref())
        .check()?;
    if let Some(path) = &args.rerun
        && !cfg!(feature = "rerun")
    {
        bail!(
            "--rerun {}: this nanofeed was built without Rerun support \
             (rebuild with the `rerun` feature)",
            path.display()
        );
    }
    let stage = load_stage(args.stage.as_deref())?;
    let options = sim_options(&args, &stage)?;
    let toolpath = match &args.program {
        Some(p) => {
            let job = nanofeed::pipeline::JobOptions {
                parse: parse_options(&stage, &args.program_args)?,
                scaling: scaling(&args.program_args),
                ..Default::default()
            };
            let source = read_program(p)?;
            // The path the plan follows: `plan` chooses blend or stop per section by time,
            // so the contour error is measured against that choice (this plans the program).
            let toolpath = nanofeed::pipeline::planned_toolpath(p, &source, &stage, &job)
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
    let mut kept = args
        .rerun
        .as_ref()
        .map(|_| Decimated::new(args.rerun_points));
    let mut observer = |s: &SampleRecord| {
        if let Some(k) = &mut kept {
            k.push(s);
        }
        match &mut trace {
            Some(t) => t.write(s),
            None => Ok(()),
        }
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
    if let (Some(path), Some(kept)) = (&args.rerun, kept) {
        save_recording(path, &args, &stage, &report, kept)?;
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

/// The samples kept for a recording, in bounded memory: every `stride`-th period; when
/// 2·`max_points` are held, every other one is dropped and the stride doubles. The period of
/// the peak contour error is always kept.
struct Decimated {
    max_points: usize,
    stride: usize,
    seen: usize,
    samples: Vec<SampleRecord>,
    peak: Option<SampleRecord>,
}

impl Decimated {
    fn new(max_points: usize) -> Decimated {
        Decimated {
            max_points: max_points.max(2),
            stride: 1,
            seen: 0,
            samples: Vec::new(),
            peak: None,
        }
    }

    fn push(&mut self, s: &SampleRecord) {
        let c = s.contour.unwrap_or(0.0);
        if self.peak.is_none_or(|p| c > p.contour.unwrap_or(0.0)) {
            self.peak = Some(*s);
        }
        if self.seen.is_multiple_of(self.stride) {
            self.samples.push(*s);
            if self.samples.len() >= 2 * self.max_points {
                let mut i = 0;
                self.samples.retain(|_| {
                    i += 1;
                    i % 2 == 1
                });
                self.stride *= 2;
            }
        }
        self.seen += 1;
    }

    /// The kept samples in time order, the peak included.
    #[cfg_attr(not(feature = "rerun"), allow(dead_code))]
    fn finish(mut self) -> Vec<SampleRecord> {
        if let Some(p) = self.peak {
            let at = self.samples.partition_point(|s| s.t_s < p.t_s);
            if self.samples.get(at).is_none_or(|s| s.t_s != p.t_s) {
                self.samples.insert(at, p);
            }
        }
        self.samples
    }
}

#[cfg(feature = "rerun")]
fn save_recording(
    path: &Path,
    args: &Args,
    stage: &nanofeed::stage::Stage,
    report: &SimReport,
    kept: Decimated,
) -> Result<()> {
    use nanofeed_viz as viz;
    let samples = kept.finish();
    let z0 = samples.first().map_or(0.0, |s| s.commanded[2]);
    let data = viz::SimulationData {
        title: format!("nanofeed simulate {}", args.setpoints),
        summary: report.table(),
        units: stage.units.symbol().to_string(),
        axes: std::array::from_fn(|k| stage.axes[k].is_some()),
        planar: samples
            .iter()
            .all(|s| s.commanded[2] == z0 && s.simulated[2] == z0),
        t_s: samples.iter().map(|s| s.t_s).collect(),
        commanded: samples.iter().map(|s| s.commanded).collect(),
        simulated: samples.iter().map(|s| s.simulated).collect(),
        contour: samples.iter().map(|s| s.contour.unwrap_or(0.0)).collect(),
    };
    let options = viz::RecordingOptions {
        max_points: args.rerun_points,
        ..viz::RecordingOptions::default()
    };
    viz::save_simulation(&data, path, &options)
        .with_context(|| format!("writing the Rerun recording {}", path.display()))
}

#[cfg(not(feature = "rerun"))]
fn save_recording(
    _path: &Path,
    _args: &Args,
    _stage: &nanofeed::stage::Stage,
    _report: &SimReport,
    _kept: Decimated,
) -> Result<()> {
    unreachable!("run refuses --rerun without the feature before any work")
}
