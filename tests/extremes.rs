//! Extreme inputs: stage values NaN/inf/1e308/0 and absurd servo rates are located errors;
//! 1 kHz … 10 MHz servo rates plan; impossible piezo blocks, a three-element travel and type
//! errors are clear errors; F0, negative F, a dwell of 2·10⁹ rows, `--knots 99999999999`, 50 MB
//! lines and binary garbage end with exit 0 or 2 in bounded time, never a panic.

use nanofeed::stage::Stage;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");
const LINE: &str = "G21 G90\nG0 X0.010 Y0.010\nG1 X0.030 Y0.020 F60\nM2\n";
/// A run that takes longer than this is taken for a hang (the slowest case here, 10 MHz,
/// plans in about 25 s unoptimised).
const HANG_GUARD: Duration = Duration::from_secs(240);

/// Runs nanofeed with a hang guard; the output and whether it panicked.
fn run(args: &[&str]) -> Output {
    let mut child = Command::new(BIN)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > HANG_GUARD {
            child.kill().unwrap();
            panic!("nanofeed {args:?} still running after {HANG_GUARD:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    out
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `programs/stage-va.toml` with one line replaced (`key = value`, matched by its key).
fn va_with(key: &str, value: &str) -> String {
    let text = std::fs::read_to_string("programs/stage-va.toml").unwrap();
    let mut done = false;
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if !done && l.split('=').next().is_some_and(|k| k.trim() == key) {
                done = true;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "no key {key} in stage-va.toml");
    out.join("\n") + "\n"
}

fn stage_error(text: &str) -> (Option<String>, String) {
    let e = Stage::from_toml("s.toml", text).expect_err("accepted");
    (e.key.clone(), e.to_string())
}

#[test]
fn non_finite_zero_and_absurd_limits_are_located_errors() {
    for value in ["nan", "inf", "-inf", "1e308", "0.0", "-1.0", "1e-308"] {
        for key in ["velocity", "acceleration"] {
            let (k, message) = stage_error(&va_with(key, value));
            assert_eq!(
                k.as_deref(),
                Some(format!("axes.x.{key}").as_str()),
                "{value}"
            );
            assert!(message.contains("s.toml:"), "{message}");
        }
    }
    for value in ["1e12", "1e308", "0.5", "nan", "0"] {
        let (k, _) = stage_error(&va_with("sample_rate_hz", value));
        assert_eq!(k.as_deref(), Some("sample_rate_hz"), "{value}");
    }
    let mut with_feed = va_with("sample_rate_hz", "20000");
    with_feed = with_feed.replacen("[axes.x]", "feed = 1e-308\n[axes.x]", 1);
    assert_eq!(stage_error(&with_feed).0.as_deref(), Some("feed"));
}

#[test]
fn servo_rates_from_one_kilohertz_to_ten_megahertz_are_accepted() {
    for rate in ["1000", "2e4", "1e6", "1e7", "1e8"] {
        let text = va_with("sample_rate_hz", rate);
        let stage = Stage::from_toml("s.toml", &text).unwrap();
        assert_eq!(stage.sample_rate_hz, rate.parse::<f64>().unwrap());
    }
}

/// Planned and checked end to end at 1 kHz, 1 MHz (jerk-limited stage) and 10 MHz
/// (velocity/acceleration stage; its jerk-limited twin passes with the jerk reported
/// unverifiable, see `check_matrix`).
#[test]
fn plans_at_one_kilohertz_one_megahertz_and_ten_megahertz_pass_the_check() {
    let dir = tempfile::tempdir().unwrap();
    let program = dir.path().join("line.ngc");
    std::fs::write(&program, LINE).unwrap();
    for (file, rate) in [
        ("stage-jerk", "1000"),
        ("stage-jerk", "1e6"),
        ("stage-va", "1e7"),
    ] {
        let base = std::fs::read_to_string(format!("programs/{file}.toml")).unwrap();
        let text = base.replace(
            "sample_rate_hz = 20000",
            &format!("sample_rate_hz = {rate}"),
        );
        assert_ne!(text, base);
        let stage = dir.path().join("stage.toml");
        std::fs::write(&stage, text).unwrap();
        let out_bin = dir.path().join("o.bin");
        let args = ["plan", s(&program), "--stage", s(&stage), "-o", s(&out_bin)];
        let out = run(&[&args[..], &["--format", "bin", "-q"]].concat());
        assert_eq!(
            out.status.code(),
            Some(0),
            "{file} {rate}: {}",
            stderr(&out)
        );
        let out = run(&["check", s(&out_bin), "--stage", s(&stage)]);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{file} {rate}: {}",
            stderr(&out)
        );
    }
}

#[test]
fn a_three_element_travel_is_an_error_not_cut() {
    let (key, message) = stage_error(&va_with("travel", "[0.0, 100.0, 200.0]"));
    assert_eq!(key.as_deref(), Some("axes.x.travel"));
    assert!(message.contains("got 3 numbers"), "{message}");
}

#[test]
fn type_errors_do_not_leak_internal_struct_names() {
    let base = va_with("units", "\"um\"");
    let cases = [
        base.replacen("[axes.x]", "axes = 5\n[axes.x]", 1),
        "units = \"um\"\nsample_rate_hz = 20000\naxes = 5\n".to_string(),
        "units = \"um\"\nsample_rate_hz = 20000\n[axes]\nx = 3\n".to_string(),
        base.replacen("velocity = ", "piezo = 1\nvelocity = ", 1),
        "5".to_string(),
    ];
    for text in cases {
        let Err(e) = Stage::from_toml("s.toml", &text) else {
            panic!("accepted: {text}");
        };
        let message = e.to_string();
        assert!(!message.contains("Raw"), "{message}");
    }
}

fn piezo_stage(block: &str) -> String {
    format!(
        "units = \"um\"\nsample_rate_hz = 20000\n[axes.x]\ntravel = [0.0, 100.0]\n\
         velocity = 3000.0\nacceleration = 2.0e5\n[axes.x.piezo]\n{block}"
    )
}

#[test]
fn impossible_piezo_blocks_name_the_key_at_fault() {
    let good = "moving_mass_kg = 0.15\nflexure_stiffness_n_per_m = 1.0e6\n\
                blocked_force_n = 1000.0\nfree_stroke_um = 120.0\npreload_n = 20.0\n";
    Stage::from_toml("s.toml", &piezo_stage(good)).unwrap();
    let cases = [
        (
            "preload_n = 20.0",
            "preload_n = 2000.0",
            "axes.x.piezo.preload_n",
        ),
        (
            "free_stroke_um = 120.0",
            "free_stroke_um = 80.0",
            "axes.x.piezo.free_stroke_um",
        ),
        (
            "moving_mass_kg = 0.15",
            "moving_mass_kg = 1e300",
            "axes.x.piezo.moving_mass_kg",
        ),
        (
            "moving_mass_kg = 0.15",
            "moving_mass_kg = nan",
            "axes.x.piezo.moving_mass_kg",
        ),
        (
            "blocked_force_n = 1000.0",
            "blocked_force_n = 0",
            "axes.x.piezo.blocked_force_n",
        ),
    ];
    for (from, to, key) in cases {
        let (k, message) = stage_error(&piezo_stage(&good.replace(from, to)));
        assert_eq!(k.as_deref(), Some(key), "{to}: {message}");
    }
}

fn plan_text(dir: &Path, name: &str, text: &[u8], extra: &[&str]) -> Output {
    let program = dir.join(name);
    std::fs::write(&program, text).unwrap();
    let out = dir.join("o.csv");
    run(&[&["plan", s(&program), "-o", s(&out), "-q"], extra].concat())
}

#[test]
fn zero_and_negative_feeds_are_located_errors() {
    let dir = tempfile::tempdir().unwrap();
    for (f, message) in [("F0", "zero feed"), ("F-5", "negative feed")] {
        let text = format!("G21 G90\nG1 X0.01 {f}\nM2\n");
        let out = plan_text(dir.path(), "f.ngc", text.as_bytes(), &[]);
        assert_eq!(out.status.code(), Some(2));
        assert!(stderr(&out).contains(message) && stderr(&out).contains("f.ngc:2:"));
    }
}

#[test]
fn a_dwell_of_two_billion_rows_is_refused_before_planning() {
    let dir = tempfile::tempdir().unwrap();
    let text = "G21 G90\nG1 X0.01 F60\nG4 P100000\nM2\n";
    let out = plan_text(dir.path(), "g4.ngc", text.as_bytes(), &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("g4.ngc:3:") && stderr(&out).contains("--max-samples"));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    // A lower cap refuses a short plan (here already from its feed bound), before anything is
    // written.
    let out = plan_text(
        dir.path(),
        "l.ngc",
        LINE.as_bytes(),
        &["--max-samples", "10"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("more than --max-samples 10"),
        "{}",
        stderr(&out)
    );
}

/// A 10 µm move at F0.000000001 (mm/min) lasts 6·10⁸ s: refused before planning from its
/// length over its feed (planning it took minutes in the search), naming its line.
#[test]
fn a_crawling_feed_is_refused_before_planning() {
    let dir = tempfile::tempdir().unwrap();
    let text = "G21 G90\nG0 X0.01\nG1 X0.02 F0.000000001\nM2\n";
    let out = plan_text(dir.path(), "f.ngc", text.as_bytes(), &[]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("f.ngc:3:") && err.contains("6.000000e8 s"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn absurd_knot_counts_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for knots in ["99999999999", "0"] {
        let out = plan_text(dir.path(), "l.ngc", LINE.as_bytes(), &["--knots", knots]);
        assert_eq!(out.status.code(), Some(2));
        assert!(stderr(&out).contains("--knots"), "{}", stderr(&out));
    }
    let out = plan_text(
        dir.path(),
        "l.ngc",
        LINE.as_bytes(),
        &["--knot-spacing", "1e-300"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--knot-spacing"), "{}", stderr(&out));
}

#[test]
fn fifty_megabyte_lines_end_in_bounded_time() {
    let dir = tempfile::tempdir().unwrap();
    let big = 50 << 20;
    let mut comment = b"G21 G90\nG1 X0.01 F60 (".to_vec();
    comment.extend(std::iter::repeat_n(b'a', big));
    comment.extend_from_slice(b")\nM2\n");
    let out = plan_text(dir.path(), "c.ngc", &comment, &[]);
    assert!(matches!(out.status.code(), Some(0 | 2)), "{}", stderr(&out));
    let mut points = b"10 10\n".to_vec();
    points.extend(std::iter::repeat_n(b' ', big));
    points.extend_from_slice(b"20 20\n30 10\n");
    let out = plan_text(dir.path(), "p.txt", &points, &[]);
    assert!(matches!(out.status.code(), Some(0 | 2)), "{}", stderr(&out));
}

/// A number of 50 million digits.
#[test]
#[ignore = "release-only measurement (docs/benchmarks.md): 1 CPU-s in a release build, 154 s wall in a debug build on the shared machine"]
fn a_fifty_megabyte_number_ends_in_bounded_time() {
    let dir = tempfile::tempdir().unwrap();
    let mut digits = b"G21 G90\nG1 X0.".to_vec();
    digits.extend(std::iter::repeat_n(b'1', 50 << 20));
    digits.extend_from_slice(b" F60\nM2\n");
    let out = plan_text(dir.path(), "d.ngc", &digits, &[]);
    assert!(matches!(out.status.code(), Some(0 | 2)), "{}", stderr(&out));
}

#[test]
fn binary_garbage_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    // A fixed xorshift stream: reproducible garbage with every byte value.
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let garbage: Vec<u8> = (0..1 << 16)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 56) as u8
        })
        .collect();
    for name in ["g.ngc", "g.txt", "g.bin"] {
        let out = plan_text(dir.path(), name, &garbage, &[]);
        assert_eq!(out.status.code(), Some(2), "{name}");
    }
    let file = dir.path().join("garbage.bin");
    std::fs::write(&file, &garbage).unwrap();
    let out = run(&["check", s(&file)]);
    assert_eq!(out.status.code(), Some(2));
    let stage = dir.path().join("garbage.toml");
    std::fs::write(&stage, &garbage).unwrap();
    let out = run(&["check", s(&file), "--stage", s(&stage)]);
    assert_eq!(out.status.code(), Some(2));
}

/// `preload_n = 0` is the documented default: a stack at its retracted end then pushes with
/// F = 0, the envelope's edge, so standing there is already at the limit and the search's
/// margin cannot be kept (it failed every move from there with "∫du/u̇ not finite", and a move
/// back to the end crawled for 2·10⁷ s). Out from the retracted end on both axes, back, and a
/// 1 µm move from it: planned, and the file passes `check` with that stage.
#[test]
fn zero_preload_plans_from_and_to_the_retracted_end() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string("programs/stage-full.toml").unwrap();
    let stage = dir.path().join("p0.toml");
    std::fs::write(&stage, base.replace("preload_n = 20.0", "preload_n = 0.0")).unwrap();
    for text in [
        "G21 G90\nG1 X0.050 F60\nM2\n",
        "G21 G90 G61\nG1 X0.050 Y0.020 F600\nG1 X0 Y0\nG1 X0.001\nG0 X0\nM2\n",
    ] {
        let out = plan_text(
            dir.path(),
            "x.ngc",
            text.as_bytes(),
            &["--stage", s(&stage)],
        );
        assert_eq!(out.status.code(), Some(0), "{text}: {}", stderr(&out));
        let file = dir.path().join("o.csv");
        let checked = run(&["check", s(&file), "--stage", s(&stage)]);
        assert_eq!(checked.status.code(), Some(0), "{}", stderr(&checked));
    }
}

/// A plan far slower than its feeds promise is refused from its planned duration before its
/// servo-rate check samples it: here F60000 lets the feed bound pass one sample, the stage's
/// velocity limit makes the plan hundreds.
#[test]
fn a_plan_over_max_samples_is_refused_before_it_is_sampled() {
    let dir = tempfile::tempdir().unwrap();
    let text = "G21 G90\nG1 X0.05 F60000\nM2\n";
    let out = plan_text(
        dir.path(),
        "v.ngc",
        text.as_bytes(),
        &["--max-samples", "100"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("more than the 100 allowed"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("o.csv").exists());
}

/// The full stage (jerk, jounce, crackle, piezo) at 10 MHz plans (it did not in 300 s), and
/// no limit is exceeded in its file: jerk, jounce and crackle are unverifiable from samples
/// 0.1 µs apart (the plan warns; their rounding noise is not repaired by slowing down, which
/// made the plan 13× slower), every other row holds.
#[test]
fn full_stage_plans_at_ten_megahertz() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string("programs/stage-full.toml").unwrap();
    let stage = dir.path().join("fast.toml");
    std::fs::write(
        &stage,
        base.replace("sample_rate_hz = 20000", "sample_rate_hz = 1e7"),
    )
    .unwrap();
    let program = dir.path().join("l.ngc");
    std::fs::write(&program, LINE).unwrap();
    let (file, report) = (dir.path().join("o.bin"), dir.path().join("r.json"));
    let out = run(&[
        "plan",
        s(&program),
        "--stage",
        s(&stage),
        "-o",
        s(&file),
        "--format",
        "bin",
        "--report",
        s(&report),
        "-q",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let util = r["max_utilisation"].as_f64().unwrap();
    assert!(util <= 1.0 + 1e-6, "max_utilisation {util}");
    let checked = run(&["check", s(&file), "--stage", s(&stage)]);
    let text = String::from_utf8_lossy(&checked.stdout).to_string();
    assert!(!text.contains("EXCEEDED"), "{text}");
    assert!(
        text.contains("x     crackle") && text.contains("UNVERIFIABLE"),
        "{text}"
    );
}

/// Moves far below the float spacing of the parameter and sub-nm moves.
#[test]
fn nanometre_and_smaller_moves_plan_or_are_refused_in_bounded_time() {
    let dir = tempfile::tempdir().unwrap();
    for text in [
        "G21 G90\nG1 X0.010 F60\nG1 X0.010000000001\nM2\n",
        "G21 G90\nG1 X0.010 F60\nG1 X0.0100001 Y0.01\nG1 X0.02\nM2\n",
        "G21 G90\nG1 X0.01 F0.000000001\nM2\n",
    ] {
        let out = plan_text(dir.path(), "n.ngc", text.as_bytes(), &[]);
        assert!(matches!(out.status.code(), Some(0 | 2)), "{}", stderr(&out));
    }
}
