//! `nanofeed plan … --rerun FILE.rrd` end to end: with the `rerun` feature the recording is
//! written atomically as an ordinary file, and a failed plan leaves none; without it, `--rerun`
//! is refused before any work. (Decoding recordings is tested in `viz/tests`.)

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");

/// `nanofeed plan PROGRAM --quiet -o OUT ARGS… --rerun RRD` from the repository root, which
/// must succeed.
#[cfg(feature = "rerun")]
fn plan_recorded(program: &str, out: &std::path::Path, args: &[&str], rrd: &std::path::Path) {
    let run = Command::new(BIN)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["plan", program, "--quiet", "-o"])
        .arg(out)
        .args(args)
        .arg("--rerun")
        .arg(rrd)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

#[cfg(feature = "rerun")]
#[test]
fn recording_of_a_plan_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("circle.rrd");
    let report = dir.path().join("circle.json");
    let report_arg = report.to_str().unwrap();
    plan_recorded(
        "programs/circle_g2.ngc",
        &dir.path().join("circle.bin"),
        &["--format", "bin", "--report", report_arg],
        &rrd,
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();

    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&rrd).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o644, "an ordinary file, not owner-only");
    }
    // Decoding is nanofeed-viz's to test (viz/tests, with rerun's own decoder); here: the
    // recording is a complete Rerun file beside a report of the same plan.
    let bytes = std::fs::read(&rrd).unwrap();
    assert!(
        bytes.len() > 1024,
        "a recording of a whole plan: {} bytes",
        bytes.len()
    );
    assert_eq!(&bytes[..3], b"RRF", "Rerun's file magic");
    assert!(report["peak_feed"].as_f64().unwrap() > 0.0);
}

/// A program that switches its beam gets the tool-state strips (a program without switches,
/// the circle above, gets none).
#[cfg(feature = "rerun")]
#[test]
fn a_switching_program_logs_the_toolpath_by_tool_state() {
    let dir = tempfile::tempdir().unwrap();
    let contains = |bytes: &[u8], what: &[u8]| bytes.windows(what.len()).any(|w| w == what);
    for (program, extra, switches) in [
        (
            "programs/laser/laser_m4.ngc",
            &[
                "--stage",
                "programs/laser/stage-laser.toml",
                "--program-in-stage-units",
            ][..],
            true,
        ),
        ("programs/circle_g2.ngc", &[][..], false),
    ] {
        let rrd = dir.path().join("r.rrd");
        plan_recorded(program, &dir.path().join("r.csv"), extra, &rrd);
        let bytes = std::fs::read(&rrd).unwrap();
        assert_eq!(
            contains(&bytes, b"toolpath/tool_state"),
            switches,
            "{program}"
        );
    }
}

#[cfg(feature = "rerun")]
#[test]
fn a_failed_plan_leaves_no_recording() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("bad.rrd");
    let program = dir.path().join("bad.ngc");
    std::fs::write(&program, "G1 X1 X2 F10\n").unwrap();
    let out = Command::new(BIN)
        .arg("plan")
        .arg(&program)
        .args(["--quiet", "-o"])
        .arg(dir.path().join("bad.csv"))
        .arg("--rerun")
        .arg(&rrd)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!rrd.exists());
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(
        leftovers.len(),
        1,
        "only the program remains: {leftovers:?}"
    );
}

#[cfg(not(feature = "rerun"))]
#[test]
fn without_the_feature_rerun_is_refused_before_planning() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(BIN)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["plan", "programs/circle_g2.ngc", "--quiet", "-o"])
        .arg(dir.path().join("circle.csv"))
        .arg("--rerun")
        .arg(dir.path().join("circle.rrd"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("without Rerun support"), "{stderr}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
