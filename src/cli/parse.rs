//! `nanofeed parse PROGRAM [--json]`: reads a program (G-code or spline path) and prints what
//! the toolpath is: blocks, segments, path length, bounding box, rest points; warnings go to
//! stderr. A bad program is a located error (exit 2).
//!
//! JSON output (`--json`, one object on stdout; field names are stable):
//! `file` (string), `kind` ("g_code" | "spline_path"), `unit` (stage unit symbol), `blocks`,
//! `segments` (count), `segments_by_kind` ({rapid, linear, arc, bezier, spline}: counts of
//! cubic pieces), `length` (arc length, stage units), `parameter_length` (the range of u, which
//! rest points are given in; within about 1 % of the arc length), `bounding_box`
//! ({min: [x, y, z], max: [x, y, z]}, origin included), `rest_points` ([{u, line, kind, and
//! angle_deg for "corner" / seconds for "dwell"}]), `warnings` ([{line, col, message}]),
//! `max_deviation` (largest measured distance of the toolpath from the programmed path, stage
//! units: blends and smoothed runs; 0 on the exact path) and `deviations` ([{line, deviation}],
//! one per blend or smoothed run), `outputs` ([{u, line, kind, …}]: the tool events, kind
//! "tool" {on}, "power" {level, dynamic}, "digital" {index, on}, "analog" {index, value}).

use super::Outcome;
use anyhow::Context;
use nanofeed::diag::{Diagnostic, Severity};
use nanofeed::path::{MotionKind, RestKind, Toolpath};
use nanofeed::program::{ParseOptions, ParsedProgram, parse_program};
use nanofeed::units::LengthUnit;
use serde::Serialize;
use std::io::{Read, Write};

/// Rest points listed in text output before eliding the rest (`--json` lists all).
const TEXT_REST_POINTS: usize = 20;

#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// The program: G-code (.ngc, .nc, .gcode, .tap, …) or a spline-path point list (.txt,
    /// .csv, .dat, …; other names are told apart by content). `-` reads standard input,
    /// named `<stdin>` in messages.
    pub program: String,
    /// Print one JSON object on stdout instead of the text summary (field names are stable:
    /// file, kind, unit, blocks, segments, segments_by_kind, length, parameter_length, bounding_box,
    /// rest_points, warnings).
    #[arg(long)]
    pub json: bool,
    /// Length unit of the stage; the toolpath's coordinates, length and the arc tolerance are
    /// in it. Programs in mm (G21) or inch (G20) are converted.
    #[arg(long, value_enum, default_value_t = StageUnit::Um)]
    pub stage_unit: StageUnit,
    /// Read the program's numbers as stage units directly (G20/G21 and unit directives are
    /// then ignored), for programs written for the stage itself.
    #[arg(long)]
    pub program_in_stage_units: bool,
    /// Largest distance between an arc (G2/G3) and a cubic approximation, in stage units.
    /// Arcs are exact pieces now, so this only has to be a positive number (kept so that
    /// existing scripts keep working). The default 1e-4 is 0.1 nm on a micrometre stage.
    #[arg(long, help_heading = "Toolpath", default_value_t = ParseOptions::default().arc_tolerance)]
    pub arc_tolerance: f64,
    /// Path tolerance (stage units) of G64 without P and of programs that set no path-control
    /// mode (default 100 nm).
    #[arg(long, help_heading = "Toolpath")]
    pub blend_tolerance: Option<f64>,
    /// Exact path: no corner blending or smoothing anywhere (every corner stops).
    #[arg(long, help_heading = "Toolpath")]
    pub exact: bool,
    #[command(flatten)]
    pub tools: super::plan::ToolTableArgs,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StageUnit {
    Nm,
    Um,
    Mm,
}

impl From<StageUnit> for LengthUnit {
    fn from(u: StageUnit) -> Self {
        match u {
            StageUnit::Nm => LengthUnit::Nm,
            StageUnit::Um => LengthUnit::Um,
            StageUnit::Mm => LengthUnit::Mm,
        }
    }
}

/// Reads the program text; non-UTF-8 input is a located error at the first bad byte.
pub(crate) fn read_program(path: &str) -> anyhow::Result<(String, String)> {
    let (name, bytes) = if path == "-" {
        let mut buf = Vec::new();
        std::io::stdin()
            .read_to_end(&mut buf)
            .context("reading the program from standard input")?;
        ("<stdin>".to_string(), buf)
    } else {
        let bytes = std::fs::read(path).with_context(|| format!("reading {path}"))?;
        (path.to_string(), bytes)
    };
    match String::from_utf8(bytes) {
        Ok(text) => Ok((name, text)),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let lossy = String::from_utf8_lossy(e.as_bytes()).into_owned();
            let prefix = String::from_utf8_lossy(&e.as_bytes()[..at]).len();
            Err(Diagnostic::at_offset(
                &name,
                &lossy,
                prefix,
                1,
                "the program is not UTF-8 text",
                "invalid byte here",
            )
            .into())
        }
    }
}

#[derive(Debug, Serialize)]
struct Summary<'a> {
    file: &'a str,
    kind: nanofeed::program::ProgramKind,
    unit: &'static str,
    blocks: usize,
    segments: usize,
    segments_by_kind: ByKind,
    length: f64,
    parameter_length: f64,
    bounding_box: BoundingBox,
    rest_points: Vec<RestJson>,
    warnings: Vec<WarningJson>,
    max_deviation: f64,
    deviations: &'a [nanofeed::path::BlockDeviation],
    outputs: Vec<OutputJson>,
}

