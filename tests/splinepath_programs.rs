//! The spline-path example programs: the CSV and point-list airfoils agree, the airfoil is the
//! NACA 2412 formula, every program stays on a 100 µm stage, and `naca2412_g5.ngc` holds the
//! spline's exact Bézier pieces as G5 blocks.
//!
//! `NANOFEED_WRITE_G5=1 cargo test --test splinepath_programs` rewrites `naca2412_g5.ngc`.

use approx::assert_relative_eq;
use nalgebra::Vector3;
use nanofeed::path::CORNER_ANGLE_RAD;
use nanofeed::path::MotionKind;
use nanofeed::path::Toolpath;
use nanofeed::path::spline::{CubicSpline, EndCondition, Parametrisation};
use nanofeed::program::splinepath::parse;
use nanofeed::program::{ParseOptions, ParsedProgram, ProgramKind, detect_kind, parse_program};
use std::path::Path;

const PROGRAMS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/programs");
const SPLINE_PROGRAMS: [&str; 5] = [
    "naca2412.txt",
    "naca2412.csv",
    "spiral.txt",
    "lissajous.txt",
    "sine_mm.txt",
];
/// Everything stays inside [2, 98] µm on both axes (travel [0, 100]).
const STAGE_MARGIN_UM: [f64; 2] = [2.0, 98.0];
/// G5 words are written with this many decimals of a millimetre (1e-9 µm).
const G5_DECIMALS: usize = 12;

fn load(name: &str) -> (String, ParsedProgram) {
    let path = Path::new(PROGRAMS).join(name);
    let src = std::fs::read_to_string(&path).unwrap();
    let parsed = parse(name, &src, &ParseOptions::default())
        .unwrap_or_else(|e| panic!("{}", e.render(nanofeed::diag::Severity::Error)));
    (src, parsed)
}

#[test]
fn csv_and_point_list_airfoils_are_the_same_toolpath() {
    let (_, txt) = load("naca2412.txt");
    let (_, csv) = load("naca2412.csv");
    let (a, b) = (&txt.toolpath, &csv.toolpath);
    assert_eq!(a.segments.len(), 80);
    assert_eq!(b.segments.len(), a.segments.len());
    assert_relative_eq!(a.length(), b.length(), max_relative = 1e-9);
    for k in 0..=1000 {
        let u = a.length() * k as f64 / 1000.0;
        assert_relative_eq!(a.position(u), b.position(u), epsilon = 1e-9);
    }
    let kinds = |t: &Toolpath| t.rest_points.iter().map(|r| r.u).collect::<Vec<_>>();
    assert_eq!(kinds(a), kinds(b));
}

/// NACA 4-digit airfoil (closed trailing edge), the independent check of the point list.
fn naca2412(x: f64) -> (Vector3<f64>, Vector3<f64>) {
    let (m, p, t) = (0.02, 0.4, 0.12);
    let yt = 5.0
        * t
        * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x.powi(2) + 0.2843 * x.powi(3)
            - 0.1036 * x.powi(4));
    let (yc, slope) = if x < p {
        (
            m / (p * p) * (2.0 * p * x - x * x),
            2.0 * m / (p * p) * (p - x),
        )
    } else {
        let q = (1.0 - p) * (1.0 - p);
        (
            m / q * (1.0 - 2.0 * p + 2.0 * p * x - x * x),
            2.0 * m / q * (p - x),
        )
    };
    let th = slope.atan();
    let place = |a: f64, b: f64| Vector3::new(5.0 + 90.0 * a, 50.0 + 90.0 * b, 0.0);
    (
        place(x - yt * th.sin(), yc + yt * th.cos()),
        place(x + yt * th.sin(), yc - yt * th.cos()),
    )
}

#[test]
fn airfoil_points_are_the_naca_2412_formula() {
    let (_, txt) = load("naca2412.txt");
    let n = 40;
    let x = |k: usize| (1.0 - (std::f64::consts::PI * k as f64 / n as f64).cos()) / 2.0;
    let mut want: Vec<Vector3<f64>> = (0..=n).rev().map(|k| naca2412(x(k)).0).collect();
    want.extend((1..n).map(|k| naca2412(x(k)).1));
    for (seg, w) in txt.toolpath.segments.iter().zip(&want) {
        assert_relative_eq!(seg.curve.start(), *w, epsilon = 1e-8);
    }
    // Sharp trailing edge: a rest point at the seam (start = end), no corners elsewhere.
    assert_eq!(txt.toolpath.rest_points.len(), 2);
    let tp = &txt.toolpath;
    let start = tp.segments[0].curve.tangent(0.0);
    let last = tp.segments.last().unwrap();
    let end = last.curve.tangent(last.curve.len);
    assert!(start.dot(&end) < 0.9, "the trailing edge is a wedge");
}

