//! Exactness of the G-code toolpath against closed forms: lines, arcs (endpoints, radial
//! error, length, R form beyond 180°, planes, helix), G5 / G5.1 Béziers.

use approx::assert_relative_eq;
use nalgebra::Vector3;
use nanofeed::path::{RestKind, Toolpath};
use nanofeed::program::ParseOptions;
use nanofeed::program::gcode;
use std::f64::consts::PI;

/// Power-basis evaluation at s = len reproduces the end point to a few ulps.
const ENDPOINT_EPS: f64 = 1e-12;

/// Numbers read as stage units (µm), default arc tolerance.
fn stage_units() -> ParseOptions {
    ParseOptions {
        program_in_stage_units: true,
        exact: true, // the geometry as programmed (no G64 blending)
        ..ParseOptions::default()
    }
}

fn path(src: &str, opts: &ParseOptions) -> Toolpath {
    gcode::parse("t.ngc", src, opts)
        .unwrap_or_else(|d| panic!("{d}"))
        .toolpath
}

fn end(tp: &Toolpath) -> Vector3<f64> {
    tp.segments.last().unwrap().curve.end()
}

/// Largest |distance to `center` in the XY plane − r| over `n` samples of the whole path.
fn max_radial_error(tp: &Toolpath, center: [f64; 2], r: f64, n: usize) -> f64 {
    (0..=n)
        .map(|i| {
            let p = tp.position(tp.length() * i as f64 / n as f64);
            ((p.x - center[0]).hypot(p.y - center[1]) - r).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn arc_endpoints_are_exact() {
    let tp = path("G0 X10 Y0\nG3 X-6 Y8 I-10 J0 F60\n", &stage_units());
    // The pieces' Bézier end points are the programmed ones exactly (unit tests in
    // gcode::arc); in the power basis of `Cubic` they are exact to rounding.
    assert_relative_eq!(
        end(&tp),
        Vector3::new(-6.0, 8.0, 0.0),
        epsilon = ENDPOINT_EPS
    );
    for w in tp.segments.windows(2) {
        assert_relative_eq!(w[0].curve.end(), w[1].curve.start(), epsilon = ENDPOINT_EPS);
    }
}

#[test]
fn arcs_are_exact_whatever_the_arc_tolerance() {
    // Arcs are exact pieces (crate::path::exact_arc): the radial error is rounding only, and
    // --arc-tolerance (kept for the cubic approximation, gcode::arc::Arc::pieces) does not
    // change the toolpath.
    for tol in [1e-4, 1e-6, 1e-2] {
        let opts = ParseOptions {
            arc_tolerance: tol,
            ..stage_units()
        };
        let tp = path("G0 X50 Y0\nG2 X50 Y0 I-50 J0 F60\n", &opts);
        assert_eq!(tp.segments.len(), 2, "one piece for the whole circle");
        let circle: Vec<_> = tp.segments[1..].to_vec();
        let arc_only = Toolpath {
            segments: circle,
            ..tp.clone()
        };
        let err = max_radial_error(&arc_only, [0.0, 0.0], 50.0, 20_000);
        assert!(err <= 1e-12, "tol {tol}: error {err}");
    }
}

#[test]
fn full_circle_has_length_two_pi_r() {
    let r = 40.0;
    let opts = stage_units();
    let tp = path("G0 X40\nG3 I-40 F60\n", &opts);
    let arc_len = tp.arc_length() - 40.0;
    // A curve within δ of the circle differs in length by at most about 2π·δ.
    assert!(
        (arc_len - 2.0 * PI * r).abs() <= 2.0 * PI * opts.arc_tolerance,
        "{arc_len}"
    );
    assert_relative_eq!(
        end(&tp),
        Vector3::new(40.0, 0.0, 0.0),
        epsilon = ENDPOINT_EPS
    );
}

#[test]
fn full_turns_with_p() {
    let tp = path("G0 X10\nG2 I-10 P3 F60\n", &stage_units());
    assert_relative_eq!(
        tp.arc_length() - 10.0,
        3.0 * 2.0 * PI * 10.0,
        max_relative = 1e-5
    );
}

#[test]
fn r_form_small_and_large_arcs() {
    // R > 0: the quarter arc around the origin.
    let tp = path("G0 X10 Y0\nG3 X0 Y10 R10 F60\n", &stage_units());
    assert_relative_eq!(tp.arc_length() - 10.0, 5.0 * PI, max_relative = 1e-5);
    // R < 0: the three-quarter arc around (10, 10), through (20, 10) and (10, 20).
    let tp = path("G0 X10 Y0\nG3 X0 Y10 R-10 F60\n", &stage_units());
    assert_relative_eq!(tp.arc_length() - 10.0, 15.0 * PI, max_relative = 1e-5);
    let (_, hi) = tp.bounding_box();
    assert_relative_eq!(hi.x, 20.0, epsilon = 1e-3);
    assert_relative_eq!(hi.y, 20.0, epsilon = 1e-3);
    let arc = Toolpath {
        segments: tp.segments[1..].to_vec(),
        ..tp.clone()
    };
    assert!(max_radial_error(&arc, [10.0, 10.0], 10.0, 5000) <= 1e-4);
}

#[test]
fn clockwise_and_planes_follow_linuxcnc() {
    // G2 from (10,0) around the origin to (0,-10): a quarter, clockwise in XY.
    let tp = path("G0 X10\nG2 X0 Y-10 I-10 F60\n", &stage_units());
    assert_relative_eq!(tp.arc_length() - 10.0, 5.0 * PI, max_relative = 1e-5);
    // G18 (Z then X): G3 from z=10 to x=10 is a quarter counter-clockwise in (z, x), so the
    // arc stays in x ≥ 0, z ≥ 0.
    let tp = path("G18 G0 Z10\nG3 X10 Z0 I0 K-10 F60\n", &stage_units());
    assert_relative_eq!(tp.arc_length() - 10.0, 5.0 * PI, max_relative = 1e-5);
    let (lo, _) = tp.bounding_box();
    assert!(lo.x >= -1e-9 && lo.z >= -1e-9, "{lo}");
    // G19 (Y then Z): G3 from y=10 to z=10 stays in y, z ≥ 0.
    let tp = path("G19 G0 Y10\nG3 Y0 Z10 J-10 K0 F60\n", &stage_units());
    let (lo, _) = tp.bounding_box();
    assert!(lo.y >= -1e-9 && lo.z >= -1e-9, "{lo}");
    assert_relative_eq!(tp.arc_length() - 10.0, 5.0 * PI, max_relative = 1e-5);
}

#[test]
fn helix_height_is_linear_in_angle() {
    let opts = stage_units();
    let tp = path("G0 X10\nG2 X10 Y0 I-10 Z4 P2 F60\n", &opts);
    assert_relative_eq!(
        end(&tp),
        Vector3::new(10.0, 0.0, 4.0),
        epsilon = ENDPOINT_EPS
    );
    // Sample: unwrap the clockwise angle and compare z with 4·angle/(4π).
    let arc = &tp.segments[1..];
    let mut angle = 0.0;
    let mut prev = 0.0_f64;
    let n = 20_000;
    let (u0, u1) = (arc[0].u_start, tp.length());
    let mut worst = 0.0_f64;
    for i in 0..=n {
        let p = tp.position(u0 + (u1 - u0) * i as f64 / n as f64);
        let a = -p.y.atan2(p.x);
        let mut d = a - prev;
        if d < -PI {
            d += 2.0 * PI;
        }
        if d > PI {
            d -= 2.0 * PI;
        }
        if i > 0 {
            angle += d;
        }
        prev = a;
        let dz = p.z - 4.0 * angle / (4.0 * PI);
        let dr = p.x.hypot(p.y) - 10.0;
        worst = worst.max(dz.hypot(dr));
    }
    assert!(worst <= opts.arc_tolerance, "helix error {worst}");
    assert_relative_eq!(angle, 4.0 * PI, epsilon = 1e-6);
}

fn bezier(b: [[f64; 2]; 4], t: f64) -> Vector3<f64> {
    let s = 1.0 - t;
    let w = [s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t];
    let x: f64 = (0..4).map(|i| w[i] * b[i][0]).sum();
    let y: f64 = (0..4).map(|i| w[i] * b[i][1]).sum();
    Vector3::new(x, y, 0.0)
}

#[test]
fn g5_is_the_bezier_closed_form() {
    let tp = path("G5 X10 Y0 I3 J4 P-3 Q4 F60\n", &stage_units());
    assert_eq!(tp.segments.len(), 1);
    let seg = &tp.segments[0];
    let b = [[0.0, 0.0], [3.0, 4.0], [7.0, 4.0], [10.0, 0.0]];
    for i in 0..=20 {
        let t = i as f64 / 20.0;
        // The cubic is the Bézier on t = s / len.
        let got = seg.curve.position(t * seg.curve.len);
        assert_relative_eq!(got, bezier(b, t), epsilon = 1e-12);
    }
}

#[test]
fn chained_g5_continues_the_tangent() {
    let tp = path(
        "G5 X10 Y0 I3 J4 P-3 Q4 F60\nG5 X20 Y0 P-3 Q-4\n",
        &stage_units(),
    );
    assert_eq!(tp.segments.len(), 2);
    let kinds: Vec<_> = tp.rest_points.iter().map(|r| r.kind).collect();
    assert_eq!(
        kinds,
        vec![RestKind::Start, RestKind::End],
        "no corner at the joint"
    );
    let seg = &tp.segments[1];
    let b = [[10.0, 0.0], [13.0, -4.0], [17.0, -4.0], [20.0, 0.0]];
    let got = seg.curve.position(0.5 * seg.curve.len);
    assert_relative_eq!(got, bezier(b, 0.5), epsilon = 1e-12);
}

#[test]
fn g5_1_is_the_quadratic_exactly() {
    let tp = path("G5.1 X10 Y0 I4 J6 F60\n", &stage_units());
    let seg = &tp.segments[0];
    for i in 0..=20 {
        let t = i as f64 / 20.0;
        let s = 1.0 - t;
        let want = Vector3::new(2.0 * s * t * 4.0 + t * t * 10.0, 2.0 * s * t * 6.0, 0.0);
        assert_relative_eq!(seg.curve.position(t * seg.curve.len), want, epsilon = 1e-12);
    }
}

#[test]
fn lines_are_exact_and_feed_is_per_second() {
    let tp = path("G1 X3 Y4 F120\n", &stage_units());
    assert_eq!(tp.segments.len(), 1);
    assert_eq!(tp.length(), 5.0);
    assert_eq!(tp.segments[0].meta.feed_cap, 2.0);
    let tp = path("G0 X3 Y4\n", &stage_units());
    assert_eq!(tp.segments[0].meta.feed_cap, f64::INFINITY);
}
