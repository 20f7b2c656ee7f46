//! `nanofeed simulate` end to end: reports and exit codes, the piezo envelope on the trace,
//! contour against following error, bad input (exit 2, no output file left), and the paper's
//! Fig. 4 effect: on the airfoil, the jerk-limited plan has the lower contour error at the
//! trailing-edge corner.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");
const PERIOD_S: f64 = 5e-5;

fn run(args: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Plans `program` on `stage` (None: built-in) into a binary setpoint file.
fn plan(dir: &Path, program: &str, stage: Option<&str>, name: &str) -> PathBuf {
    let out = dir.join(name);
    let mut args = vec!["plan", program, "--quiet", "--format", "bin", "-o", s(&out)];
    if let Some(st) = stage {
        args.extend(["--stage", st]);
    }
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    out
}

/// A CSV of x(t) (y = 50, z = 0) at the servo period.
fn csv(dir: &Path, name: &str, rows: usize, x: impl Fn(f64) -> f64) -> PathBuf {
    let mut text = String::from("t,x,y,z\n");
    for k in 0..rows {
        let t = k as f64 * PERIOD_S;
        text += &format!("{t},{},50,0\n", x(t));
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn circle_report_trace_and_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let setpoints = plan(dir.path(), "programs/circle_g2.ngc", None, "c.bin");
    let report = dir.path().join("r.json");
    let trace = dir.path().join("t.csv");
    let o = run(&[
        "simulate",
        s(&setpoints),
        "--program",
        "programs/circle_g2.ngc",
        "--report",
        s(&report),
        "--trace",
        s(&trace),
        "--settle-time",
        "0.01",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("contour error (from the program)"),
        "{}",
        stderr(&o)
    );
    let r = json(&report);
    assert_eq!(r["version"], 1);
    assert_eq!(r["contour"]["reference"], "program");
    assert_eq!(r["axes"].as_array().unwrap().len(), 2);
    for a in r["axes"].as_array().unwrap() {
        assert_eq!(a["controller"]["stable"], true);
        assert!(
            a["peak_following_error"]["value"].as_f64().unwrap()
                >= a["rms_following_error"].as_f64().unwrap()
        );
    }
    let peak = r["contour"]["peak"].as_f64().unwrap();
    assert!(peak > 0.0 && peak >= r["contour"]["rms"].as_f64().unwrap());
    // One trace row per setpoint and per settling period (0.01 s = 200 periods).
    let samples = r["samples"].as_u64().unwrap() as usize;
    let text = std::fs::read_to_string(&trace).unwrap();
    assert_eq!(text.lines().count(), 1 + samples + 200);
    // The trace's largest contour error over the setpoints is the report's peak.
    let trace_peak = text
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(1) == Some("0"))
        .map(|l| l.split(',').nth(8).unwrap().parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    assert_eq!(trace_peak, peak);
    // A tighter bound than the peak fails with exit code 1, and the report says so.
    let tight = format!("{}", peak / 2.0);
    let o = run(&[
        "simulate",
        s(&setpoints),
        "--program",
        "programs/circle_g2.ngc",
        "--max-contour-error",
        &tight,
        "--json",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["ok"], false);
}

/// A 10 → 90 µm jump: the demand far exceeds the stack, and every delivered force on the
/// trace lies in the envelope 0 ≤ F ≤ F_b·(1 − x/δ_f) of the built-in stage (1000 N, 120 µm),
/// read at the simulated position (beyond the free stroke the envelope is empty: F = 0).
#[test]
fn force_is_clipped_to_the_piezo_envelope() {
    let dir = tempfile::tempdir().unwrap();
    let jump = csv(dir.path(), "jump.csv", 400, |t| {
        if t < 0.005 { 10.0 } else { 90.0 }
    });
    let trace = dir.path().join("t.csv");
    let o = run(&[
        "simulate",
        s(&jump),
        "--trace",
        s(&trace),
        "--json",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(r["axes"][0]["saturated_samples"].as_u64().unwrap() > 0);
    assert!(
        r["axes"][0]["peak_force_utilisation"]["value"]
            .as_f64()
            .unwrap()
            > 1.0
    );
    let mut at_limit = 0;
    for line in std::fs::read_to_string(&trace).unwrap().lines().skip(1) {
        let f: Vec<f64> = line
            .split(',')
            .map(|v| v.parse().unwrap_or(f64::NAN))
            .collect();
        let (x, fx) = (f[5], f[9]);
        let limit = (1000.0 * (1.0 - x / 120.0)).max(0.0);
        assert!(
            fx >= 0.0 && fx <= limit * (1.0 + 1e-12),
            "x {x}: force {fx} N, limit {limit} N"
        );
        if fx > limit * (1.0 - 1e-9) {
            at_limit += 1;
        }
    }
    assert!(
        at_limit > 0,
        "the jump must drive the stack to its envelope"
    );
}

/// A move along x alone: the setpoint polyline is a line, y stays still (to rounding of the
/// µm ↔ m conversion), so the contour error is nil while the x axis lags.
#[test]
fn lag_along_a_line_is_following_error_not_contour_error() {
    let dir = tempfile::tempdir().unwrap();
    let quintic = |t: f64| {
        let u = (t / 0.02).clamp(0.0, 1.0);
        10.0 + 60.0 * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
    };
    let line = csv(dir.path(), "line.csv", 600, quintic);
    let o = run(&["simulate", s(&line), "--json", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["contour"]["reference"], "setpoints");
    assert!(
        r["axes"][0]["peak_following_error"]["value"]
            .as_f64()
            .unwrap()
            > 1e-2
    );
    let rounding = 1e-12;
    assert!(
        r["axes"][1]["peak_following_error"]["value"]
            .as_f64()
            .unwrap()
            < rounding
    );
    assert!(
        r["contour"]["peak"].as_f64().unwrap() < rounding,
        "{}",
        r["contour"]
    );
}

#[test]
fn bad_input_exits_2_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let good = csv(dir.path(), "good.csv", 50, |_| 20.0);
    let trace = dir.path().join("t.csv");
    let report = dir.path().join("r.json");
    // (file contents or None for `good`, extra args, expected message)
    let bad_row = "t,x,y,z\n0,20,50,0\n0.00005,2O,50,0\n";
    let bad_period = "t,x,y,z\n0,20,50,0\n0.0001,20,50,0\n";
    let huge = "t,x,y,z\n0,20,50,0\n0.00005,1e300,50,0\n";
    let outside = "t,x,y,z\n0,20,50,0\n0.00005,20,50,0\n0.0001,20,-0.5,0\n";
    let cases: [(Option<&str>, &[&str], &str); 7] = [
        (
            Some(bad_row),
            &[],
            "bad.csv:3:9: error: `2O` is not a finite number",
        ),
        // A time error names file:line:col and shows the line.
        (
            Some(bad_period),
            &[],
            "bad.csv:3:1: error: sample 1: t = 0.0001 s, expected 0.00005 s (the stage's servo \
             period is 0.00005 s)\n  |\n3 | 0.0001,20,50,0\n  | ^^^^^^ not on the servo \
             period's grid",
        ),
        // Setpoints outside the travel are refused where they are (1e300 reported `rms inf`).
        (
            Some(huge),
            &[],
            "bad.csv:3:9: error: sample 1: x = 1e300 is outside the stage's travel [0, 100] of \
             axis x",
        ),
        (
            Some(outside),
            &[],
            "bad.csv:4:11: error: sample 2: y = -0.5 is outside the stage's travel [0, 100] of \
             axis y",
        ),
        (
            None,
            &["--settle-time", "1e300"],
            "--settle-time 1e300 s is 2.000e304 servo periods, more than 1e8",
        ),
        (
            None,
            &["--stage", "programs/stage-va.toml"],
            "axis x has no [axes.x.piezo] table",
        ),
        (
            None,
            &["--settle-time", "0"],
            "--settle-time must be a finite number > 0",
        ),
    ];
    for (contents, extra, message) in cases {
        let input = match contents {
            Some(text) => {
                let p = dir.path().join("bad.csv");
                std::fs::write(&p, text).unwrap();
                p
            }
            None => good.clone(),
        };
        let mut args = vec![
            "simulate",
            s(&input),
            "--trace",
            s(&trace),
            "--report",
            s(&report),
        ];
        args.extend(extra);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains(message), "{args:?}: {err}");
        assert!(!trace.exists() && !report.exists(), "{args:?} left a file");
    }
}

/// Peak contour error within 1 µm of the trailing edge (95, 50), from `simulate --json`.
fn corner_error(setpoints: &Path, stage: &str) -> f64 {
    let o = run(&[
        "simulate",
        s(setpoints),
        "--stage",
        stage,
        "--program",
        "programs/naca2412.txt",
        "--near",
        "95,50",
        "--json",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    r["contour"]["near"]["peak"].as_f64().unwrap()
}

/// The paper's Fig. 4: the airfoil planned with velocity/acceleration limits only and with
/// the jerk limit (5·10⁷ µm/s³) as well, both run on the same servo model: the jerk-limited
/// setpoints leave the lower contour error at the trailing-edge corner, by a clear margin.
#[test]
fn jerk_limit_lowers_the_contour_error_at_the_trailing_edge() {
    let dir = tempfile::tempdir().unwrap();
    let program = "programs/naca2412.txt";
    let va = plan(
        dir.path(),
        program,
        Some("programs/stage-va.toml"),
        "va.bin",
    );
    let jerk = plan(
        dir.path(),
        program,
        Some("programs/stage-jerk.toml"),
        "jerk.bin",
    );
    let servo = "programs/stage-servo.toml";
    let (e_va, e_jerk) = (corner_error(&va, servo), corner_error(&jerk, servo));
    eprintln!(
        "trailing edge: v/a {e_va} µm, jerk {e_jerk} µm, ratio {}",
        e_jerk / e_va
    );
    assert!(e_jerk < 0.8 * e_va, "v/a {e_va} µm, jerk {e_jerk} µm");
}

#[cfg(not(feature = "rerun"))]
#[test]
fn without_the_feature_rerun_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let input = csv(dir.path(), "still.csv", 20, |_| 20.0);
    let rrd = dir.path().join("s.rrd");
    let o = run(&["simulate", s(&input), "--rerun", s(&rrd)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("without Rerun support"),
        "{}",
        stderr(&o)
    );
    assert!(!rrd.exists());
}

#[cfg(feature = "rerun")]
#[test]
fn recording_of_a_simulation_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let setpoints = plan(dir.path(), "programs/circle_g2.ngc", None, "c.bin");
    let rrd = dir.path().join("c.rrd");
    let o = run(&[
        "simulate",
        s(&setpoints),
        "--program",
        "programs/circle_g2.ngc",
        "--rerun",
        s(&rrd),
        "--rerun-points",
        "500",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&rrd).unwrap();
    assert_eq!(&bytes[..3], b"RRF", "Rerun's file magic");
}

/// `--near` where no sample passes says so (it reported "peak 0.000000 um at 0.000000 s"),
/// in the summary, the warnings and the JSON (peak null, samples 0, the closest distance).
#[test]
fn near_a_point_no_sample_passes_says_nothing_is_near() {
    let dir = tempfile::tempdir().unwrap();
    let good = csv(dir.path(), "good.csv", 50, |_| 20.0);
    let o = run(&["simulate", s(&good), "--near", "80,50", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains(
            "contour error within 1 um of (80, 50, 0): no sample is near (the closest \
             setpoint or simulated position is 60.000000 um away)"
        ),
        "{err}"
    );
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let near = &r["contour"]["near"];
    assert_eq!(near["samples"], 0);
    assert!(
        near["peak"].is_null() && near["peak_at_s"].is_null(),
        "{near}"
    );
    assert_eq!(near["closest"].as_f64(), Some(60.0));
    assert!(
        r["warnings"][0]
            .as_str()
            .unwrap()
            .contains("no setpoint or simulated position")
    );
    // Near the line: measured, over the periods that pass.
    let o = run(&["simulate", s(&good), "--near", "20,50", "--json", "--quiet"]);
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let near = &r["contour"]["near"];
    assert!(near["samples"].as_u64().unwrap() >= 50, "{near}");
    assert!(near["peak"].as_f64().is_some(), "{near}");
}

/// A binary file's bad sample is named with its index and byte offset; nonzero header
/// padding is refused with its offset.
#[test]
fn binary_errors_name_the_sample_and_the_byte() {
    let dir = tempfile::tempdir().unwrap();
    let good = plan(dir.path(), "programs/circle_g2.ngc", None, "c.bin");
    let bytes = std::fs::read(&good).unwrap();
    let names_len = u32::from_le_bytes(bytes[32..36].try_into().unwrap()) as usize;
    let columns = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let header = (36 + names_len).next_multiple_of(8);
    assert!(header > 36 + names_len, "the test needs a padded header");
    let value_at = |frame: usize, column: usize| header + 8 * (frame * columns + column);
    let cases: [(usize, [u8; 8], String); 3] = [
        (
            36 + names_len,
            [1, 0, 0, 0, 0, 0, 0, 0],
            format!(
                "header: padding byte at offset {} is 0x01, expected 0",
                36 + names_len
            ),
        ),
        (
            value_at(5, 1),
            1e300f64.to_le_bytes(),
            format!(
                "sample 5 (its value at byte offset {}): x = 1e300 is outside the stage's \
                 travel",
                value_at(5, 1)
            ),
        ),
        (
            value_at(7, 0),
            0.5f64.to_le_bytes(),
            format!(
                "sample 7 (its value at byte offset {}): t = 0.5 s",
                value_at(7, 0)
            ),
        ),
    ];
    for (offset, patch, message) in cases {
        let mut bad = bytes.clone();
        let end = (offset + 8).min(bad.len());
        let n = end - offset;
        bad[offset..end].copy_from_slice(&patch[..n]);
        let path = dir.path().join("bad.bin");
        std::fs::write(&path, &bad).unwrap();
        let o = run(&["simulate", s(&path)]);
        assert_eq!(o.status.code(), Some(2), "{message}: {}", stderr(&o));
        assert!(stderr(&o).contains(&message), "{message}: {}", stderr(&o));
    }
}

/// `--program` with a contour budget: the summary states the measured peak and where, and a
/// budget below it exits 1 with EXCEEDED and the peak; one above it exits 0.
#[test]
fn a_contour_budget_fails_above_the_measured_peak() {
    let dir = tempfile::tempdir().unwrap();
    let setpoints = plan(dir.path(), "programs/square_g1.ngc", None, "sq.bin");
    let report = dir.path().join("r.json");
    let o = run(&[
        "simulate",
        s(&setpoints),
        "--program",
        "programs/square_g1.ngc",
        "--report",
        s(&report),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let r = json(&report);
    let peak = r["contour"]["peak"].as_f64().unwrap();
    let at = r["contour"]["peak_at_s"].as_f64().unwrap();
    assert!(peak > 0.0);
    assert!(
        stderr(&o).contains(&format!(
            "contour error (from the program) peak {peak:.6} um at {at:.6} s"
        )),
        "{}",
        stderr(&o)
    );
    for (budget, code, verdict) in [(peak * 0.99, 1, "EXCEEDED"), (peak * 1.01, 0, "ok")] {
        let budget = format!("{budget}");
        let o = run(&[
            "simulate",
            s(&setpoints),
            "--program",
            "programs/square_g1.ngc",
            "--max-contour-error",
            &budget,
        ]);
        assert_eq!(o.status.code(), Some(code), "{budget}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!(
                "max contour error {budget} um: {verdict} (peak {peak:.6} um at {at:.6} s)"
            )),
            "{}",
            stderr(&o)
        );
    }
}
