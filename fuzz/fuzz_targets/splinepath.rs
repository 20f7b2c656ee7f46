//! Spline-path parse (directives, points, the C2 spline through them): never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nanofeed::program::{ParseOptions, splinepath};

fuzz_target!(|data: &[u8]| {
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    let _ = splinepath::parse("fuzz.txt", source, &ParseOptions::default());
});
