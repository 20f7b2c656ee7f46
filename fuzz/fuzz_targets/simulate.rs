//! `simulate`'s inputs: the bytes before the first NUL are the body of `[axes.x.control]` (and
//! whatever tables follow it) appended to a small two-axis stage with piezo plants at 1 kHz;
//! the bytes after it are the setpoint file (CSV or binary). The stage is a valid stage or a
//! located error, and the simulation returns a report or a typed error: never a panic or a
//! hang. Each execution is bounded: `-max_len` bounds the rows, the settling is 10 periods.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nanofeed::check::input;
use nanofeed::simulate::{SimOptions, simulate};
use nanofeed::stage::Stage;

/// Two axes of the built-in stage's plant at a 1 kHz servo rate (times 0, 0.001, … are easy
/// to find); the fuzzed text continues inside `[axes.x.control]`.
const BASE: &str = r#"units = "um"
sample_rate_hz = 1000
[axes.y]
travel = [0.0, 100.0]
velocity = 3000.0
acceleration = 2.0e5
[axes.y.piezo]
moving_mass_kg = 0.15
flexure_stiffness_n_per_m = 1.0e6
damping_n_s_per_m = 15.0
blocked_force_n = 1000.0
free_stroke_um = 120.0
[axes.x]
travel = [0.0, 100.0]
velocity = 3000.0
acceleration = 2.0e5
[axes.x.piezo]
moving_mass_kg = 0.15
flexure_stiffness_n_per_m = 1.0e6
damping_n_s_per_m = 15.0
blocked_force_n = 1000.0
free_stroke_um = 120.0
second_mode_hz = 2500.0
second_mode_gain = 0.05
[axes.x.control]
"#;

fuzz_target!(|data: &[u8]| {
    let split = data.iter().position(|&b| b == 0).unwrap_or(data.len());
    let Ok(control) = std::str::from_utf8(&data[..split]) else {
        return;
    };
    let setpoints = data.get(split + 1..).unwrap_or(&[]);
    let text = format!("{BASE}{control}");
    let Ok(stage) = Stage::from_toml("fuzz.toml", &text) else {
        return;
    };
    let Ok(mut source) = input::open("fuzz.csv", Box::new(setpoints)) else {
        return;
    };
    let options = SimOptions {
        settle_s: 0.01,
        settle_band: 1e-3,
        max_contour_error: Some(1.0),
        near: Some(([50.0, 50.0, 0.0], 1.0)),
    };
    let mut periods = 0usize;
    let mut observer = |_: &nanofeed::simulate::SampleRecord| {
        periods += 1;
        Ok(())
    };
    if let Ok(report) = simulate("fuzz.csv", &mut *source, &stage, None, &options, &mut observer) {
        assert_eq!(report.samples as usize + 10, periods);
    }
});
