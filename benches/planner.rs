//! Planning time of the heuristic for 1k, 10k and 100k knots, with and without a jerk limit,
//! on one smooth closed section (a Lissajous figure, C2 in u, 610 µm). Run briefly:
//! `cargo bench --bench planner -- --warm-up-time 1 --measurement-time 3` (the 100k cases take
//! tens of seconds per iteration; filter them out with a name pattern if needed).
//!
//! `program_size`: the same figure traced 1 and 10 times (`NANOFEED_BENCH_LARGE=1`: also 100)
//! as one section, 1,000 knots per lap, velocity/acceleration limits: the cost of a program
//! that grows at a fixed knot density. Each case prints its time per lap once.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use nanofeed::path::{BlendMode, Cubic, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
use nanofeed::planner::{PlannerOptions, plan};
use nanofeed::stage::{Axis, Stage};
use nanofeed::units::LengthUnit;
use std::hint::black_box;

/// Closed interpolating cubic spline (chord-length parameter kept per piece: C2 in u), traced
/// `laps` times.
fn lissajous(points: usize, laps: usize) -> Toolpath {
    let p: Vec<Vector3<f64>> = (0..points)
        .map(|k| {
            let th = std::f64::consts::TAU * k as f64 / points as f64;
            Vector3::new(
                50.0 + 40.0 * (3.0 * th).sin(),
                50.0 + 40.0 * (2.0 * th + std::f64::consts::FRAC_PI_4).sin(),
                0.0,
            )
        })
        .collect();
    let n = p.len();
    let h: Vec<f64> = (0..n).map(|i| (p[(i + 1) % n] - p[i]).norm()).collect();
    let mut d = vec![Vector3::zeros(); n];
    for _ in 0..400 {
        for i in 0..n {
            let (im, ip) = ((i + n - 1) % n, (i + 1) % n);
            let (h0, h1) = (h[im], h[i]);
            let rhs = ((p[i] - p[im]) * (h1 / h0) + (p[ip] - p[i]) * (h0 / h1)) * 3.0;
            d[i] = (rhs - d[im] * h1 - d[ip] * h0) / (2.0 * (h0 + h1));
        }
    }
    let meta = SegmentMeta {
        line: 1,
        kind: MotionKind::Spline,
        feed_cap: f64::INFINITY,
        blend: BlendMode::ExactPath,
    };
    let mut b = ToolpathBuilder::new(LengthUnit::Um, p[0]);
    for i in (0..laps).flat_map(|_| 0..n) {
        let ip = (i + 1) % n;
        let (p0, p1, d0, d1, hi) = (p[i], p[ip], d[i], d[ip], h[i]);
        let c2 = (3.0 * (p1 - p0) / hi - 2.0 * d0 - d1) / hi;
        let c3 = (2.0 * (p0 - p1) / hi + d0 + d1) / (hi * hi);
        b.push(
            Some(Cubic {
                c: [p0, d0, c2, c3],
                len: hi,
            }),
            meta,
        );
    }
    b.finish(1)
}

fn stage(jerk: Option<f64>) -> Stage {
    let axis = Axis {
        travel: [0.0, 100.0],
        velocity: 3000.0,
        acceleration: 2.0e5,
        jerk,
        jounce: None,
        crackle: None,
        piezo: None,
        control: None,
    };
    Stage {
        units: LengthUnit::Um,
        sample_rate_hz: 20_000.0,
        feed: None,
        blend_tolerance: None,
        axes: [Some(axis.clone()), Some(axis), None],
        extra_axes: None,
        homes: Default::default(),
        tool: Default::default(),
    }
}

fn bench(c: &mut Criterion) {
    let tp = lissajous(96, 1);
    let mut group = c.benchmark_group("plan_lissajous");
    group.sample_size(10);
    for (label, jerk) in [("va", None), ("jerk", Some(5.0e7))] {
        let st = stage(jerk);
        for knots in [1_000usize, 10_000, 100_000] {
            let options = PlannerOptions {
                knots: Some(knots),
                ..PlannerOptions::default()
            };
            group.bench_with_input(BenchmarkId::new(label, knots), &knots, |b, _| {
                b.iter(|| black_box(plan(&tp, &st, &options).expect("plan").duration_s))
            });
        }
    }
    group.finish();
}

fn program_size(c: &mut Criterion) {
    let st = stage(None);
    let mut laps = vec![1usize, 10];
    if std::env::var_os("NANOFEED_BENCH_LARGE").is_some() {
        laps.push(100);
    }
    let mut group = c.benchmark_group("program_size");
    group.sample_size(10);
    for n in laps {
        let tp = lissajous(96, n);
        let options = PlannerOptions {
            knots: Some(1_000 * n),
            ..PlannerOptions::default()
        };
        let p = plan(&tp, &st, &options).expect("plan");
        println!(
            "program_size/{n}: {:.9} s per lap ({} knots; optimum {:.9} s per lap)",
            p.duration_s / n as f64,
            p.knot_count,
            p.optimal_s / n as f64
        );
        group.bench_with_input(BenchmarkId::new("laps", n), &n, |b, _| {
            b.iter(|| black_box(plan(&tp, &st, &options).expect("plan").duration_s))
        });
    }
    group.finish();
}

criterion_group!(benches, bench, program_size);
criterion_main!(benches);
