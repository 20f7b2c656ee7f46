//! The `plan` and `check` commands end to end: pipelines and exit codes, atomic output under
//! failures and SIGINT, bounded memory when streaming, a closed pipe, and every program in
//! programs/ round-tripping plan → check.
//!
//! These need the program parsers; in a build without them (the parsers' "not implemented"
//! stubs) each test says so and returns.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");

/// The line of the paper, 10..90 µm diagonal, F = 100 µm/s.
const LINE: &str = "G21 G90\nG0 X0.010 Y0.010\nG1 X0.090 Y0.090 F6\nM2\n";

fn run(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(BIN)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    input.write_all(stdin.unwrap_or("").as_bytes()).unwrap();
    drop(input);
    child.wait_with_output().unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

use crate::util::{entries, s};

#[test]
fn plan_stdin_to_stdout_piped_into_check() {
    let mut plan = Command::new(BIN)
        .args(["plan", "-", "-o", "-", "--quiet"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    plan.stdin
        .take()
        .unwrap()
        .write_all(LINE.as_bytes())
        .unwrap();
    let check = Command::new(BIN)
        .args(["check", "-"])
        .stdin(Stdio::from(plan.stdout.take().unwrap()))
        .output()
        .unwrap();
    assert!(plan.wait().unwrap().success());
    let table = String::from_utf8_lossy(&check.stdout);
    assert_eq!(check.status.code(), Some(0), "{table}");
    assert!(table.contains("all limits hold"), "{table}");
}

#[test]
fn exit_codes_limit_exceeded_and_malformed() {
    let dir = tempfile::tempdir().unwrap();
    let program = write(dir.path(), "line.ngc", LINE);
    let out = dir.path().join("line.bin");
    let r = run(
        &[
            "plan",
            s(&program),
            "-o",
            s(&out),
            "--format",
            "bin",
            "--quiet",
        ],
        None,
    );
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    // A stage with half the default acceleration limit: the plan exceeds it.
    let slow = write(
        dir.path(),
        "slow.toml",
        "units = \"um\"\nsample_rate_hz = 20000\n[axes.x]\ntravel = [0.0, 100.0]\nvelocity = 3000.0\n\
         acceleration = 1.0e5\n[axes.y]\ntravel = [0.0, 100.0]\nvelocity = 3000.0\nacceleration = 1.0e5\n",
    );
    let r = run(&["check", s(&out), "--stage", s(&slow), "--json"], None);
    assert_eq!(r.status.code(), Some(1));
    let json: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(json["ok"], false);
    let r = run(&["check", s(&out)], None);
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stdout)
    );
    let bad = write(dir.path(), "bad.csv", "t,x,y,z\n0,1,1,0\n0.00005,1,1;0\n");
    let r = run(&["check", s(&bad)], None);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("bad.csv:3:"), "{err}");
}

#[test]
fn failed_writes_leave_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let program = write(dir.path(), "line.ngc", LINE);
    // Missing directory.
    let missing = dir.path().join("missing/out.csv");
    let r = run(&["plan", s(&program), "-o", s(&missing), "--quiet"], None);
    assert_eq!(r.status.code(), Some(2));
    assert!(!missing.exists());
    // A planning error (the program leaves the travel) keeps an existing target as it was.
    let target = write(dir.path(), "out.csv", "old contents\n");
    let outside = write(dir.path(), "far.ngc", "G21\nG1 X1.5 F60\n");
    let r = run(&["plan", s(&outside), "-o", s(&target), "--quiet"], None);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("travel"));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "old contents\n");
    // An unknown column is refused before anything is written.
    let r = run(
        &["plan", s(&program), "-o", s(&target), "--columns", "vq"],
        None,
    );
    assert_eq!(r.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "old contents\n");
    assert_eq!(entries(dir.path()), ["far.ngc", "line.ngc", "out.csv"]);
}

/// A short move and then a long dwell: quick to plan, many samples (`seconds` × 20 kHz).
fn dwell_program(seconds: u32) -> String {
    format!("G21 G90\nG1 X0.020 Y0.020 F60\nG4 P{seconds}\nM2\n")
}

