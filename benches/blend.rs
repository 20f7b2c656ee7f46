//! Corner blending and G1 smoothing in the reader (corners per second):
//! - `blend/zigzag_2k_corners`: a 2,000-leg G1 zigzag (G21, 0–7 mm, sharp corners) read
//!   in the default continuous mode: every corner blended at the default 100 nm;
//! - `blend/zigzag_exact`: the same program with `exact` (no blending): the reader's own
//!   share, to subtract from the above;
//! - `smooth/polyline_2k`: a 2,000-vertex G1 polyline (a spiral, vertices ~1.4 µm apart)
//!   under `G64 P0.00003 Q0.00003` (30 nm): smoothed into runs.
//!
//! Run briefly: `cargo bench --bench blend -- --quick`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nanofeed::program::{ParseOptions, parse_program};
use std::fmt::Write;
use std::hint::black_box;

const CORNERS: usize = 2_000;

/// `legs` G1 moves between y = 1 and 6 mm, stepping 0.6 mm in x and wrapping inside 0–7 mm
/// (continuous mode: LinuxCNC's default, no G61), as issue #29's 50,000-line zigzag.
fn zigzag(legs: usize) -> String {
    let mut s = String::from("G21 G90 F600\nG0 X0.5 Y1.0\n");
    for k in 1..=legs {
        let x = 0.5 + 0.6 * (k % 10) as f64 + 0.05 * ((k / 10) % 3) as f64;
        let y = if k % 2 == 1 { 6.0 } else { 1.0 };
        writeln!(s, "G1 X{x:.4} Y{y:.4}").unwrap();
    }
    s.push_str("M2\n");
    s
}

/// A G1 polyline of `vertices` points on a spiral (r 5 → 40 µm, 20 turns), smoothed at 30 nm.
fn spiral(vertices: usize) -> String {
    let mut s = String::from("G21 G90 G64 P0.00003 Q0.00003 F600\n");
    for k in 0..=vertices {
        let f = k as f64 / vertices as f64;
        let (r, th) = (0.005 + 0.035 * f, std::f64::consts::TAU * 20.0 * f);
        writeln!(
            s,
            "G1 X{:.6} Y{:.6}",
            0.05 + r * th.cos(),
            0.05 + r * th.sin()
        )
        .unwrap();
    }
    s.push_str("M2\n");
    s
}

fn bench(c: &mut Criterion) {
    let zz = zigzag(CORNERS);
    let blended = ParseOptions::default();
    let exact = ParseOptions {
        exact: true,
        ..ParseOptions::default()
    };
    let mut g = c.benchmark_group("blend");
    g.sample_size(10);
    g.throughput(Throughput::Elements(CORNERS as u64));
    g.bench_function("zigzag_2k_corners", |b| {
        b.iter(|| parse_program("zigzag.ngc", black_box(&zz), &blended).unwrap())
    });
    g.bench_function("zigzag_exact", |b| {
        b.iter(|| parse_program("zigzag.ngc", black_box(&zz), &exact).unwrap())
    });
    g.finish();
    let poly = spiral(CORNERS);
    let mut g = c.benchmark_group("smooth");
    g.sample_size(10);
    g.throughput(Throughput::Elements(CORNERS as u64));
    g.bench_function("polyline_2k", |b| {
        b.iter(|| parse_program("spiral.ngc", black_box(&poly), &blended).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
