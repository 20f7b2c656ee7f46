//! Inputs shared by the benchmarks (`mod support;` in each).

use nanofeed::path::Toolpath;
use nanofeed::program::{ParseOptions, parse_program};

/// 12 G1 legs of 8 µm from the origin, alternately along x and y (a staircase), F 3 mm/s, in
/// the path-control mode `mode` (`G61`: a stop at every corner; `G64`: blended).
pub(crate) fn staircase(mode: &str) -> String {
    let mut s = format!("{mode} G90 G1 F180000\n");
    let (mut x, mut y) = (0.0, 0.0);
    for k in 0..12 {
        if k % 2 == 0 {
            x += 8.0;
        } else {
            y += 8.0;
        }
        s.push_str(&format!("G1 X{x} Y{y}\n"));
    }
    s + "M2\n"
}

/// The toolpath of `source`, its coordinates read in µm (the built-in stage's unit).
pub(crate) fn toolpath_um(source: &str) -> Toolpath {
    let options = ParseOptions {
        program_in_stage_units: true,
        ..ParseOptions::default()
    };
    parse_program("bench.ngc", source, &options)
        .unwrap()
        .toolpath
}
