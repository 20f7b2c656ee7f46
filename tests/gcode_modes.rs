//! Modal behaviour of the G-code interpreter: units, distance modes, path control, rests,
//! warnings, program structure.

use approx::assert_relative_eq;
use nalgebra::Vector3;
use nanofeed::path::{BlendMode, MotionKind, RestKind};
use nanofeed::program::gcode;
use nanofeed::program::{ParseOptions, ParsedProgram};
use nanofeed::units::LengthUnit;

fn parse_with(src: &str, opts: &ParseOptions) -> ParsedProgram {
    gcode::parse("t.ngc", src, opts).unwrap_or_else(|d| panic!("{d}"))
}

fn parse(src: &str) -> ParsedProgram {
    // The geometry as programmed (no G64 blending).
    let exact = ParseOptions {
        exact: true,
        ..ParseOptions::default()
    };
    parse_with(src, &exact)
}

fn end(p: &ParsedProgram) -> Vector3<f64> {
    p.toolpath.position(p.toolpath.length())
}

fn rest_kinds(p: &ParsedProgram) -> Vec<RestKind> {
    p.toolpath.rest_points.iter().map(|r| r.kind).collect()
}

#[test]
fn units_convert_to_the_stage_unit() {
    // (program, stage unit, expected x of the end, expected feed cap)
    let table = [
        ("G21 G1 X1 F600", LengthUnit::Um, 1000.0, 10_000.0),
        ("G20 G1 X1 F60", LengthUnit::Um, 25_400.0, 25_400.0),
        ("G1 X1 F60", LengthUnit::Nm, 1e6, 1e6),
        ("G20 G1 X1 F60", LengthUnit::Mm, 25.4, 25.4),
    ];
    for (src, unit, x, feed) in table {
        let opts = ParseOptions {
            stage_unit: unit,
            exact: true, // the geometry as programmed (no G64 blending)
            ..ParseOptions::default()
        };
        let p = parse_with(src, &opts);
        assert_relative_eq!(end(&p).x, x, max_relative = 1e-12);
        assert_relative_eq!(
            p.toolpath.segments[0].meta.feed_cap,
            feed,
            max_relative = 1e-12
        );
        assert_eq!(p.toolpath.unit, unit);
    }
    // Units may change between lines; positions already reached stay put.
    let p = parse("G21 G1 X1 F60\nG20 Y1\n");
    assert_relative_eq!(end(&p), Vector3::new(1000.0, 25_400.0, 0.0), epsilon = 1e-9);
}

#[test]
fn program_in_stage_units_ignores_g20_g21() {
    let opts = ParseOptions {
        program_in_stage_units: true,
        exact: true, // the geometry as programmed (no G64 blending)
        ..ParseOptions::default()
    };
    let p = parse_with("G20 G1 X7 F60\nG21 Y3\n", &opts);
    assert_relative_eq!(end(&p), Vector3::new(7.0, 3.0, 0.0), epsilon = 1e-12);
    assert_eq!(p.toolpath.segments[0].meta.feed_cap, 1.0);
}

#[test]
fn incremental_mode_adds_up() {
    let opts = ParseOptions {
        program_in_stage_units: true,
        exact: true, // the geometry as programmed (no G64 blending)
        ..ParseOptions::default()
    };
    let p = parse_with("G1 X1 F60\nG91 X2 Y1\nX-1\nG90 Z5\n", &opts);
    assert_relative_eq!(end(&p), Vector3::new(2.0, 1.0, 5.0), epsilon = 1e-12);
    // G90.1: absolute arc centre.
    let p = parse_with("G0 X20\nG90.1 G3 X10 Y10 I10 J0 F60\n", &opts);
    assert_relative_eq!(end(&p), Vector3::new(10.0, 10.0, 0.0), epsilon = 1e-12);
    assert_relative_eq!(
        p.toolpath.arc_length() - 20.0,
        5.0 * std::f64::consts::PI,
        max_relative = 1e-5
    );
}

#[test]
fn axis_words_alone_repeat_the_motion_mode() {
    let p = parse("G1 X1 F60\nY1\nG0 X0\nY0\n");
    let kinds: Vec<_> = p.toolpath.segments.iter().map(|s| s.meta.kind).collect();
    use MotionKind::*;
    assert_eq!(kinds, vec![Linear, Linear, Rapid, Rapid]);
    assert_eq!(p.blocks, 4);
}

#[test]
fn path_control_is_recorded() {
    let opts = ParseOptions {
        program_in_stage_units: true,
        exact: true, // the geometry as programmed (no G64 blending)
        ..ParseOptions::default()
    };
    let p = parse_with("G1 X1 F60\nG64 P0.5 Q0.25 X2 Y1\nG64 X3\nG61 X4\n", &opts);
    let blends: Vec<_> = p.toolpath.segments.iter().map(|s| s.meta.blend).collect();
    assert_eq!(
        blends,
        vec![
            // Before any G61/G64: LinuxCNC's default continuous mode.
            BlendMode::Blend {
                p_tolerance: None,
                q_tolerance: None
            },
            BlendMode::Blend {
                p_tolerance: Some(0.5),
                q_tolerance: Some(0.25)
            },
            BlendMode::Blend {
                p_tolerance: None,
                q_tolerance: None
            },
            BlendMode::ExactPath,
        ]
    );
    // G61.1: an exact stop at every block end, even where the path is smooth.
    let p = parse_with("G61.1 G1 X1 F60\nX2\nX3\n", &opts);
    let stops = rest_kinds(&p)
        .iter()
        .filter(|k| **k == RestKind::ExactStop)
        .count();
    assert_eq!(stops, 3);
    assert!(
        p.toolpath
            .segments
            .iter()
            .all(|s| s.meta.blend == BlendMode::ExactStop)
    );
}

