//! Plan small programs on a tiny, fast stage (1 µm travel, 1 kHz): parse → plan → servo check.
//! Whatever plans must pass the independent check of its own samples. Programs above a size
//! cap are skipped, to keep each execution short.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nanofeed::pipeline::{JobOptions, plan_program};
use nanofeed::planner::PlannerOptions;
use nanofeed::stage::Stage;
use std::sync::OnceLock;

/// Longest program text tried (bytes).
const MAX_PROGRAM_BYTES: usize = 512;
/// Few knots and scans: each execution plans in milliseconds.
const KNOTS: usize = 12;
const MAX_SCANS: usize = 3;

const STAGE: &str = r#"
units = "um"
sample_rate_hz = 1000
[axes.x]
travel = [0.0, 1.0]
velocity = 50.0
acceleration = 5000.0
jerk = 5.0e6
[axes.y]
travel = [0.0, 1.0]
velocity = 50.0
acceleration = 5000.0
jerk = 5.0e6
"#;

fn stage() -> &'static Stage {
    static STAGE_CELL: OnceLock<Stage> = OnceLock::new();
    STAGE_CELL.get_or_init(|| Stage::from_toml("tiny.toml", STAGE).expect("valid stage"))
}

fuzz_target!(|data: &[u8]| {
    if data.len() > MAX_PROGRAM_BYTES {
        return;
    }
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    let options = JobOptions {
        scaling: nanofeed::pipeline::Scaling::Fit(None),
        planner: PlannerOptions {
            knots: Some(KNOTS),
            max_scans: MAX_SCANS,
            ..PlannerOptions::default()
        },
        ..JobOptions::default()
    };
    if let Ok(plan) = plan_program("fuzz.ngc", source, stage(), &options) {
        assert!(
            plan.check_report().ok,
            "a verified plan failed its own check"
        );
    }
});
