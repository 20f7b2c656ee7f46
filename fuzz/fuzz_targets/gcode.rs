//! G-code parse + interpret: any bytes give a toolpath or a located error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nanofeed::program::{ParseOptions, gcode};

fuzz_target!(|data: &[u8]| {
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    let _ = gcode::parse("fuzz.ngc", source, &ParseOptions::default());
});