#[test]
fn dwell_pause_and_end() {
    let p = parse("G1 X1 F60\nG4 P0.25\nX2\nM0\nX3\nM1\nM2\nG1 X#1 (never read)\n");
    assert_eq!(
        rest_kinds(&p),
        vec![
            RestKind::Start,
            RestKind::Dwell { seconds: 0.25 },
            RestKind::Pause,
            RestKind::Pause,
            RestKind::End
        ]
    );
    assert_relative_eq!(end(&p).x, 3000.0, epsilon = 1e-9);
    // M30 likewise.
    let p = parse("G1 X1 F60\nM30\nG1 X5\n");
    assert_relative_eq!(end(&p).x, 1000.0, epsilon = 1e-9);
}

#[test]
fn corners_are_rest_points() {
    let p = parse("G1 X1 F60\nY1\nX0\nY0\n");
    let corners = rest_kinds(&p)
        .into_iter()
        .filter(|k| matches!(k, RestKind::Corner { angle_deg } if (angle_deg - 90.0).abs() < 1e-9))
        .count();
    assert_eq!(corners, 3);
}

#[test]
fn one_warning_per_kind() {
    let p = parse("S100 M3\nS200 M3\nM5\nT1 M6\nG40 G49 G80\nG40\nG54\nG1 X1 F1 M8\nM9\n");
    let msgs: Vec<&str> = p.warnings.iter().map(|d| d.message.as_str()).collect();
    let count = |prefix: &str| msgs.iter().filter(|m| m.starts_with(prefix)).count();
    for kind in ["T ", "M6 ", "M8 ", "M9 "] {
        assert_eq!(count(kind), 1, "{kind}: {msgs:?}");
    }
    // G80, G54, G40 and G49 have meanings now (canned cycles, work offsets, cutter
    // compensation, tool length offsets), and S M3 M5 switch the tool and set its power
    // (tests/gcode_tool_events.rs): no warning.
    assert_eq!(msgs.len(), 4, "{msgs:?}");
    // Warnings are in source order and located.
    let locs: Vec<_> = p
        .warnings
        .iter()
        .map(|d| (d.location.line, d.location.col))
        .collect();
    let mut sorted = locs.clone();
    sorted.sort();
    assert_eq!(locs, sorted);
    assert_eq!(locs[0], (4, 1));
}

#[test]
fn feed_moves_before_any_f_warn_once() {
    let p = parse("G1 X1\nX2\n");
    assert_eq!(p.warnings.len(), 1, "{:?}", p.warnings);
    assert!(
        p.toolpath
            .segments
            .iter()
            .all(|s| s.meta.feed_cap.is_infinite())
    );
}

#[test]
fn program_structure() {
    // `%` delimiters, block delete, CRLF, lower case, comments, an empty last line.
    let src = "%\r\n(title)\r\nn10 g1 x1 f60 ; first\r\n/G1 X2\r\nG1 Y1\r\n%\r\nG1 X50\r\n";
    let p = parse(src);
    assert_relative_eq!(end(&p), Vector3::new(2000.0, 1000.0, 0.0), epsilon = 1e-9);
    assert_eq!(p.blocks, 3);
    assert!(p.warnings[0].message.starts_with("block delete"));
    assert_eq!(
        (p.warnings[0].location.line, p.warnings[0].location.col),
        (4, 1)
    );
    // The example of blanks inside numbers.
    let p = parse_with(
        "G0X +0. 12 34Y 7",
        &ParseOptions {
            program_in_stage_units: true,
            exact: true, // the geometry as programmed (no G64 blending)
            ..ParseOptions::default()
        },
    );
    assert_relative_eq!(end(&p), Vector3::new(0.1234, 7.0, 0.0), epsilon = 1e-12);
    // No motion at all: an empty path at the origin.
    let p = parse("(nothing)\n\nG21 G90\n");
    assert!(p.toolpath.segments.is_empty());
    assert_eq!(rest_kinds(&p), vec![RestKind::Start, RestKind::End]);
}

#[test]
fn exponents_are_not_numbers() {
    // X1.5E2 is X1.5 then the word E2, which nothing uses: an error at E (as in LinuxCNC),
    // never X150.
    let d = gcode::parse("t.ngc", "G1 X1.5E2 F60", &ParseOptions::default()).unwrap_err();
    assert_eq!(d.location.col, 8);
    assert!(d.message.contains("`E` word"), "{d}");
    assert!(d.label.contains("no exponent"), "{d}");
}

#[test]
fn bad_options_are_an_error() {
    for tol in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let opts = ParseOptions {
            arc_tolerance: tol,
            exact: true, // the geometry as programmed (no G64 blending)
            ..ParseOptions::default()
        };
        assert!(gcode::parse("t", "G1 X1", &opts).is_err());
    }
}
