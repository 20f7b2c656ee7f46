//! `check --program --max-deviation` (issue 34 item 8): a setpoint file checked against the
//! wrong program fails (exit 1) naming the setpoint row and the nearest programmed point, the
//! right program passes at the default limit (the plan's own tolerance) for programs with
//! blends, smoothed runs, arcs and splines, an explicit limit below the measured peak fails,
//! bad limits are refused (exit 2), and `plan` states its largest deviation in its summary.
//!
//! The reported peak is checked independently: the named row is read back from the file and
//! its distance to the reported nearest point recomputed.

use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");

fn nanofeed(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Plans `programs/NAME` into `DIR/NAME.FORMAT`.
fn planned(dir: &Path, name: &str, format: &str) -> String {
    let out_path = dir.join(format!("{name}.{format}"));
    let out = nanofeed(&[
        "plan",
        &format!("programs/{name}"),
        "-q",
        "--format",
        format,
        "-o",
        out_path.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    out_path.to_str().unwrap().to_string()
}

/// `check SETPOINTS --program programs/PROGRAM --json [extra]`: exit code and JSON report.
fn check(setpoints: &str, program: &str, extra: &[&str]) -> (Option<i32>, serde_json::Value) {
    let program = format!("programs/{program}");
    let mut args = vec!["check", setpoints, "--program", &program, "--json"];
    args.extend_from_slice(extra);
    let out = nanofeed(&args);
    let json =
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", stderr(&out)));
    (out.status.code(), json)
}

/// The x, y, z of CSV line `line` (1-based) of `path`.
fn csv_row(path: &str, line: usize) -> [f64; 3] {
    let text = std::fs::read_to_string(path).unwrap();
    let row: Vec<f64> = text
        .lines()
        .nth(line - 1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    [row[1], row[2], row[3]]
}

fn distance(a: [f64; 3], b: &serde_json::Value) -> f64 {
    (0..3)
        .map(|k| (a[k] - b[k].as_f64().unwrap()).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn the_wrong_program_fails_and_names_the_row_and_the_program_line() {
    let dir = tempfile::tempdir().unwrap();
    let csv = planned(dir.path(), "square_g64.ngc", "csv");
    let (code, json) = check(&csv, "circle_g2.ngc", &[]);
    assert_eq!(code, Some(1), "{json}");
    assert_eq!(json["ok"], false);
    let d = &json["path_deviation"];
    let peak = d["distance"].as_f64().unwrap();
    let limit = d["limit"].as_f64().unwrap();
    assert!(peak > limit, "{d}");
    assert_eq!(d["ok"], false);
    // The named row, read back, is that far from the named program point.
    let location = d["setpoints"].as_str().unwrap();
    let line: usize = location
        .strip_prefix(&format!("{csv}:"))
        .unwrap_or_else(|| panic!("{location}"))
        .parse()
        .unwrap();
    let row = csv_row(&csv, line);
    approx::assert_relative_eq!(distance(row, &d["nearest"]), peak, max_relative = 1e-9);
    assert_eq!(
        d["sample"].as_u64().unwrap() + 2,
        line as u64,
        "header line + 1-based"
    );
    let program_line = d["program_line"].as_u64().unwrap();
    assert_eq!(
        d["program"],
        format!("programs/circle_g2.ngc:{program_line}")
    );
    // The table says so too.
    let out = nanofeed(&["check", &csv, "--program", "programs/circle_g2.ngc"]);
    let table = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{table}");
    assert!(table.contains(&format!("({location};")), "{table}");
    assert!(
        table.contains(&format!("programs/circle_g2.ngc:{program_line})")),
        "{table}"
    );
    assert!(table.contains("PATH DEVIATION EXCEEDED"), "{table}");
}

/// The right program passes at the default limit, whose value is the blend tolerance (100 nm
/// here) plus the plan's largest measured blend deviation; an explicit limit just below the
/// measured peak fails, just above passes.
#[test]
fn the_right_program_passes_at_the_default_and_an_explicit_limit_is_applied() {
    let dir = tempfile::tempdir().unwrap();
    for name in [
        "square_g64.ngc",
        "circle_g1.ngc",
        "circle_g2.ngc",
        "naca2412_dense_g1.ngc",
        "spiral.txt",
    ] {
        let csv = planned(dir.path(), name, "csv");
        let (code, json) = check(&csv, name, &[]);
        assert_eq!(code, Some(0), "{name}: {json}");
        let d = &json["path_deviation"];
        let peak = d["distance"].as_f64().unwrap();
        let limit = d["limit"].as_f64().unwrap();
        assert!(peak <= limit && limit >= 0.1, "{name}: {d}");
        if peak > 1e-6 {
            let below = format!("{}", peak * 0.99);
            assert_eq!(check(&csv, name, &["--max-deviation", &below]).0, Some(1));
        }
        let above = format!("{}", peak * 1.01 + 1e-12);
        assert_eq!(check(&csv, name, &["--max-deviation", &above]).0, Some(0));
    }
}

#[test]
fn a_binary_file_names_the_frame() {
    let dir = tempfile::tempdir().unwrap();
    let bin = planned(dir.path(), "square_g64.ngc", "bin");
    let (code, json) = check(&bin, "circle_g2.ngc", &[]);
    assert_eq!(code, Some(1), "{json}");
    let d = &json["path_deviation"];
    let frame = d["sample"].as_u64().unwrap();
    assert_eq!(d["setpoints"], format!("{bin}: frame {frame}"));
}

#[test]
fn bad_limits_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let csv = planned(dir.path(), "line.ngc", "csv");
    // `=`: `-inf` is a value, not an option (`--max-deviation -inf` is refused as one).
    for bad in ["-1", "-1e-9", "nan", "inf", "-inf", "1e400", "abc", ""] {
        let flag = format!("--max-deviation={bad}");
        let out = nanofeed(&["check", &csv, "--program", "programs/line.ngc", &flag]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{bad}: {err}");
        assert!(
            err.contains("--max-deviation") && err.contains("expected a finite number ≥ 0"),
            "{bad}: {err}"
        );
    }
    let out = nanofeed(&["check", &csv, "--max-deviation", "1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--program"), "{}", stderr(&out));
}

/// `plan`'s summary states the largest deviation its toolpath has from the programmed path
/// (the report's `max_path_deviation`, at the line of the worst blend), or that the path is
/// exact.
#[test]
fn plan_states_its_largest_deviation() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("r.json");
    let out = nanofeed(&[
        "plan",
        "programs/square_g64.ngc",
        "-o",
        "/dev/null",
        "--report",
        report.to_str().unwrap(),
    ]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let worst = json["deviations"]
        .as_array()
        .unwrap()
        .iter()
        .max_by(|a, b| {
            let (a, b) = (a["deviation"].as_f64(), b["deviation"].as_f64());
            a.partial_cmp(&b).unwrap()
        })
        .unwrap();
    let want = format!(
        "largest deviation from the programmed path {:.6} um (line {})",
        json["max_path_deviation"].as_f64().unwrap(),
        worst["line"]
    );
    assert!(err.contains(&want), "{want}\n{err}");
    let out = nanofeed(&["plan", "programs/square_g1.ngc", "-o", "/dev/null"]);
    assert!(stderr(&out).contains("exact path"), "{}", stderr(&out));
}
