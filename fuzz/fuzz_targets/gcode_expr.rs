//! G-code expressions through the interpreter: the input is an expression's text, put where
//! values reach a word, a parameter, an offset, a stored position and an arc radius. Any input
//! gives a finite toolpath or a located error, never a panic or a stack overflow; with
//! `cargo fuzz build -a` the toolpath builder's debug assertion also catches a non-finite point
//! that would have been dropped silently (issue #34, item 1).
#![no_main]

use libfuzzer_sys::fuzz_target;
use nanofeed::program::{ParseOptions, gcode};

/// O-word loop cap for the fuzzer (as in the `gcode` target).
const FUZZ_MAX_LOOP_ITERATIONS: u64 = 1_000;

fuzz_target!(|data: &[u8]| {
    let Ok(e) = std::str::from_utf8(data) else {
        return;
    };
    if e.contains(['\n', '\r']) {
        return;
    }
    let source = format!(
        "G21 G90 F600\n#1=[{e}]\nG1 X[{e}] Y1\nG92 X#1\nG1 X1\nG92.1\n#5161=#1\nG28\n\
         G10 L2 P2 X#1\nG55 G1 X0\nG54 G2 X0 Y0 R#1\nG1 X2 Y2\nM2\n"
    );
    let options = ParseOptions {
        max_loop_iterations: FUZZ_MAX_LOOP_ITERATIONS,
        exact: true,
        ..ParseOptions::default()
    };
    if let Ok(p) = gcode::parse("fuzz.ngc", &source, &options) {
        assert!(p.toolpath.length().is_finite(), "{e}");
        let (lo, hi) = p.toolpath.bounding_box();
        assert!(lo.iter().chain(hi.iter()).all(|v| v.is_finite()), "{e}");
    }
});
