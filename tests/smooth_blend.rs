//! Corner blending (G64 P): the blended toolpath stays within P of the programmed path
//! (measured independently of the blend's own bookkeeping, by the checker's nearest-point
//! search against the program parsed with `exact`), is C4 through every blend, keeps the
//! rests LinuxCNC keeps (G61, G61.1, dwells, pauses, ends), and what `plan` emits passes
//! `check --program` against the programmed square.

use nalgebra::Vector3;
use nanofeed::check::deviation::PathDistance;
use nanofeed::path::{RestKind, Toolpath};
use nanofeed::program::{ParseOptions, parse_program};
use proptest::prelude::*;
use std::process::Command;

fn parse(src: &str, exact: bool) -> Toolpath {
    let opts = ParseOptions {
        program_in_stage_units: true,
        exact,
        ..ParseOptions::default()
    };
    parse_program("p.ngc", src, &opts)
        .unwrap_or_else(|d| panic!("{d}\n{src}"))
        .toolpath
}

/// Largest distance of `samples_per_piece` points per piece of `tp` from `programmed`.
fn distance_from(tp: &Toolpath, programmed: &Toolpath, samples_per_piece: usize) -> f64 {
    let mut d = PathDistance::new(programmed);
    let mut worst: f64 = 0.0;
    for seg in &tp.segments {
        for i in 0..=samples_per_piece {
            let q = seg
                .curve
                .position(seg.curve.len * i as f64 / samples_per_piece as f64);
            worst = worst.max(d.distance(q));
        }
    }
    worst
}

fn worst_joint_jump(tp: &Toolpath, order: usize) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 1..tp.segments.len() {
        let u = tp.segments[i].u_start;
        if tp.rest_points.iter().any(|r| (r.u - u).abs() < 1e-9) {
            continue;
        }
        let (l, r) = (tp.sample_in(i - 1, u).d, tp.sample_in(i, u).d);
        // Scale: the larger side, or the size inside the two pieces (a tiny blend's
        // derivatives are large, and its end values carry their rounding).
        let inside = |j: usize| {
            let s = &tp.segments[j];
            tp.sample_in(j, s.u_start + 0.5 * s.curve.len).d
        };
        let (ml, mr) = (inside(i - 1), inside(i));
        for k in 1..=order {
            let scale = l[k]
                .norm()
                .max(r[k].norm())
                .max(ml[k].norm())
                .max(mr[k].norm())
                .max(1.0);
            worst = worst.max((l[k] - r[k]).norm() / scale);
        }
    }
    worst
}

const SQUARE: &str = "G0 X20 Y20\nG1 X80 F210\nG1 Y80\nG1 X20\nG1 Y20\n";

#[test]
fn the_square_keeps_its_corners_within_p_and_stops_nowhere() {
    for p in [0.01, 0.1, 1.0] {
        let src = format!("G64 P{p}\n{SQUARE}");
        let tp = parse(&src, false);
        assert_eq!(tp.rest_points.len(), 2, "only start and end rest (P = {p})");
        let mut d = PathDistance::new(&tp);
        for corner in [[80.0, 20.0], [80.0, 80.0], [20.0, 80.0]] {
            let c = Vector3::new(corner[0], corner[1], 0.0);
            let dist = d.distance(c);
            assert!(dist <= p, "corner {corner:?}: {dist} > {p}");
            assert!(dist > 0.5 * p, "the blend uses its tolerance: {dist}");
        }
        let exact = parse(&src, true);
        let dev = distance_from(&tp, &exact, 400);
        assert!(dev <= p, "{dev} > {p}");
        assert!(tp.max_deviation() <= p && tp.max_deviation() >= 0.9 * dev);
        assert!(worst_joint_jump(&tp, 4) < 1e-6, "C4 through the blends");
    }
}

#[test]
fn tangent_joints_with_a_curvature_jump_are_blended_too() {
    // Line → arc → line (tangent, curvature 0 → 1/10 → 0) and a chain of G5 Béziers.
    let src = "G64 P0.01\nG0 X10 Y10\nG1 X30 F60\nG3 X30 Y30 J10\nG1 X10\n\
               G5 X0 Y20 I-5 J0 P0 Q5\nG5 X10 Y10 P-5 Q0\n";
    let tp = parse(src, false);
    let exact = parse(src, true);
    assert!(tp.deviations.len() >= 4, "{:?}", tp.deviations);
    assert!(worst_joint_jump(&tp, 4) < 1e-6);
    assert!(distance_from(&tp, &exact, 200) <= 0.01);
    // Without blending the curvature jumps at the line → arc joint.
    assert!(worst_joint_jump(&exact, 2) > 1e-3);
}