/// A tool event, flat: `{u, line, kind, on | level, dynamic | index, on | index, value}`.
#[derive(Debug, Serialize)]
struct OutputJson {
    u: f64,
    line: usize,
    #[serde(flatten)]
    change: nanofeed::path::OutputChange,
}

#[derive(Debug, Default, Serialize)]
struct ByKind {
    rapid: usize,
    linear: usize,
    arc: usize,
    bezier: usize,
    spline: usize,
}

#[derive(Debug, Serialize)]
struct BoundingBox {
    min: [f64; 3],
    max: [f64; 3],
}

/// A rest point, flat: `{u, line, kind, angle_deg | seconds}`.
#[derive(Debug, Serialize)]
struct RestJson {
    u: f64,
    line: usize,
    #[serde(flatten)]
    kind: RestKind,
}

#[derive(Debug, Serialize)]
struct WarningJson {
    line: usize,
    col: usize,
    message: String,
}

fn by_kind(tp: &Toolpath) -> ByKind {
    let mut k = ByKind::default();
    for s in &tp.segments {
        *match s.meta.kind {
            MotionKind::Rapid => &mut k.rapid,
            MotionKind::Linear => &mut k.linear,
            MotionKind::Arc => &mut k.arc,
            MotionKind::Bezier => &mut k.bezier,
            MotionKind::Spline => &mut k.spline,
        } += 1;
    }
    k
}

fn summary<'a>(name: &'a str, p: &'a ParsedProgram) -> Summary<'a> {
    let tp = &p.toolpath;
    let (lo, hi) = tp.bounding_box();
    Summary {
        file: name,
        kind: p.kind,
        unit: tp.unit.symbol(),
        blocks: p.blocks,
        segments: tp.segments.len(),
        segments_by_kind: by_kind(tp),
        length: tp.arc_length(),
        parameter_length: tp.length(),
        bounding_box: BoundingBox {
            min: [lo.x, lo.y, lo.z],
            max: [hi.x, hi.y, hi.z],
        },
        outputs: tp
            .outputs
            .iter()
            .map(|o| OutputJson {
                u: o.u,
                line: o.line,
                change: o.change,
            })
            .collect(),
        rest_points: tp
            .rest_points
            .iter()
            .map(|r| RestJson {
                u: r.u,
                line: r.line,
                kind: r.kind,
            })
            .collect(),
        warnings: p
            .warnings
            .iter()
            .map(|d| WarningJson {
                line: d.location.line,
                col: d.location.col,
                message: d.message.clone(),
            })
            .collect(),
        max_deviation: tp.max_deviation(),
        deviations: &tp.deviations,
    }
}

fn write_text(out: &mut impl Write, s: &Summary) -> std::io::Result<()> {
    let u = s.unit;
    let k = &s.segments_by_kind;
    writeln!(
        out,
        "program: {} ({})",
        s.file,
        match s.kind {
            nanofeed::program::ProgramKind::GCode => "G-code",
            nanofeed::program::ProgramKind::SplinePath => "spline path",
        }
    )?;
    writeln!(out, "blocks: {}", s.blocks)?;
    writeln!(
        out,
        "segments: {} (rapid {}, linear {}, arc pieces {}, bezier {}, spline {})",
        s.segments, k.rapid, k.linear, k.arc, k.bezier, k.spline
    )?;
    writeln!(
        out,
        "length: {:.6} {u} (parameter u: 0 to {:.6})",
        s.length, s.parameter_length
    )?;
    let [a, b] = [s.bounding_box.min, s.bounding_box.max];
    writeln!(
        out,
        "bounding box: x [{:.6}, {:.6}]  y [{:.6}, {:.6}]  z [{:.6}, {:.6}] {u}",
        a[0], b[0], a[1], b[1], a[2], b[2]
    )?;
    if !s.deviations.is_empty() {
        writeln!(
            out,
            "deviation from the programmed path: {:.6} {u} at most ({} blends)",
            s.max_deviation,
            s.deviations.len()
        )?;
    }
    writeln!(out, "rest points: {}", s.rest_points.len())?;
    for r in s.rest_points.iter().take(TEXT_REST_POINTS) {
        writeln!(
            out,
            "  u = {:.6} {u}  line {}  {}",
            r.u,
            r.line,
            r.kind.describe()
        )?;
    }
    if s.rest_points.len() > TEXT_REST_POINTS {
        writeln!(
            out,
            "  … {} more (--json lists all)",
            s.rest_points.len() - TEXT_REST_POINTS
        )?;
    }
    writeln!(out, "warnings: {}", s.warnings.len())
}

pub(crate) fn run(args: Args) -> anyhow::Result<Outcome> {
    let options = ParseOptions {
        stage_unit: args.stage_unit.into(),
        program_in_stage_units: args.program_in_stage_units,
        arc_tolerance: args.arc_tolerance,
        blend_tolerance: args.blend_tolerance,
        exact: args.exact,
        tool_table: super::plan::load_tool_table(&args.tools)?,
        ..ParseOptions::default()
    };
    let (name, text) = read_program(&args.program)?;
    let parsed = parse_program(&name, &text, &options)?;
    for w in &parsed.warnings {
        eprintln!("{}", w.render(Severity::Warning));
    }
    let s = summary(&name, &parsed);
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &s)?;
        writeln!(out)?;
    } else {
        write_text(&mut out, &s)?;
    }
    out.flush()?;
    Ok(Outcome::Ok)
}
