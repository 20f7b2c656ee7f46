//! The planner on representative sections of real CAM output, on the built-in stage (jerk,
//! jounce, crackle, piezo): `planner::plan` of one small program, its references and the knot
//! search with the planner's own dense check (the servo-rate verification is
//! `cargo bench --bench verification`):
//! - `search/line_5um`: one straight rest-to-rest move of 5 µm (a jscut-sized G1);
//! - `search/line_600nm`: one of 0.6 µm (the short moves of G1 spirals);
//! - `search/arc_quarter_30um`: a quarter circle of radius 30 µm (one cubic), rest to rest;
//! - `search/blended_run_12`: 12 G1 legs of 8 µm from the origin (a staircase) blended at the
//!   default 100 nm: one section through 11 corners;
//! - `search/corners_12`: the same legs with exact stops (G61): 12 sections, seeded from
//!   each other.
//!
//! Run briefly: `cargo bench --bench search -- --quick`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use nanofeed::path::{BlendMode, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
use nanofeed::planner::{PlannerOptions, plan};
use nanofeed::stage::Stage;
use nanofeed::units::LengthUnit;
use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;
use support::{staircase, toolpath_um};

mod support;

fn meta(kind: MotionKind) -> SegmentMeta {
    SegmentMeta {
        line: 1,
        kind,
        feed_cap: f64::INFINITY,
        blend: BlendMode::ExactPath,
    }
}

/// One straight move from (20, 20) µm by (dx, dy), rest to rest.
fn line(dx: f64, dy: f64) -> Toolpath {
    let p0 = Vector3::new(20.0, 20.0, 0.0);
    let mut b = ToolpathBuilder::new(LengthUnit::Um, p0);
    b.push_line(p0, p0 + Vector3::new(dx, dy, 0.0), meta(MotionKind::Linear));
    b.finish(1)
}

/// A quarter circle of radius `r` about (50, 50) µm as one cubic Bézier, rest to rest.
fn quarter_arc(r: f64) -> Toolpath {
    let at = |t: f64| Vector3::new(50.0 + r * t.cos(), 50.0 + r * t.sin(), 0.0);
    let tangent = |t: f64| Vector3::new(-t.sin(), t.cos(), 0.0);
    let k = 4.0 / 3.0 * (FRAC_PI_2 / 4.0).tan() * r;
    let mut b = ToolpathBuilder::new(LengthUnit::Um, at(0.0));
    let ctrl = [
        at(0.0),
        at(0.0) + tangent(0.0) * k,
        at(FRAC_PI_2) - tangent(FRAC_PI_2) * k,
        at(FRAC_PI_2),
    ];
    b.push_bezier(ctrl, meta(MotionKind::Arc));
    b.finish(1)
}

fn bench(c: &mut Criterion) {
    let stage = Stage::builtin_default();
    let options = PlannerOptions {
        record_scans: false,
        ..PlannerOptions::default()
    };
    let cases = [
        ("line_5um", line(4.0, 3.0)),
        ("line_600nm", line(0.6, 0.0)),
        ("arc_quarter_30um", quarter_arc(30.0)),
        ("blended_run_12", toolpath_um(&staircase("G64"))),
        ("corners_12", toolpath_um(&staircase("G61"))),
    ];
    let mut g = c.benchmark_group("search");
    g.sample_size(10);
    for (name, tp) in cases {
        g.bench_function(name, |b| {
            b.iter(|| plan(black_box(&tp), &stage, &options).unwrap().duration_s)
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