/// Every spline-path file in programs/ (by the same detection `nanofeed parse` uses).
fn spline_programs() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(PROGRAMS)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| {
            let src = std::fs::read_to_string(Path::new(PROGRAMS).join(n)).unwrap_or_default();
            detect_kind(n, &src) == ProgramKind::SplinePath
        })
        .collect();
    names.sort();
    names
}

#[test]
fn every_spline_program_is_found_and_parses_through_the_dispatcher() {
    let found = spline_programs();
    for name in SPLINE_PROGRAMS {
        assert!(found.iter().any(|n| n == name), "{name} missing");
    }
    for name in &found {
        let src = std::fs::read_to_string(Path::new(PROGRAMS).join(name)).unwrap();
        let p = parse_program(name, &src, &ParseOptions::default()).unwrap();
        assert_eq!(p.kind, ProgramKind::SplinePath);
        assert!(p.warnings.is_empty(), "{name}: {:?}", p.warnings);
        assert!(
            p.toolpath
                .segments
                .iter()
                .all(|s| s.meta.kind == MotionKind::Spline)
        );
    }
}

#[test]
fn programs_stay_inside_the_stage() {
    for name in spline_programs() {
        let name = name.as_str();
        let (_, p) = load(name);
        let (lo, hi) = p.toolpath.bounding_box();
        for axis in 0..2 {
            assert!(
                lo[axis] >= STAGE_MARGIN_UM[0] && hi[axis] <= STAGE_MARGIN_UM[1],
                "{name}"
            );
        }
        assert_eq!(lo.z, 0.0);
        assert_eq!(hi.z, 0.0);
        println!(
            "{name}: {} points, length {:.6} um, box [{:.4}, {:.4}] x [{:.4}, {:.4}] um, {} rest points",
            p.blocks,
            p.toolpath.length(),
            lo.x,
            hi.x,
            lo.y,
            hi.y,
            p.toolpath.rest_points.len()
        );
    }
}

#[test]
fn periodic_lissajous_has_no_seam() {
    let (_, p) = load("lissajous.txt");
    let tp = &p.toolpath;
    assert_eq!(tp.segments.len(), 144);
    assert_eq!(tp.rest_points.len(), 2, "only Start and End");
    let first = &tp.segments[0];
    let last = tp.segments.last().unwrap();
    assert_relative_eq!(last.curve.end(), first.curve.start(), epsilon = 1e-9);
    let angle = first
        .curve
        .tangent(0.0)
        .dot(&last.curve.tangent(last.curve.len))
        .clamp(-1.0, 1.0)
        .acos();
    assert!(angle < CORNER_ANGLE_RAD, "{angle}");
}

#[test]
fn sine_in_millimetres_is_offset_scaled_and_feed_capped() {
    let (_, p) = load("sine_mm.txt");
    let tp = &p.toolpath;
    assert_relative_eq!(
        tp.segments[0].curve.start(),
        Vector3::new(10.0, 50.0, 0.0),
        epsilon = 1e-9
    );
    assert_relative_eq!(
        tp.segments.last().unwrap().curve.end(),
        Vector3::new(90.0, 50.0, 0.0),
        epsilon = 1e-9
    );
    // x = 0.010 mm → 10 µm: the first quarter period peaks at (20, 75) µm (a data point).
    assert_relative_eq!(
        tp.segments[5].curve.start(),
        Vector3::new(20.0, 75.0, 0.0),
        epsilon = 1e-9
    );
    assert!(tp.segments.iter().all(|s| s.meta.feed_cap == 50.0));
    // Read in stage units instead: the raw millimetre numbers, no feed conversion.
    let src = std::fs::read_to_string(Path::new(PROGRAMS).join("sine_mm.txt")).unwrap();
    let raw = ParseOptions {
        program_in_stage_units: true,
        ..ParseOptions::default()
    };
    let q = parse("sine_mm.txt", &src, &raw).unwrap();
    assert_relative_eq!(
        q.toolpath.segments[0].curve.start(),
        Vector3::new(0.010, 0.050, 0.0),
        epsilon = 1e-15
    );
}

/// The airfoil spline's Bézier pieces (µm), from the point list's own settings.
fn airfoil_beziers() -> Vec<[Vector3<f64>; 4]> {
    let (_, txt) = load("naca2412.txt");
    let mut pts: Vec<Vector3<f64>> = txt
        .toolpath
        .segments
        .iter()
        .map(|s| s.curve.start())
        .collect();
    pts.push(pts[0]);
    let s = CubicSpline::interpolate(&pts, Parametrisation::ChordLength, EndCondition::NotAKnot)
        .unwrap();
    (0..s.pieces()).map(|i| s.bezier(i)).collect()
}

fn mm(v: f64) -> String {
    let s = format!("{:.*}", G5_DECIMALS, v / 1000.0);
    if s.starts_with("-") && s.trim_start_matches(['-', '0', '.']).is_empty() {
        s[1..].to_string()
    } else {
        s
    }
}

