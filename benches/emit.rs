//! Setpoint emission throughput (rows per second), one core:
//! - `writer/csv`, `writer/bin`: the writers alone on precomputed rows `t,x,y,z` into a sink;
//! - `pipeline/csv`, `pipeline/bin`: sampling a trajectory (time-table inversion, chain rule
//!   on the toolpath) plus writing, into a sink.
//!
//! Run briefly: `cargo bench --bench emit -- --warm-up-time 1 --measurement-time 3`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use nanofeed::emit::{self, Column, Format};
use nanofeed::path::{BlendMode, MotionKind, SegmentMeta, ToolpathBuilder};
use nanofeed::trajectory::Section;
use nanofeed::trajectory::closed_form::Trapezoid;
use nanofeed::units::LengthUnit;
use std::hint::black_box;
use std::sync::atomic::AtomicBool;

const ROWS: usize = 100_000;
const PERIOD_S: f64 = 5e-5;

fn rows() -> Vec<[f64; 4]> {
    (0..ROWS)
        .map(|k| {
            let t = k as f64 * PERIOD_S;
            let x = 50.0 + 40.0 * (t * 7.0).sin();
            [t, x, 100.0 - x * 0.7, 0.0]
        })
        .collect()
}

fn writers(c: &mut Criterion) {
    let data = rows();
    let mut g = c.benchmark_group("writer");
    g.throughput(Throughput::Elements(ROWS as u64));
    for format in [Format::Csv, Format::Bin] {
        g.bench_function(format!("{format:?}").to_lowercase(), |b| {
            b.iter(|| {
                let mut sink = emit::sink(format, std::io::sink());
                sink.header(&Column::with_extras(&[]), PERIOD_S, ROWS as u64)
                    .unwrap();
                for r in &data {
                    sink.row(black_box(r)).unwrap();
                }
                sink.finish().unwrap();
            })
        });
    }
    g.finish();
}

fn pipeline(c: &mut Criterion) {
    let meta = SegmentMeta {
        line: 2,
        kind: MotionKind::Linear,
        feed_cap: f64::INFINITY,
        blend: BlendMode::ExactPath,
    };
    let (p0, p1) = (Vector3::new(10.0, 10.0, 0.0), Vector3::new(90.0, 90.0, 0.0));
    let mut b = ToolpathBuilder::new(LengthUnit::Um, p0);
    b.push_line(p0, p1, meta);
    let toolpath = b.finish(2);
    let len = toolpath.length();
    // Slow enough for ~100k samples.
    let profile = Trapezoid {
        u0: 0.0,
        u1: len,
        a: 2.0e5,
        v: len / (ROWS as f64 * PERIOD_S),
    };
    // Velocity/acceleration limits only: a trapezoid's acceleration steps are within them.
    let text = std::fs::read_to_string("programs/stage-va.toml").unwrap();
    let stage = nanofeed::stage::Stage::from_toml("stage-va.toml", &text).unwrap();
    assert_eq!(stage.period_s(), PERIOD_S);
    let plan = nanofeed::pipeline::verify_sections(
        vec![Section::Move(Box::new(profile))],
        toolpath,
        &stage,
    )
    .unwrap();
    let n = plan.trajectory().sample_count(PERIOD_S);
    let cancel = AtomicBool::new(false);
    let columns = Column::with_extras(&[]);
    let mut g = c.benchmark_group("pipeline");
    g.throughput(Throughput::Elements(n));
    for format in [Format::Csv, Format::Bin] {
        g.bench_function(format!("{format:?}").to_lowercase(), |bch| {
            bch.iter(|| {
                let mut sink = emit::sink(format, std::io::sink());
                emit::emit(&plan, &columns, &mut *sink, &cancel, &mut |_, _| {}).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, writers, pipeline);
criterion_main!(benches);
