//! G-code parse + interpret: any bytes give a toolpath or a located error, never a panic.
//!
//! Loops are capped at 10³ iterations in all (the default 10⁷ makes every mutation of an endless
//! loop cost seconds; the cap's own message is tested in the suite), and corner blending and
//! smoothing run on inputs up to 512 bytes (beyond that the exact path is built: blending a
//! long program costs milliseconds per joint and would starve the interpreter of executions;
//! the planner target `plan_small` blends every input).
#![no_main]

use libfuzzer_sys::fuzz_target;
use nanofeed::program::{ParseOptions, gcode};

/// Largest input that is also blended.
const BLENDED_MAX_LEN: usize = 512;
/// O-word loop cap for the fuzzer.
const FUZZ_MAX_LOOP_ITERATIONS: u64 = 1_000;

fuzz_target!(|data: &[u8]| {
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    let options = ParseOptions {
        max_loop_iterations: FUZZ_MAX_LOOP_ITERATIONS,
        exact: data.len() > BLENDED_MAX_LEN,
        ..ParseOptions::default()
    };
    let _ = gcode::parse("fuzz.ngc", source, &options);
});