fn g5_program(beziers: &[[Vector3<f64>; 4]]) -> String {
    let mut out = String::from(
        "; naca2412_g5.ngc: the NACA 2412 airfoil of naca2412.txt as G5 cubic Bezier blocks:\n\
         ; the 80 pieces of its C2 spline - chord-length knots, closed, not-a-knot ends - with\n\
         ; chord 90 um, leading edge X5 Y50 um, trailing edge X95 Y50 um. LinuxCNC G5: I J =\n\
         ; first control point minus the start point, P Q = second control point minus the end\n\
         ; point. Written by tests/splinepath_programs.rs; 12 decimals of a mm keep the tangent\n\
         ; directions continuous to well under 1e-6 rad. F6 = 6 mm/min = 100 um/s.\n\
         G21 G90 G17 G94 G61\n",
    );
    let b0 = beziers[0][0];
    out.push_str(&format!("G0 X{} Y{}\n", mm(b0.x), mm(b0.y)));
    for (i, b) in beziers.iter().enumerate() {
        let (ij, pq) = (b[1] - b[0], b[2] - b[3]);
        out.push_str(&format!(
            "G5 I{} J{} P{} Q{} X{} Y{}{}\n",
            mm(ij.x),
            mm(ij.y),
            mm(pq.x),
            mm(pq.y),
            mm(b[3].x),
            mm(b[3].y),
            if i == 0 { " F6" } else { "" }
        ));
    }
    out.push_str("M2\n");
    out
}

/// Bézier control points (µm) read back from the G5 text (only the words this file uses).
fn read_g5(text: &str) -> Vec<[Vector3<f64>; 4]> {
    let mut at = Vector3::zeros();
    let mut out = Vec::new();
    for line in text.lines().filter(|l| l.starts_with('G')) {
        let line = line.split(';').next().unwrap_or_default();
        let word = |c: char| {
            line.split_whitespace()
                .find(|w| w.starts_with(c))
                .map(|w| w[1..].parse::<f64>().unwrap() * 1000.0)
        };
        if line.starts_with("G0 ") {
            at = Vector3::new(word('X').unwrap(), word('Y').unwrap(), 0.0);
        } else if line.starts_with("G5 ") {
            let end = Vector3::new(word('X').unwrap(), word('Y').unwrap(), 0.0);
            let c1 = at + Vector3::new(word('I').unwrap(), word('J').unwrap(), 0.0);
            let c2 = end + Vector3::new(word('P').unwrap(), word('Q').unwrap(), 0.0);
            out.push([at, c1, c2, end]);
            at = end;
        }
    }
    out
}

#[test]
fn g5_airfoil_is_the_spline() {
    let beziers = airfoil_beziers();
    let want = g5_program(&beziers);
    let path = Path::new(PROGRAMS).join("naca2412_g5.ngc");
    if std::env::var_os("NANOFEED_WRITE_G5").is_some() {
        std::fs::write(&path, &want).unwrap();
    }
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text, want, "regenerate with NANOFEED_WRITE_G5=1");
    let read = read_g5(&text);
    assert_eq!(read.len(), 80);
    for (got, b) in read.iter().zip(&beziers) {
        for k in 0..4 {
            assert_relative_eq!(got[k], b[k], epsilon = 1e-8);
        }
    }
    // Rounding must not create corners: tangent directions continue across every joint.
    for w in read.windows(2) {
        let t0 = (w[0][3] - w[0][2]).normalize();
        let t1 = (w[1][1] - w[1][0]).normalize();
        let angle = t0.dot(&t1).clamp(-1.0, 1.0).acos();
        assert!(angle < CORNER_ANGLE_RAD / 10.0, "{angle}");
    }
}

/// The examples in grammars/splinepath.ebnf (between `---- example: NAME ----` and
/// `---- end ----`) parse.
#[test]
fn grammar_examples_parse() {
    let grammar = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/grammars/splinepath.ebnf"
    ))
    .unwrap();
    let mut examples: Vec<(String, String)> = Vec::new();
    let mut current: Option<(String, String)> = None;
    for line in grammar.lines() {
        if let Some(name) = line
            .trim()
            .strip_prefix("---- example:")
            .and_then(|r| r.strip_suffix("----"))
        {
            current = Some((name.trim().to_string(), String::new()));
        } else if line.trim() == "---- end ----" {
            examples.extend(current.take());
        } else if let Some((_, body)) = current.as_mut() {
            body.push_str(line);
            body.push('\n');
        }
    }
    assert_eq!(examples.len(), 4);
    for (name, body) in &examples {
        let p = parse(name, body, &ParseOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {}", e.render(nanofeed::diag::Severity::Error)));
        assert!(p.toolpath.length() > 0.0, "{name}");
        assert!(p.warnings.is_empty(), "{name}");
    }
}