#[test]
fn sigint_leaves_neither_target_nor_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let program = write(dir.path(), "dwell.ngc", &dwell_program(3000));
    let target = dir.path().join("out.csv");
    let mut child = Command::new(BIN)
        .args(["plan", s(&program), "-o", s(&target), "--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the temporary file holds some data, then interrupt.
    let started = Instant::now();
    loop {
        let growing = std::fs::read_dir(dir.path()).unwrap().any(|e| {
            let e = e.unwrap();
            e.file_name().to_string_lossy().ends_with(".tmp")
                && e.metadata().unwrap().len() > 1 << 20
        });
        if growing {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before it could be interrupted"
        );
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no temporary file appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
    assert_eq!(entries(dir.path()), ["dwell.ngc"]);
}

/// Peak resident memory of a running process (kB), from /proc; None where there is no /proc.
fn peak_rss_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[test]
fn streaming_ten_million_samples_in_bounded_memory() {
    if peak_rss_kb(std::process::id()).is_none() {
        crate::util::skip("no /proc to measure memory");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let program = write(dir.path(), "dwell.ngc", &dwell_program(500));
    let mut child = Command::new(BIN)
        .args(["plan", s(&program), "-o", "-", "--quiet", "--format", "bin"])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id();
    let mut stdout = child.stdout.take().unwrap();
    let mut buf = vec![0u8; 1 << 16];
    let (mut bytes, mut peak_kb, mut reads) = (0u64, 0u64, 0u64);
    loop {
        let n = stdout.read(&mut buf).unwrap();
        if n == 0 {
            break;
        }
        bytes += n as u64;
        reads += 1;
        if reads % 64 == 0 {
            peak_kb = peak_kb.max(peak_rss_kb(pid).unwrap_or(0));
        }
    }
    assert!(child.wait().unwrap().success());
    let frames = (bytes - 48) / 32;
    assert!(frames >= 10_000_000, "{frames} frames");
    // The whole output is 320 MB; the process must stay far below that.
    assert!(peak_kb > 0 && peak_kb < 64 * 1024, "peak RSS {peak_kb} kB");
}

#[test]
fn closed_pipe_ends_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let program = write(dir.path(), "dwell.ngc", &dwell_program(100));
    let mut child = Command::new(BIN)
        .args(["plan", s(&program), "-o", "-"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut head = [0u8; 4096];
    stdout.read_exact(&mut head).unwrap();
    assert!(head.starts_with(b"t,x,y,z\n"));
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("error"));
}

fn programs() -> Vec<PathBuf> {
    let mut programs: Vec<PathBuf> = std::fs::read_dir("programs")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e != "toml"))
        .collect();
    programs.sort();
    assert!(!programs.is_empty());
    programs
}

/// Plans every program (in parallel) and checks the file; collects the failures.
fn round_trip_all(programs: &[PathBuf], stage: Option<&str>, format: &str) {
    let dir = tempfile::tempdir().unwrap();
    let failures: Vec<String> = std::thread::scope(|scope| {
        let handles: Vec<_> = programs
            .iter()
            .map(|p| scope.spawn(|| round_trip(p, dir.path(), stage, format)))
            .collect();
        handles
            .into_iter()
            .filter_map(|h| h.join().unwrap().err())
            .collect()
    });
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn every_program_round_trips_plan_then_check_on_the_builtin_stage() {
    round_trip_all(&programs(), None, "csv");
}

#[test]
fn every_program_round_trips_plan_then_check_on_the_va_stage_in_binary() {
    round_trip_all(&programs(), Some("programs/stage-va.toml"), "bin");
}

fn round_trip(program: &Path, dir: &Path, stage: Option<&str>, format: &str) -> Result<(), String> {
    let name = program.file_name().unwrap().to_string_lossy().into_owned();
    let out = dir.join(format!("{name}.{format}"));
    let report = dir.join(format!("{name}.json"));
    let mut common: Vec<&str> = Vec::new();
    if let Some(stage) = stage {
        common.extend(["--stage", stage]);
    }
    let plan = |extra: &[&str]| {
        let mut args = vec![
            "plan",
            s(program),
            "-o",
            s(&out),
            "--quiet",
            "--format",
            format,
            "--report",
            s(&report),
        ];
        args.extend(&common);
        args.extend(extra);
        run(&args, None)
    };
    let mut fit: &[&str] = &[];
    let mut r = plan(fit);
    if r.status.code() == Some(2) && String::from_utf8_lossy(&r.stderr).contains("travel") {
        fit = &["--fit"];
        r = plan(fit);
    }
    if !r.status.success() {
        return Err(format!(
            "{name}: plan failed:\n{}",
            String::from_utf8_lossy(&r.stderr)
        ));
    }
    let mut args = vec!["check", s(&out), "--program", s(program), "--json"];
    args.extend(&common);
    args.extend(fit);
    let c = run(&args, None);
    let json: serde_json::Value = serde_json::from_slice(&c.stdout).map_err(|e| {
        format!(
            "{name}: check output: {e}\n{}",
            String::from_utf8_lossy(&c.stderr)
        )
    })?;
    let deviation = json["max_path_deviation"].as_f64().unwrap_or(f64::INFINITY);
    // Samples lie on the planned toolpath, which leaves the programmed path only by its
    // blends and smoothed runs, whose deviation the report states (measured at planning on
    // 24–48 points per piece: the maximum between samples of a smooth distance exceeds the
    // sampled one by well under 1 %).
    let planned: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).map_err(|e| e.to_string())?)
            .map_err(|e| e.to_string())?;
    let claimed = planned["max_path_deviation"].as_f64().unwrap_or(0.0);
    if c.status.code() != Some(0) || deviation > claimed * 1.01 + 1e-9 {
        return Err(format!(
            "{name}: check failed (deviation {deviation}):\n{json:#}"
        ));
    }
    Ok(())
}

