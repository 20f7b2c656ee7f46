//! nanofeed against TOPP-RA on the same path (`programs/lissajous.txt`, one closed C2 spline
//! section of 610 µm) under the same velocity/acceleration limits (`programs/stage-va.toml`).
//!
//! `cargo bench --bench toppra -- --warm-up-time 1 --measurement-time 5`
//!
//! Before the timed groups it prints, once, each method's traverse time relative to the
//! converged optimum (nanofeed's reference on a 4·10⁵-interval grid): the accuracy at which the
//! timings are compared. TOPP-RA (Python `toppra`, seidel solver, collocation) runs through
//! `benches/toppra_path.py` when `python3 -c "import toppra"` works; otherwise the stored
//! measurement below is printed with its provenance. `NANOFEED_BENCH_LARGE=1` adds 100k knots.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nanofeed::constraints::for_stage;
use nanofeed::path::Toolpath;
use nanofeed::pipeline::{JobOptions, program_toolpath};
use nanofeed::planner::{PlannerOptions, plan};
use nanofeed::reference;
use nanofeed::stage::Stage;
use std::hint::black_box;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

/// TOPP-RA 0.6.10 on this path (seidel, collocation, CPU seconds best of 3; measured
/// 2026-12-15 on the shared 2-core machine with `benches/toppra_path.py`): grid → (time
/// relative to the converged optimum − 1, CPU s). Printed when toppra is not installed.
const STORED_TOPPRA: [(usize, f64, f64); 3] = [
    (1_000, 3.08e-4, 0.0184),
    (10_000, 3.72e-6, 0.177),
    (100_000, 7.0e-8, 1.84),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn setup() -> (Toolpath, Stage) {
    let stage_src = std::fs::read_to_string(root().join("programs/stage-va.toml")).unwrap();
    let stage = Stage::from_toml("stage-va.toml", &stage_src).unwrap();
    // The paper's C2 cubic (the stored TOPP-RA measurement and toppra_path.py use its pieces).
    let src = std::fs::read_to_string(root().join("programs/lissajous.txt")).unwrap();
    let src = format!("@degree 3\n{src}");
    let (tp, _) = program_toolpath("lissajous.txt", &src, &stage, &JobOptions::default()).unwrap();
    (tp, stage)
}

fn section(tp: &Toolpath) -> (f64, f64) {
    tp.sections()[0]
}

/// The toolpath's cubic pieces and the limits as the JSON `toppra_path.py` reads.
fn path_json(tp: &Toolpath, stage: &Stage) -> String {
    let pieces: Vec<String> = tp
        .segments
        .iter()
        .map(|s| {
            let cubic = s
                .curve
                .as_cubic()
                .expect("a cubic spline's pieces are cubic");
            let c: Vec<String> = cubic
                .c
                .iter()
                .map(|v| format!("[{},{},{}]", v[0], v[1], v[2]))
                .collect();
            format!(
                "{{\"u0\":{},\"len\":{},\"c\":[{}]}}",
                s.u_start,
                s.curve.len,
                c.join(",")
            )
        })
        .collect();
    let ax = |k: usize| stage.axes[k].as_ref().unwrap();
    format!(
        "{{\"pieces\":[{}],\"v\":[{},{}],\"a\":[{},{}]}}",
        pieces.join(","),
        ax(0).velocity,
        ax(1).velocity,
        ax(0).acceleration,
        ax(1).acceleration
    )
}

fn toppra_rows(tp: &Toolpath, stage: &Stage) -> Option<Vec<(usize, f64, f64)>> {
    let ok = Command::new("python3")
        .args(["-c", "import toppra"])
        .output()
        .ok()?;
    if !ok.status.success() {
        return None;
    }
    let dir = std::env::temp_dir().join(format!("nanofeed-toppra-{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let file = dir.join("path.json");
    std::fs::write(&file, path_json(tp, stage)).ok()?;
    let out = Command::new("python3")
        .arg(root().join("benches/toppra_path.py"))
        .arg(&file)
        .args(["1000", "10000", "100000"])
        .output()
        .ok()?;
    let _ = std::fs::remove_dir_all(&dir);
    let text = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<(usize, f64, f64)> = text
        .lines()
        .filter_map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).ok()?;
            Some((
                v["grid"].as_u64()? as usize,
                v["duration_s"].as_f64()?,
                v["cpu_s"].as_f64()?,
            ))
        })
        .collect();
    (!rows.is_empty()).then_some(rows)
}

fn knot_counts() -> Vec<usize> {
    let mut k = vec![1_000, 10_000];
    if std::env::var_os("NANOFEED_BENCH_LARGE").is_some() {
        k.push(100_000);
    }
    k
}

/// One untimed pass: each method's time relative to the converged optimum, and its CPU time.
fn print_accuracy(tp: &Toolpath, stage: &Stage) {
    let cons = for_stage(stage);
    let (a, b) = section(tp);
    let converged = reference::optimal(tp, (a, b), &cons, (b - a) / 4.0e5).duration_s();
    println!("converged optimum (reference, 4e5 intervals): {converged:.9} s");
    for n in [1_000.0, 10_000.0, 100_000.0] {
        let t0 = Instant::now();
        let t = reference::optimal(tp, (a, b), &cons, (b - a) / n).duration_s();
        println!(
            "nanofeed reference  grid {n:>7}: {:+.2e} relative, {:.4} s",
            t / converged - 1.0,
            t0.elapsed().as_secs_f64()
        );
    }
    for knots in knot_counts() {
        let options = PlannerOptions {
            knots: Some(knots),
            ..PlannerOptions::default()
        };
        let t0 = Instant::now();
        let p = plan(tp, stage, &options).expect("plan");
        println!(
            "nanofeed heuristic knots {knots:>6}: {:+.2e} relative, {:.3} s (reference {:.3} s, search {:.3} s)",
            p.duration_s / converged - 1.0,
            t0.elapsed().as_secs_f64(),
            p.phases.reference_s,
            p.phases.search_s
        );
    }
    match toppra_rows(tp, stage) {
        Some(rows) => {
            for (n, t, cpu) in rows {
                println!(
                    "TOPP-RA (measured now) grid {n:>7}: {:+.2e} relative, {cpu:.4} s",
                    t / converged - 1.0
                );
            }
        }
        None => {
            println!(
                "TOPP-RA not available (python3 with toppra); stored measurement (toppra 0.6.10, 2026-12-15):"
            );
            for (n, rel, cpu) in STORED_TOPPRA {
                println!("TOPP-RA (stored)      grid {n:>7}: {rel:+.2e} relative, {cpu:.4} s");
            }
        }
    }
}

fn bench(c: &mut Criterion) {
    let (tp, stage) = setup();
    print_accuracy(&tp, &stage);
    let mut group = c.benchmark_group("lissajous_va");
    group.sample_size(10);
    for knots in knot_counts() {
        let options = PlannerOptions {
            knots: Some(knots),
            ..PlannerOptions::default()
        };
        group.bench_with_input(BenchmarkId::new("heuristic", knots), &knots, |b, _| {
            b.iter(|| black_box(plan(&tp, &stage, &options).expect("plan").duration_s))
        });
    }
    let cons = for_stage(&stage);
    let (a, b) = section(&tp);
    for n in [1_000usize, 10_000, 100_000] {
        group.bench_with_input(BenchmarkId::new("reference", n), &n, |bch, &n| {
            bch.iter(|| {
                black_box(reference::optimal(&tp, (a, b), &cons, (b - a) / n as f64).duration_s())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