#[test]
fn exact_modes_dwells_and_pauses_stay_rests() {
    let corners = |src: &str| {
        parse(src, false)
            .rest_points
            .iter()
            .filter(|r| !matches!(r.kind, RestKind::Start | RestKind::End))
            .count()
    };
    assert_eq!(
        corners("G61\nG1 X10 F60\nG1 Y10\nG1 X0\n"),
        2,
        "G61: exact path"
    );
    assert_eq!(
        corners("G61.1\nG1 X10 F60\nG1 Y10\n"),
        3,
        "G61.1: stop after each block"
    );
    // Dwell and pause, each with the corner it sits on.
    assert_eq!(
        corners("G1 X10 F60\nG4 P0.1\nG1 Y10\nM0\nG1 X0\n"),
        4,
        "dwell, pause"
    );
    assert_eq!(
        corners("G1 X10 F60\nG1 Y10\nG1 X0\n"),
        0,
        "default: continuous mode"
    );
    assert_eq!(
        corners("G64 P0\nG1 X10 F60\nG1 Y10\n"),
        1,
        "P0: no tolerance, no blend"
    );
    // A reversal stays a stop.
    assert_eq!(corners("G64 P0.1\nG1 X10 F60\nG1 X0\n"), 1);
    let exact = ParseOptions {
        exact: true,
        program_in_stage_units: true,
        ..ParseOptions::default()
    };
    let tp = parse_program("p.ngc", "G1 X10 F60\nG1 Y10\n", &exact)
        .unwrap()
        .toolpath;
    assert_eq!(tp.rest_points.len(), 3, "--exact: every corner stops");
}

proptest! {
    #![proptest_config(crate::util::proptest_config(64))]

    #[test]
    fn random_polylines_stay_within_tolerance(
        pts in proptest::collection::vec((5.0..95.0f64, 5.0..95.0f64), 3..9),
        tol_exp in -3.0..0.0f64,
    ) {
        let tol = 10f64.powf(tol_exp);
        // As written with 6 decimals.
        let round = |v: f64| (v * 1e6).round() / 1e6;
        let pts: Vec<(f64, f64)> = pts.iter().map(|&(x, y)| (round(x), round(y))).collect();
        // Q0: blends only (no smoothing of nearly straight runs).
        let mut src = format!("G64 P{tol} Q0\nG0 X{:.6} Y{:.6}\n", pts[0].0, pts[0].1);
        for (x, y) in &pts[1..] {
            src += &format!("G1 X{x:.6} Y{y:.6} F120\n");
        }
        let tp = parse(&src, false);
        let exact = parse(&src, true);
        let dev = distance_from(&tp, &exact, 200);
        prop_assert!(dev <= tol * (1.0 + 1e-9), "measured {} > {}\n{}", dev, tol, src);
        prop_assert!(tp.max_deviation() <= tol);
        prop_assert!(worst_joint_jump(&tp, 4) < 1e-6, "{}", src);
        // No blend takes more than half of a programmed move: every move keeps its middle.
        for w in pts.windows(2).filter(|w| (w[0].0 - w[1].0).hypot(w[0].1 - w[1].1) > 1e-3) {
            let mid = Vector3::new(0.5 * (w[0].0 + w[1].0), 0.5 * (w[0].1 + w[1].1), 0.0);
            prop_assert!(PathDistance::new(&tp).distance(mid) < 1e-9, "{}", src);
        }
    }
}

