//! Continuity of the toolpath to the order the stage's limits need: exact arcs (one piece per
//! arc, every derivative analytic; internal joints between arcs of a circle continuous in all
//! of P' … P⁽⁵⁾) and the C4 quintic spline of point lists (P' … P'''' continuous at every knot
//! in u, checked both from the pieces' one-sided derivatives and by finite differences of the
//! toolpath's own positions), against the cubic spline whose P''' jumps.

use nalgebra::Vector3;
use nanofeed::path::Toolpath;
use nanofeed::program::{ParseOptions, parse_program};
use std::f64::consts::TAU;

fn parse(name: &str, src: &str) -> Toolpath {
    let opts = ParseOptions {
        program_in_stage_units: true,
        ..ParseOptions::default()
    };
    parse_program(name, src, &opts)
        .unwrap_or_else(|d| panic!("{d}"))
        .toolpath
}

/// Largest relative jump of P⁽ᵏ⁾ (k = 1…`order`) over the joints of `tp`, each order scaled
/// by the larger one-sided magnitude (or `floor` for near-zero derivatives).
fn worst_joint_jump(tp: &Toolpath, order: usize, floor: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 1..tp.segments.len() {
        let u = tp.segments[i].u_start;
        let (l, r) = (tp.sample_in(i - 1, u).d, tp.sample_in(i, u).d);
        for k in 1..=order {
            let scale = l[k].norm().max(r[k].norm()).max(floor.powi(k as i32 - 1));
            worst = worst.max((l[k] - r[k]).norm() / scale);
        }
    }
    worst
}

#[test]
fn a_circle_of_quarter_arcs_has_no_derivative_jumps() {
    let src =
        "G61\nG0 X80 Y50\nG2 X50 Y20 I-30 F210\nG2 X20 Y50 J30\nG2 X50 Y80 I30\nG2 X80 Y50 J-30\n";
    let tp = parse("c.ngc", src);
    assert_eq!(tp.segments.len(), 5, "one piece per arc");
    // Joints 2..4 are arc–arc; the first is the line–arc corner (a rest point).
    let arcs = Toolpath {
        segments: tp.segments[1..].to_vec(),
        ..tp.clone()
    };
    let jump = worst_joint_jump(&arcs, 5, 1.0 / 30.0);
    assert!(jump < 1e-12, "relative jump {jump}");
    // Curvature 1/R, exact arc length.
    let d = tp.sample(tp.segments[2].u_start + 3.0).d;
    assert!((d[2].norm() - 1.0 / 30.0).abs() < 1e-14);
    assert!((d[1].norm() - 1.0).abs() < 1e-14);
    let circle: f64 = tp.segments[1..].iter().map(|s| s.curve.len).sum();
    assert!((circle - TAU * 30.0).abs() < 1e-12);
}

#[test]
fn helix_and_spiral_derivatives_match_finite_differences() {
    // A helix of 2 turns plus a spiral (end radius 0.1 % off, LinuxCNC's tolerance).
    let src = "G61\nG0 X80 Y50\nG3 X80 Y50 Z5 I-30 P2 F60\nG3 X50 Y80.03 I-30\n";
    let tp = parse("h.ngc", src);
    let helix = &tp.segments[1];
    let pitch = 5.0 / (2.0 * TAU);
    assert!((helix.curve.len - 2.0 * TAU * (30.0f64.powi(2) + pitch * pitch).sqrt()).abs() < 1e-10);
    let h = 1e-3;
    for seg in &tp.segments[1..] {
        for f in [0.1, 0.5, 0.9] {
            let s = f * seg.curve.len;
            let d = seg.curve.derivatives(s);
            for k in 0..5 {
                let fd =
                    (seg.curve.derivatives(s + h)[k] - seg.curve.derivatives(s - h)[k]) / (2.0 * h);
                let scale = d[k + 1].norm().max(30f64.powi(-(k as i32)));
                assert!(
                    (fd - d[k + 1]).norm() < 1e-5 * scale,
                    "order {} at {f}",
                    k + 1
                );
            }
        }
    }
    let end = tp.segments.last().unwrap().curve.end();
    assert!((end - Vector3::new(50.0, 80.03, 5.0)).norm() < 1e-9);
}

fn ring_points(degree: u32) -> String {
    let mut src = format!("@curve closed\n@degree {degree}\n");
    for k in 0..40 {
        let a = TAU * k as f64 / 40.0;
        // Uneven spacing and a non-circular shape.
        let r = 30.0 + 6.0 * (3.0 * a).cos();
        let a = a + 0.05 * (2.0 * a).sin();
        src += &format!("{:.9} {:.9}\n", 50.0 + r * a.cos(), 50.0 + r * a.sin());
    }
    src
}

