//! G-code interpreter throughput on loop-generated programs (executed blocks per second):
//! - `loop/moves`: 250 000 iterations of `while`, a G1 with expressions, a setting and
//!   `endwhile` (10⁶ executed blocks, 250 000 segments);
//! - `loop/settings`: 10⁶ iterations of a parameter setting (3·10⁶ blocks, no motion);
//! - `loop/calls`: 200 000 subroutine calls with an argument.
//!
//! Run briefly: `cargo bench --bench interpreter -- --warm-up-time 1 --measurement-time 3`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nanofeed::program::{ParseOptions, parse_program};
use std::hint::black_box;

const MOVES: &str = "G21 F600\n#1 = 0\no1 while [#1 LT 250000]\n  \
    G1 X[#1 MOD 100 * 0.01] Y[FIX[#1 / 100] * 0.01 + [#1 MOD 2] * 0.005]\n  \
    #1 = [#1 + 1]\no1 endwhile\nM2\n";
const SETTINGS: &str =
    "#1 = 0\no1 while [#1 LT 1000000]\n  #1 = [#1 + 1]\no1 endwhile\nG21 G1 X#1 F1\nM2\n";
const CALLS: &str = "o<f> sub\n#2 = [#1 + 1]\no<f> endsub\n#1 = 0\n\
    o1 while [#1 LT 200000]\n  o<f> call [#1]\n  #1 = [#1 + 1]\no1 endwhile\nG21 G1 X1 F1\nM2\n";

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("loop");
    group.sample_size(10);
    for (name, src, blocks) in [
        ("moves", MOVES, 1_000_000u64),
        ("settings", SETTINGS, 3_000_000),
        ("calls", CALLS, 1_200_000),
    ] {
        group.throughput(Throughput::Elements(blocks));
        group.bench_function(name, |b| {
            b.iter(|| parse_program("loop.ngc", black_box(src), &ParseOptions::default()).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
