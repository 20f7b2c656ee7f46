//! `nanofeed parse` end to end: text and JSON summaries, stdin, warnings on stderr, located
//! errors with exit code 2.

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn nanofeed(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_nanofeed"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("nanofeed runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

const SQUARE: &str = "G21 G90 F600 T1\nG1 X0.01\nY0.01\nX0\nY0\nM2\n";

#[test]
fn text_summary_from_stdin() {
    let out = nanofeed(&["parse", "-", "--exact"], SQUARE);
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(stdout.contains("program: <stdin> (G-code)"), "{stdout}");
    assert!(stdout.contains("blocks: 6"), "{stdout}");
    assert!(stdout.contains("segments: 4"), "{stdout}");
    assert!(stdout.contains("length: 40.000000 um"), "{stdout}");
    assert!(stdout.contains("rest points: 5"), "{stdout}");
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.contains("<stdin>:1:14: warning: T (tool number) ignored"),
        "{stderr}"
    );
}

#[test]
fn json_summary_has_stable_fields() {
    let out = nanofeed(
        &["parse", "-", "--json", "--exact", "--stage-unit", "nm"],
        SQUARE,
    );
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["kind"], "g_code");
    assert_eq!(v["unit"], "nm");
    assert_eq!(v["blocks"], 6);
    assert_eq!(v["segments"], 4);
    assert_eq!(v["segments_by_kind"]["linear"], 4);
    assert!((v["length"].as_f64().unwrap() - 40_000.0).abs() < 1e-6);
    assert_eq!(v["bounding_box"]["max"][0].as_f64().unwrap(), 10_000.0);
    let rests = v["rest_points"].as_array().unwrap();
    assert_eq!(rests[0]["kind"], "start");
    assert_eq!(rests[1]["kind"], "corner");
    assert!((rests[1]["angle_deg"].as_f64().unwrap() - 90.0).abs() < 1e-9);
    assert_eq!(v["warnings"][0]["line"], 1);
    assert_eq!(v["warnings"][0]["col"], 14);
}

#[test]
fn options_change_units_and_tolerance() {
    let src = "G1 X10 F60\nG3 X-10 Y0 R10\n";
    let out = nanofeed(
        &[
            "parse",
            "-",
            "--json",
            "--program-in-stage-units",
            "--arc-tolerance",
            "0.01",
        ],
        src,
    );
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let len = v["length"].as_f64().unwrap();
    assert!(
        (len - (10.0 + 10.0 * std::f64::consts::PI)).abs() < 0.1,
        "{len}"
    );
    let coarse = v["segments_by_kind"]["arc"].as_u64().unwrap();
    let out = nanofeed(&["parse", "-", "--json", "--program-in-stage-units"], src);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Arcs are exact: one piece each, whatever the tolerance.
    assert_eq!(coarse, 1);
    assert_eq!(v["segments_by_kind"]["arc"].as_u64().unwrap(), coarse);
}

#[test]
fn errors_are_located_with_exit_code_2() {
    let out = nanofeed(&["parse", "-"], "G1 X1 F10\nG1 X2 X3\n");
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.starts_with("<stdin>:2:7: error: letter `X` repeated on one line"),
        "{stderr}"
    );
    assert!(
        stderr.contains("G1 X2 X3") && stderr.contains('^'),
        "{stderr}"
    );
    // Missing file: an error, exit 2, no panic.
    let out = nanofeed(&["parse", "/nonexistent/x.ngc"], "");
    assert_eq!(out.status.code(), Some(2));
    // Not UTF-8: located.
    let out = nanofeed(&["parse", "-"], "");
    assert_eq!(out.status.code(), Some(0));
    let mut child = Command::new(env!("CARGO_BIN_EXE_nanofeed"))
        .args(["parse", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(b"G1 X1\nG1 \xff\n")
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.starts_with("<stdin>:2:4: error: the program is not UTF-8"),
        "{stderr}"
    );
}

#[test]
fn help_explains_every_option() {
    let out = nanofeed(&["parse", "--help"], "");
    let help = String::from_utf8(out.stdout).unwrap();
    for opt in [
        "--json",
        "--stage-unit",
        "--program-in-stage-units",
        "--arc-tolerance",
        "PROGRAM",
    ] {
        assert!(help.contains(opt), "{opt} missing in:\n{help}");
    }
}

#[test]
fn tool_height_must_be_finite_and_in_range() {
    let src = "G21 G90 F600\nG1 X0.01 Y0.01 Z-1\nG1 X0.02 Z1\nM2\n";
    let path = std::env::temp_dir().join(format!("nanofeed-toolz-{}.ngc", std::process::id()));
    std::fs::write(&path, src).unwrap();
    let file = path.to_str().unwrap();
    for z in ["NaN", "-inf", "inf", "-1e300", "1000001"] {
        let flag = format!("--tool-z={z}");
        let out = nanofeed(
            &["plan", file, "--extra-axes", "tool", &flag, "-o", "-"],
            "",
        );
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(2), "{z}: {stderr}");
        assert!(stderr.contains("--tool-z"), "{z}: {stderr}");
        assert!(stderr.contains("must be a finite number"), "{z}: {stderr}");
        assert!(out.stdout.is_empty(), "{z}: nothing is planned");
    }
    // The edge of the range is accepted.
    let args = [
        "plan",
        file,
        "--extra-axes",
        "tool",
        "--tool-z=-1e6",
        "-o",
        "-",
    ];
    let out = nanofeed(&args, "");
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let csv = String::from_utf8(out.stdout).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",tool"), "{csv:.80}");
    assert!(
        csv.lines().skip(1).all(|l| l.ends_with(",0")),
        "Z ≤ -1e6 never: never on"
    );
    std::fs::remove_file(&path).unwrap();
    // The library refuses it too, before reading the program.
    let opts = nanofeed::program::ParseOptions {
        tool_z: f64::NAN,
        ..Default::default()
    };
    let d = nanofeed::program::parse_program("p.ngc", src, &opts).unwrap_err();
    assert!(d.message.contains("tool height"), "{}", d.message);
}
