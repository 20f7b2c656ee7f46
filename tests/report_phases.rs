//! The report's `phases` partition its `planning_s`: reading, reference, search, verification,
//! emission and the rest are disjoint spans of the job's wall time, so they add up to it, none
//! is negative, each phase the job ran took some time, and the total is within the wall time
//! of the process that reported it. Asserted on a whole plan and on a streamed one (batch by
//! batch: planning and writing interleave); the structure only, no speeds.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");

/// The report's phases, in the order the guide lists them.
const PHASES: [&str; 6] = [
    "reading_s",
    "reference_s",
    "search_s",
    "verification_s",
    "emission_s",
    "other_s",
];

/// 9 moves with a stop at every corner (G61), G1 legs and G2/G3 arcs of a few µm: 9 sections,
/// the arcs ending chains of similar straight sections (so that small batches stream).
const CORNERS: &str = "G21 G90 G61 F600\nG0 X0.020 Y0.020\n\
    G1 X0.030\nG2 X0.040 Y0.030 R0.008\nG1 Y0.020\nG1 X0.050\nG3 X0.060 Y0.030 R0.008\n\
    G1 Y0.022\nG1 X0.070\nG2 X0.080 Y0.031 R0.008\nG1 Y0.020\nM2\n";

/// Plans `CORNERS` with `extra` options into a binary file; the report and the process's wall
/// time as the test measured it around the run.
fn plan_report(dir: &Path, extra: &[&str]) -> (serde_json::Value, f64) {
    let program = dir.join("corners.ngc");
    std::fs::write(&program, CORNERS).unwrap();
    let report = dir.join("r.json");
    let started = Instant::now();
    let out = Command::new(BIN)
        .arg("plan")
        .arg(&program)
        .args(["-q", "--format", "bin", "-o"])
        .arg(dir.join("o.bin"))
        .arg("--report")
        .arg(&report)
        .args(extra)
        .output()
        .unwrap();
    let wall_s = started.elapsed().as_secs_f64();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&report).unwrap();
    (serde_json::from_str(&text).unwrap(), wall_s)
}

fn assert_phases_partition_planning_time(report: &serde_json::Value, wall_s: f64) {
    let phases = report["phases"].as_object().expect("phases is an object");
    let mut names: Vec<&str> = phases.keys().map(String::as_str).collect();
    names.sort_unstable();
    let mut want = PHASES.to_vec();
    want.sort_unstable();
    assert_eq!(names, want, "the report's phases");
    let value = |name: &str| phases[name].as_f64().unwrap();
    for name in PHASES {
        assert!(value(name) >= 0.0, "{name} = {}", value(name));
    }
    // Every phase but the rest ran in this job, so each took some time.
    for name in &PHASES[..5] {
        assert!(value(name) > 0.0, "{name} = 0: the phase is not timed");
    }
    let planning_s = report["planning_s"].as_f64().unwrap();
    let sum: f64 = PHASES.iter().map(|n| value(n)).sum();
    assert!(
        (sum - planning_s).abs() <= 1e-9 * planning_s.max(1.0),
        "phases add up to {sum} s, planning_s is {planning_s} s"
    );
    // Timed inside the process, the job cannot take longer than the process did.
    assert!(
        planning_s <= wall_s,
        "planning_s {planning_s} s exceeds the process's wall time {wall_s} s"
    );
}

#[test]
fn the_phases_of_a_whole_plan_add_up_to_its_planning_time() {
    let dir = tempfile::tempdir().unwrap();
    let (report, wall_s) = plan_report(dir.path(), &[]);
    assert_phases_partition_planning_time(&report, wall_s);
}

#[test]
fn the_phases_of_a_streamed_plan_add_up_to_its_planning_time() {
    let dir = tempfile::tempdir().unwrap();
    // Batches of two sections or more (whole chains), each planned, verified and written in turn.
    let (report, wall_s) = plan_report(dir.path(), &["--batch-sections", "2"]);
    assert_phases_partition_planning_time(&report, wall_s);
    // Streamed indeed: the rest rows between batches make it longer than the whole plan.
    let (whole, _) = plan_report(dir.path(), &[]);
    assert!(
        report["samples"].as_u64().unwrap() > whole["samples"].as_u64().unwrap(),
        "the plan was not streamed"
    );
}