#[test]
fn the_planned_square_passes_check_against_the_programmed_square() {
    let dir = std::env::temp_dir().join(format!("nanofeed-blend-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let prog = dir.join("sq.ngc");
    std::fs::write(
        &prog,
        "G21 G90 G64 P0.0001\nG0 X0.02 Y0.02\nG1 X0.08 F210\nG1 Y0.08\nG1 X0.02\nG1 Y0.02\n",
    )
    .unwrap();
    let out = dir.join("sq.bin");
    let bin = env!("CARGO_BIN_EXE_nanofeed");
    let status = Command::new(bin)
        .args([
            "plan",
            prog.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--format",
            "bin",
            "--quiet",
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let check = Command::new(bin)
        .args([
            "check",
            out.to_str().unwrap(),
            "--program",
            prog.to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap();
    assert_eq!(
        check.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );
    let v: serde_json::Value = serde_json::from_slice(&check.stdout).unwrap();
    let dev = v["max_path_deviation"].as_f64().unwrap();
    // Against the programmed square (not the blended path): the blends' 0.1 µm shows.
    assert!(dev <= 0.1 && dev > 0.05, "{dev}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A smooth closed curve (an ellipse with a ripple) sampled by `n` G1 moves, G64 P Q = `tol`.
fn dense_curve(n: usize, tol: f64, ripple: f64) -> String {
    let p = |k: usize| {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        let r = 1.0 + ripple * (3.0 * a).cos();
        (50.0 + 35.0 * r * a.cos(), 50.0 + 25.0 * r * a.sin())
    };
    let (x0, y0) = p(0);
    let mut src = format!("G61\nG0 X{x0:.6} Y{y0:.6}\nG64 P{tol} Q{tol}\n");
    for k in 1..=n {
        let (x, y) = p(k % n);
        src += &format!("G1 X{x:.6} Y{y:.6} F210\n");
    }
    src
}

proptest! {
    #![proptest_config(crate::util::proptest_config(24))]

    #[test]
    fn smoothed_g1_runs_stay_within_q_and_are_c4(
        n in 60usize..240,
        tol_exp in -2.0..-0.5f64,
        ripple in 0.0..0.15f64,
    ) {
        let tol = 10f64.powf(tol_exp);
        let src = dense_curve(n, tol, ripple);
        let tp = parse(&src, false);
        let exact = parse(&src, true);
        let dev = distance_from(&tp, &exact, 60);
        prop_assert!(dev <= tol * (1.0 + 1e-9), "measured {} > {}", dev, tol);
        prop_assert!(tp.max_deviation() <= tol);
        prop_assert!(worst_joint_jump(&tp, 4) < 1e-6);
        // Every move's corner became smooth motion: start, the G0's stop, end.
        prop_assert_eq!(tp.rest_points.len(), 3);
    }
}

#[test]
fn real_corners_inside_a_run_are_kept_and_blended_by_p() {
    // Dense moves along y = 10 up to x = 50, then a 90° turn, dense moves up: the turn is
    // not smoothed away (the run ends there) but blended within P.
    let mut src = String::from("G61\nG0 X0 Y10\nG64 P0.05 Q0.05\n");
    for k in 1..=25 {
        src += &format!(
            "G1 X{} Y{:.6} F120\n",
            2 * k,
            10.0 + 0.02 * (k as f64 * 0.7).sin()
        );
    }
    let corner_y = 10.0 + 0.02 * (25.0f64 * 0.7).sin();
    for k in 1..=25 {
        src += &format!(
            "G1 X{:.6} Y{:.6}\n",
            50.0 + 0.02 * (k as f64).cos(),
            corner_y + 2.0 * k as f64
        );
    }
    let tp = parse(&src, false);
    let exact = parse(&src, true);
    assert!(distance_from(&tp, &exact, 60) <= 0.05);
    let corner = Vector3::new(50.0, corner_y, 0.0);
    let d = PathDistance::new(&tp).distance(corner);
    assert!(
        d <= 0.05 && d > 0.01,
        "the corner is blended within P, not smoothed away: {d}"
    );
    assert!(
        tp.deviations.len() >= 3,
        "two smoothed runs and the corner blend"
    );
    assert!(worst_joint_jump(&tp, 4) < 1e-6);
}

/// `--fit` of a millimetre program: the default blend tolerance (100 nm) holds in the stage's
/// coordinates, after scaling — not 100 nm of the program shrunk by the fit factor (here
/// 0.0018: 0.18 nm blends, slower than stopping).
#[test]
fn the_default_tolerance_applies_after_fit() {
    use nanofeed::pipeline::{JobOptions, Scaling, program_toolpath};
    let src = "G21 G90 G64\nG1 X50 Y0 F6000\nG1 X50 Y50\nG1 X0 Y50\nG1 X0 Y0\nM2\n";
    let stage = nanofeed::stage::Stage::builtin_default();
    let options = JobOptions {
        scaling: Scaling::Fit(None),
        ..JobOptions::default()
    };
    let (tp, _) = program_toolpath("square_mm.ngc", src, &stage, &options).unwrap();
    let tol_um = nanofeed::program::DEFAULT_BLEND_TOLERANCE_NM * 1e-3;
    let dev = tp.max_deviation();
    assert!(dev <= tol_um * (1.0 + 1e-9), "{dev} µm above the tolerance");
    assert!(
        dev >= 0.1 * tol_um,
        "{dev} µm: the tolerance was shrunk by the fit"
    );
    // Every corner but the start and the end is blended.
    assert_eq!(tp.deviations.len(), 3, "{:?}", tp.deviations);
}
