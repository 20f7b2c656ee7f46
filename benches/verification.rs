//! Verification: the servo-rate check of a planned program (every servo sample t = k·T taken
//! exactly as the emitter takes it, run through the independent checker, repaired or refused:
//! `pipeline::verify_sections`) and the final check of the written file (`nanofeed check`:
//! `check::check_stream` on the binary setpoints), on the built-in stage (every limit up to
//! crackle, piezo envelope), in samples per second:
//! - `verification/servo_check`: 12 G1 legs of 8 µm with exact stops, planned once per
//!   sample (the planning is set-up, not measured), then verified;
//! - `verification/check_file`: `check` of the same plan's binary file, in memory.
//!
//! Run briefly: `cargo bench --bench verification -- --quick`.

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use nanofeed::emit::{self, Column, Format};
use nanofeed::pipeline::verify_sections;
use nanofeed::planner::{PlannerOptions, plan};
use nanofeed::stage::Stage;
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use support::{staircase, toolpath_um};

mod support;

fn bench(c: &mut Criterion) {
    let stage = Stage::builtin_default();
    let tp = toolpath_um(&staircase("G61"));
    let options = PlannerOptions {
        record_scans: false,
        ..PlannerOptions::default()
    };
    let planned = || plan(&tp, &stage, &options).unwrap().sections;
    let verified = verify_sections(planned(), tp.clone(), &stage).unwrap();
    let samples = verified.trajectory().sample_count(verified.period_s());
    let mut file = Vec::new();
    {
        let mut sink = emit::sink(Format::Bin, &mut file);
        let cancel = AtomicBool::new(false);
        emit::emit(
            &verified,
            &Column::with_extras(&[]),
            &mut *sink,
            &cancel,
            &mut |_, _| {},
        )
        .unwrap();
    }
    let mut g = c.benchmark_group("verification");
    g.sample_size(10);
    g.throughput(Throughput::Elements(samples));
    g.bench_function("servo_check", |b| {
        b.iter_batched(
            || (planned(), tp.clone()),
            |(sections, tp)| verify_sections(sections, tp, &stage).unwrap(),
            BatchSize::PerIteration,
        )
    });
    g.bench_function("check_file", |b| {
        b.iter(|| {
            let input = Box::new(std::io::Cursor::new(black_box(file.as_slice())));
            nanofeed::check::check_stream("corners.bin", input, &stage, None).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
