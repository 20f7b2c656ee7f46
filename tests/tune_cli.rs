//! `nanofeed tune` end to end on a small corner program and `programs/stage-servo.toml`: a
//! budget the v/a plan meets returns the v/a limits; a tighter one (half the v/a error) gives
//! limits whose plan meets it when simulated by `nanofeed simulate`, no slower than the
//! jerk-only answer; an impossible budget, a stage without a loop model and an output equal to
//! the input are clear errors that leave no file.

use crate::util::{nanofeed as run, s, stderr};
use std::path::{Path, PathBuf};
use std::process::Output;

const SERVO: &str = "programs/stage-servo.toml";
/// Its servo period (s).
const PERIOD_S: f64 = 5e-5;
/// Two 20 µm moves at 3 mm/s with a corner: a plan of a few hundred servo periods.
const CORNER: &str = "G21 G90\nG0 X0.040 Y0.040\nG1 X0.060 Y0.040 F180000\nG1 X0.060 Y0.060\nM2\n";

fn corner(dir: &Path) -> PathBuf {
    let p = dir.join("corner.ngc");
    std::fs::write(&p, CORNER).unwrap();
    p
}

/// Runs `tune` with budget `e`; returns the process output, the tuned file and the report.
fn tune(dir: &Path, program: &Path, stage: &str, e: f64) -> (Output, PathBuf, PathBuf) {
    let (out, report, plot) = (
        dir.join("tuned.toml"),
        dir.join("tune.json"),
        dir.join("tune.svg"),
    );
    let e = e.to_string();
    let args = [
        "tune",
        s(program),
        "--stage",
        stage,
        "--max-contour-error",
        &e,
        "-o",
        s(&out),
        "--report",
        s(&report),
        "--plot",
        s(&plot),
    ];
    (run(&args), out, report)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The peak contour error of `program` planned on `stage` and simulated there, and the
/// plan's duration, by the `plan` and `simulate` commands.
fn plan_and_simulate(dir: &Path, program: &Path, stage: &Path) -> (f64, f64) {
    let bin = dir.join("p.bin");
    let o = run(&[
        "plan",
        s(program),
        "--stage",
        s(stage),
        "-o",
        s(&bin),
        "--format",
        "bin",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        "simulate",
        s(&bin),
        "--stage",
        s(stage),
        "--program",
        s(program),
        "--json",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    (f(&r["contour"]["peak"]), f(&r["duration_s"]))
}

#[test]
fn a_budget_the_va_plan_meets_returns_the_va_limits_and_a_tighter_one_is_met() {
    let dir = tempfile::tempdir().unwrap();
    let program = corner(dir.path());
    // Far above any contour error of this loop: the v/a plan meets it.
    let (o, tuned, report) = tune(dir.path(), &program, SERVO, 1.0);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&tuned).unwrap();
    for key in ["jerk", "jounce", "crackle"] {
        assert!(
            !text.lines().any(|l| l.starts_with(&format!("{key} ="))),
            "{key} in\n{text}"
        );
    }
    assert!(
        text.contains("# nanofeed tune:") && text.contains("[axes.y.control]"),
        "{text}"
    );
    let r = json(&report);
    assert_eq!(r["evaluations"].as_array().unwrap().len(), 1);
    assert_eq!(r["evaluations"][0]["family"], "velocity_acceleration");
    let va_peak = f(&r["evaluations"][0]["contour_peak"]);
    let (sim_peak, _) = plan_and_simulate(dir.path(), &program, &tuned);
    assert!(
        (sim_peak - va_peak).abs() <= 1e-9 * va_peak,
        "{sim_peak} vs {va_peak}"
    );

    // Half the v/a error needs higher-order limits.
    let e = va_peak / 2.0;
    let (o, tuned, report) = tune(dir.path(), &program, SERVO, e);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = json(&report);
    let evaluations = r["evaluations"].as_array().unwrap();
    let chosen = &evaluations[r["chosen"].as_u64().unwrap() as usize];
    assert!(chosen["feasible"].as_bool().unwrap() && f(&chosen["contour_peak"]) <= e);
    // The written file parses, plans and meets E on simulation, in the time the report says.
    let (sim_peak, duration_s) = plan_and_simulate(dir.path(), &program, &tuned);
    assert!(sim_peak <= e, "simulated {sim_peak} > E = {e}");
    // (simulate's duration is the last sample's time: within one servo period of the plan's)
    assert!(
        (duration_s - f(&chosen["duration_s"])).abs() <= PERIOD_S,
        "{duration_s} vs {chosen}"
    );
    // Every evaluation is in the report; the chosen one is the fastest feasible of them all,
    // so no slower than the jerk-only answer.
    let header = std::fs::read_to_string(&tuned).unwrap();
    assert!(
        header.contains(&format!(
            "({} plan+simulate evaluations)",
            evaluations.len()
        )),
        "{header}"
    );
    assert!(evaluations.len() <= 41, "{} evaluations", evaluations.len());
    for ev in evaluations {
        for key in ["duration_s", "contour_peak", "residual_peak"] {
            assert!(f(&ev[key]).is_finite(), "{key} of {ev}");
        }
        assert!(ev["limits"]["axes"][0].is_object(), "{ev}");
        if ev["feasible"].as_bool().unwrap() {
            assert!(
                f(&ev["duration_s"]) >= f(&chosen["duration_s"]),
                "{ev} faster than {chosen}"
            );
        }
    }
    if let Some(j) = r["jerk_only"].as_u64() {
        let jerk = &evaluations[j as usize];
        assert_eq!(jerk["family"], "jerk_only");
        assert!(jerk["limits"]["axes"][0]["jounce"].is_null());
    }
    let svg = std::fs::read_to_string(dir.path().join("tune.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("chosen"), "{svg}");
}

#[test]
fn an_impossible_budget_is_a_clear_error_that_writes_no_stage_file() {
    let dir = tempfile::tempdir().unwrap();
    let program = corner(dir.path());
    let (o, tuned, report) = tune(dir.path(), &program, SERVO, 1e-9);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("no limits within range meet the budget"),
        "{err}"
    );
    assert!(
        err.contains("slowest limits tried") && err.contains("periods of the first mode"),
        "{err}"
    );
    assert!(!tuned.exists() && !dir.path().join("tune.svg").exists());
    // The report keeps the evaluations that found the floor.
    let r = json(&report);
    assert!(r["chosen"].is_null() && r["evaluations"].as_array().unwrap().len() > 1);
}

#[test]
fn a_stage_without_a_loop_model_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let program = corner(dir.path());
    let servo = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(SERVO)).unwrap();
    let cases = [
        ("[axes.x.control]", "axis x has no [axes.x.control] table"),
        ("[axes.y.piezo]", "axis y has no [axes.y.piezo] table"),
    ];
    for (table, message) in cases {
        // Renaming the table's header drops it (its keys go to an unknown table otherwise).
        let start = servo.find(table).unwrap();
        let end = servo[start + 1..]
            .find("\n[")
            .map_or(servo.len(), |e| start + 1 + e);
        let stage = dir.path().join("stage.toml");
        std::fs::write(&stage, format!("{}{}", &servo[..start], &servo[end..])).unwrap();
        let (o, tuned, _) = tune(dir.path(), &program, s(&stage), 1e-3);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(message), "{table}: {}", stderr(&o));
        assert!(!tuned.exists());
    }
}

#[test]
fn an_output_that_is_the_stage_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let program = corner(dir.path());
    let stage = dir.path().join("stage.toml");
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join(SERVO), &stage).unwrap();
    let before = std::fs::read_to_string(&stage).unwrap();
    let o = run(&[
        "tune",
        s(&program),
        "--stage",
        s(&stage),
        "--max-contour-error",
        "1",
        "-o",
        s(&stage),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("refusing to overwrite it"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(&stage).unwrap(), before);
}
