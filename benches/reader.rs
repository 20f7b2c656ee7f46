//! Reading a program (parse + interpret into the toolpath), on generated CAM-like text, without
//! blending (`exact`: every corner stops) so that the reader alone is measured (blending and
//! smoothing: `cargo bench --bench blend`):
//! - `reader/cam_20k_lines`: 20,000 lines as a CAM post writes them (N numbers, comments,
//!   G0 lifts, G1 runs with modal feeds, G2/G3 arcs), mm, in lines per second;
//! - `reader/points_20k`: a spline-path point list of 20,000 points (the quintic
//!   interpolation included), in points per second.
//!
//! Run briefly: `cargo bench --bench reader -- --quick`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nanofeed::program::{ParseOptions, parse_program};
use std::fmt::Write;
use std::hint::black_box;

const LINES: usize = 20_000;

/// A CAM-like G-code program of `lines` lines inside 0–0.09 mm.
fn cam_program(lines: usize) -> String {
    let mut s = String::from("%\n(generated CAM-like program)\nG21 G90 G17 G94\nG0 X0.01 Y0.01\n");
    let mut n = 0;
    let mut k = 0usize;
    while n < lines {
        // A spiral inwards (r 35 → 5 µm): no two consecutive points alike.
        let (t, r) = (k as f64 * 0.013, 0.035 - 0.03 * n as f64 / lines as f64);
        let (x, y) = (0.045 + r * t.cos(), 0.045 + r * t.sin());
        let line = match k % 50 {
            0 => format!("N{n} G0 Z1.0 (lift)"),
            1 => format!("N{n} G0 X{x:.6} Y{y:.6}"),
            2 => format!("N{n} G1 Z-0.1 F120"),
            3 => format!("N{n} G1 X{x:.6} Y{y:.6} F600 ; cut"),
            k if k % 7 == 0 => format!("N{n} G2 X{x:.6} Y{y:.6} R0.004"),
            k if k % 11 == 0 => format!("N{n} G3 X{x:.6} Y{y:.6} R0.004"),
            _ => format!("N{n} G1 X{x:.6} Y{y:.6}"),
        };
        s.push_str(&line);
        s.push('\n');
        n += 1;
        k += 1;
    }
    s.push_str("M2\n%\n");
    s
}

/// A spline-path program of `points` points on a Lissajous figure (µm).
fn point_list(points: usize) -> String {
    let mut s = String::from("@feed 3000\n");
    for k in 0..points {
        let th = std::f64::consts::TAU * k as f64 / points as f64;
        let (x, y) = (
            50.0 + 40.0 * (3.0 * th).sin(),
            50.0 + 40.0 * (2.0 * th).cos(),
        );
        writeln!(s, "{x:.5} {y:.5}").unwrap();
    }
    s
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("reader");
    g.sample_size(10);
    let exact = ParseOptions {
        exact: true,
        ..ParseOptions::default()
    };
    let cam = cam_program(LINES);
    g.throughput(Throughput::Elements(LINES as u64));
    g.bench_function("cam_20k_lines", |b| {
        b.iter(|| parse_program("cam.ngc", black_box(&cam), &exact).unwrap())
    });
    let points = point_list(LINES);
    g.bench_function("points_20k", |b| {
        b.iter(|| parse_program("points.txt", black_box(&points), &exact).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