/// Plans `programs/lissajous.txt` on `stage-va` with `--knots knots --tolerance 1e-3` and
/// `extra`, asserts that planning and `check` of the file succeed, and returns the report.
fn plan_lissajous_va(dir: &Path, knots: &str, extra: &[&str]) -> serde_json::Value {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (program, stage) = (
        root.join("programs/lissajous.txt"),
        root.join("programs/stage-va.toml"),
    );
    let (report, out_file) = (dir.join("r.json"), dir.join("o.bin"));
    let mut args = vec![
        "plan",
        s(&program),
        "--stage",
        s(&stage),
        "--knots",
        knots,
        "--tolerance",
        "1e-3",
        "--format",
        "bin",
        "-q",
        "-o",
        s(&out_file),
        "--report",
        s(&report),
    ];
    args.extend_from_slice(extra);
    let out = run(&args, None);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let check = run(&["check", s(&out_file), "--stage", s(&stage)], None);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );
    serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap()
}

/// `--all-levels` reaches the planner: on a velocity/acceleration stage a section asked for
/// 8,000 spans at tolerance 10⁻³ stops refining on a coarser level by default (fewer knots in
/// the report), and with the flag ends on all of them; both pass `check`.
#[test]
fn all_levels_reaches_the_planner() {
    let dir = tempfile::tempdir().unwrap();
    let knots = |extra: &[&str]| {
        plan_lissajous_va(dir.path(), "8000", extra)["knots"]
            .as_u64()
            .unwrap()
    };
    // controls = spans + 5 on the one section
    assert_eq!(knots(&["--all-levels"]), 8005);
    let stopped = knots(&[]);
    assert!(stopped < 8005, "{stopped} knots");
}

/// The coarse-plan options reach the planner: without window moves a 256-knot plan takes
/// fewer scans (still verified by `check`), a 4,000-interval reference gives an `optimal_s`
/// within 10⁻⁵ of the default 40,000 intervals' but not the same, and fewer than 256
/// intervals are refused with the option named.
#[test]
fn coarse_plan_options_reach_the_planner() {
    let dir = tempfile::tempdir().unwrap();
    let program = Path::new(env!("CARGO_MANIFEST_DIR")).join("programs/lissajous.txt");
    let plan = |extra: &[&str]| {
        let r = plan_lissajous_va(dir.path(), "256", extra);
        (
            r["scans"].as_array().unwrap().len(),
            r["optimal_s"].as_f64().unwrap(),
        )
    };
    let (scans, optimal_s) = plan(&[]);
    let (scans_without, _) = plan(&["--no-window-moves"]);
    assert!(scans_without < scans, "{scans_without} vs {scans}");
    let (_, coarse_s) = plan(&["--reference-intervals", "4000"]);
    let rel = (coarse_s / optimal_s - 1.0).abs();
    assert!(rel > 0.0 && rel < 1e-5, "{coarse_s} vs {optimal_s}");
    let out = run(
        &[
            "plan",
            s(&program),
            "--reference-intervals",
            "100",
            "-o",
            "-",
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("reference_intervals") && err.contains("at least 256"),
        "{err}"
    );
}