#[test]
fn quintic_spline_is_c4_in_u_and_the_cubic_is_not() {
    let quintic = parse("r.txt", &ring_points(5));
    let jump = worst_joint_jump(&quintic, 4, 0.05);
    assert!(jump < 1e-8, "quintic relative jump {jump}");
    let cubic = parse("r.txt", &ring_points(3));
    assert!(worst_joint_jump(&cubic, 2, 0.05) < 1e-8);
    assert!(
        worst_joint_jump(&cubic, 3, 0.05) > 1e-3,
        "the cubic's P''' jumps"
    );
}

/// Largest change of the third central difference of positions over a 4h stencil, centred on
/// the knots (`at_knots`) or on the middles of the pieces. Where P''' is continuous both are
/// ≈ 4h·|P''''|; where it jumps the knots' are O(|ΔP'''|). Only positions are used (no
/// derivative formulas of the pieces).
fn third_difference_change(tp: &Toolpath, h: f64, at_knots: bool) -> f64 {
    let d3 = |u: f64| {
        let p = |k: f64| tp.position(u + k * h);
        (p(1.5) - p(0.5) * 3.0 + p(-0.5) * 3.0 - p(-1.5)) / h.powi(3)
    };
    let mut worst: f64 = 0.0;
    for seg in &tp.segments[2..tp.segments.len() - 2] {
        let u = if at_knots {
            seg.u_start
        } else {
            seg.u_start + 0.5 * seg.curve.len
        };
        worst = worst.max((d3(u - 2.0 * h) - d3(u + 2.0 * h)).norm());
    }
    worst
}

#[test]
fn finite_differences_see_no_third_derivative_jump_on_the_quintic() {
    let h = 0.05;
    let ratio = |degree| {
        let tp = parse("r.txt", &ring_points(degree));
        third_difference_change(&tp, h, true) / third_difference_change(&tp, h, false)
    };
    // Smooth through the knots: no more change there than inside the pieces (factor 2 for
    // the variation of P'''' along the curve).
    let quintic = ratio(5);
    assert!(quintic < 2.0, "quintic {quintic}");
    let cubic = ratio(3);
    assert!(cubic > 10.0, "cubic {cubic}: its P''' jumps at knots");
}

#[test]
fn quintic_interpolates_every_point() {
    let src = ring_points(5);
    let tp = parse("r.txt", &src);
    let pts: Vec<Vector3<f64>> = src
        .lines()
        .filter(|l| !l.starts_with('@'))
        .map(|l| {
            let v: Vec<f64> = l.split(' ').map(|x| x.parse().unwrap()).collect();
            Vector3::new(v[0], v[1], 0.0)
        })
        .collect();
    for (seg, p) in tp.segments.iter().zip(&pts) {
        assert!((seg.curve.start() - p).norm() < 1e-9);
    }
    assert_eq!(
        tp.rest_points.len(),
        2,
        "closed periodic: no rest at the seam"
    );
}

/// Measurement for docs/design.md ("The spline degree") (`cargo test --test tests spline_degree_measurements --
/// --ignored --nocapture`): for every point-list program, the largest distance between the
/// quintic and the cubic spline, and each one's largest distance from the polyline through
/// the points (ringing shows as the quintic exceeding the cubic there).
#[test]
#[ignore = "measurement, prints a table"]
fn spline_degree_measurements() {
    use nanofeed::check::deviation::PathDistance;
    use nanofeed::path::ToolpathBuilder;
    let mut names: Vec<_> = std::fs::read_dir("programs")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "txt" || e == "csv"))
        .collect();
    names.sort();
    println!(
        "| program | max quintic–cubic distance | cubic from polyline | quintic from polyline |"
    );
    for path in names {
        let text = std::fs::read_to_string(&path).unwrap();
        let with = |d: u32| {
            let src = format!("@degree {d}\n{text}");
            let opts = ParseOptions::default();
            parse_program(path.to_str().unwrap(), &src, &opts)
                .unwrap()
                .toolpath
        };
        let (q, c) = (with(5), with(3));
        let mut poly = ToolpathBuilder::new(q.unit, q.origin);
        for s in &c.segments {
            poly.push_line(s.curve.start(), s.curve.end(), s.meta);
        }
        let poly = poly.finish(1);
        let far = |a: &Toolpath, b: &Toolpath| {
            let mut d = PathDistance::new(b);
            let mut worst: f64 = 0.0;
            for s in &a.segments {
                for i in 0..=32 {
                    worst = worst.max(d.distance(s.curve.position(s.curve.len * i as f64 / 32.0)));
                }
            }
            worst
        };
        println!(
            "| {} | {:.3e} | {:.3e} | {:.3e} |",
            path.file_name().unwrap().to_string_lossy(),
            far(&q, &c),
            far(&c, &poly),
            far(&q, &poly)
        );
    }
}
