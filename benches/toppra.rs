//! nanofeed against TOPP-RA on the same path (`programs/lissajous.txt`, one closed C2 spline
//! section of 610 µm) under the same velocity/acceleration limits (`programs/stage-va.toml`).
//!
//! `cargo bench --bench toppra -- --warm-up-time 1 --measurement-time 5`
//!
//! Before the timed groups it prints, once, each method's traverse time relative to the
//! converged optimum (nanofeed's reference on a 4·10⁵-interval grid): the accuracy at which the
//! timings are compared. TOPP-RA (Python `toppra`, seidel solver, both discretisations of the
//! acceleration constraint) runs through `benches/toppra_path.py` when `python3 -c "import
//! toppra"` works; otherwise the stored measurement below is printed with its provenance.
//! 700, 1k and 10k knots run at the default tolerance, 6k and 10k knots also at 10⁻⁶ (matched
//! to TOPP-RA's 10⁵ grid), 320 knots as a coarse plan (tolerance 10⁻³, no window moves, a 4·10³-interval
//! reference; matched to its 10³ grid); `NANOFEED_BENCH_LARGE=1` adds 100k knots, and 10k and
//! 100k knots with every level run (`all_levels`: by default refining stops where a level no
//! longer buys the tolerance, and each line says on how many spans the plan ended).
//!
//! Accuracy means the accuracy of a trajectory within the limits. nanofeed's plans are verified
//! at the servo rate; TOPP-RA checks its grid points only, and its piecewise-constant-ü
//! solution goes over the acceleration limit between them (on this path by 22 % at a 10³ grid).
//! So each TOPP-RA line also gives its largest excess between grid points and its error once
//! made feasible: stretched uniformly by that excess (feasible: velocity and acceleration scale
//! exactly with time), and stretched interval by interval (an optimistic bound on any local
//! repair).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nanofeed::constraints::for_stage;
use nanofeed::path::Toolpath;
use nanofeed::pipeline::{JobOptions, program_toolpath};
use nanofeed::planner::{PlannerOptions, plan};
use nanofeed::reference;
use nanofeed::stage::Stage;
use nanofeed::trajectory::Trajectory;
use std::hint::black_box;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

/// TOPP-RA 0.6.10 on this path (seidel, CPU seconds best of 3; measured 2026-12-21 on the
/// shared 2-core machine with `benches/toppra_path.py`), printed when toppra is not installed:
/// scheme, grid, then relative to the converged optimum − 1: the raw time, its largest excess
/// between grid points, uniformly stretched, locally stretched; CPU s.
const STORED_TOPPRA: [(&str, usize, f64, f64, f64, f64, f64); 6] = [
    (
        "Collocation",
        1_000,
        3.08e-4,
        1.10230,
        1.03e-1,
        2.48e-3,
        0.0189,
    ),
    (
        "Collocation",
        10_000,
        3.72e-6,
        1.00788,
        7.89e-3,
        1.44e-4,
        0.185,
    ),
    (
        "Collocation",
        100_000,
        7.09e-8,
        1.00061,
        6.13e-4,
        1.33e-5,
        1.92,
    ),
    (
        "Interpolation",
        1_000,
        1.54e-3,
        1.00511,
        6.66e-3,
        1.59e-3,
        0.0181,
    ),
    (
        "Interpolation",
        10_000,
        1.56e-4,
        1.00053,
        6.87e-4,
        1.56e-4,
        0.176,
    ),
    (
        "Interpolation",
        100_000,
        1.56e-5,
        1.00001,
        2.22e-5,
        1.56e-5,
        1.91,
    ),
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

/// One TOPP-RA solve as `toppra_path.py` prints it.
struct ToppraRow {
    scheme: String,
    grid: usize,
    duration_s: f64,
    cpu_s: f64,
    excess: f64,
    stretched_s: f64,
    local_s: f64,
}

fn toppra_rows(tp: &Toolpath, stage: &Stage) -> Option<Vec<ToppraRow>> {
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
    let rows: Vec<ToppraRow> = text
        .lines()
        .filter_map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).ok()?;
            let f = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
            Some(ToppraRow {
                scheme: v["scheme"].as_str()?.to_string(),
                grid: v["grid"].as_u64()? as usize,
                duration_s: f("duration_s"),
                cpu_s: f("cpu_s"),
                excess: f("excess"),
                stretched_s: f("stretched_s"),
                local_s: f("local_s"),
            })
        })
        .collect();
    (!rows.is_empty()).then_some(rows)
}

/// One heuristic setting: knots, search tolerance, whether it is a coarse plan (no window
/// moves, a 4·10³-interval reference: `--no-window-moves --reference-intervals 4000`) and
/// whether every level up to the knots runs (`--all-levels`; else refining stops where a level
/// no longer buys the tolerance).
type Config = (usize, f64, bool, bool);

/// The heuristic's settings. 320 knots coarse at tolerance 10⁻³ is the plan matched to
/// TOPP-RA's 10³ grid, 10k knots at tolerance 10⁻⁶ the one matched to its 10⁵ grid (its error
/// within the limits ~2·10⁻⁵). 700 and 6k knots (at 10⁻⁶) are the fewest knots, in steps of 100
/// and 1k, whose plans stay within TOPP-RA's error at its 10⁴ and 10⁵ grids (600 and 5k knots
/// do not: +7.0·10⁻⁴ and +2.4·10⁻⁵).
fn configs() -> Vec<Config> {
    let default = PlannerOptions::default().tolerance;
    let mut k = vec![
        (320, 1e-3, true, false),
        (700, default, false, false),
        (1_000, default, false, false),
        (6_000, 1e-6, false, false),
        (10_000, default, false, false),
        (10_000, 1e-6, false, false),
    ];
    if std::env::var_os("NANOFEED_BENCH_LARGE").is_some() {
        k.push((100_000, default, false, false));
        k.push((10_000, default, false, true));
        k.push((100_000, default, false, true));
    }
    k
}

/// The planner options of one setting.
fn options((knots, tolerance, coarse, all_levels): Config) -> PlannerOptions {
    PlannerOptions {
        knots: Some(knots),
        tolerance,
        all_levels,
        window_moves: !coarse,
        reference_intervals: coarse.then_some(4_000),
        ..PlannerOptions::default()
    }
}

/// The criterion id of one setting: `heuristic/1000`, `heuristic_tol1e-6/10000`,
/// `coarse_tol1e-3/320`, `heuristic_all_levels/100000`.
fn config_id((knots, tolerance, coarse, all_levels): Config) -> BenchmarkId {
    let kind = match (coarse, all_levels) {
        (true, _) => "coarse",
        (false, true) => "heuristic_all_levels",
        (false, false) => "heuristic",
    };
    if tolerance == PlannerOptions::default().tolerance {
        BenchmarkId::new(kind, knots)
    } else {
        BenchmarkId::new(format!("{kind}_tol{tolerance:e}"), knots)
    }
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
    for config in configs() {
        let (knots, tolerance, coarse, all_levels) = config;
        let kind = match (coarse, all_levels) {
            (true, _) => "coarse    ",
            (false, true) => "all levels",
            (false, false) => "heuristic ",
        };
        let t0 = Instant::now();
        let p = plan(tp, stage, &options(config)).expect("plan");
        let elapsed = t0.elapsed().as_secs_f64();
        let (rel, phases, spans) = (
            p.duration_s / converged - 1.0,
            p.phases,
            p.section_stats[0].spans,
        );
        println!(
            "nanofeed {kind} knots {knots:>6} (ended on {:>6} spans) tolerance {tolerance:.0e}: {:+.2e} relative, {elapsed:.3} s (reference {:.3} s, search {:.3} s); largest excess {:.6}x the limits at 16 points per servo period",
            spans,
            rel,
            phases.reference_s,
            phases.search_s,
            largest_excess(tp, &cons, p, stage.period_s() / 16.0)
        );
    }
    match toppra_rows(tp, stage) {
        Some(rows) => {
            for r in rows {
                let rel = |t: f64| t / converged - 1.0;
                print_toppra(
                    "measured now",
                    (&r.scheme, r.grid),
                    [
                        rel(r.duration_s),
                        r.excess,
                        rel(r.stretched_s),
                        rel(r.local_s),
                    ],
                    r.cpu_s,
                );
            }
        }
        None => {
            println!(
                "TOPP-RA not available (python3 with toppra); stored measurement (toppra 0.6.10, 2026-12-21):"
            );
            for (scheme, grid, raw, excess, stretched, local, cpu) in STORED_TOPPRA {
                print_toppra(
                    "stored",
                    (scheme, grid),
                    [raw, excess, stretched, local],
                    cpu,
                );
            }
        }
    }
}

/// The largest excess max(U_v, √U_a) of a plan's trajectory at points `step_s` apart (the same
/// measure as TOPP-RA's between its grid points).
fn largest_excess(
    tp: &Toolpath,
    cons: &[Box<dyn nanofeed::constraints::Constraint>],
    p: nanofeed::planner::Plan,
    step_s: f64,
) -> f64 {
    let traj = Trajectory::new(p.sections);
    let n = (traj.duration_s() / step_s).ceil() as usize;
    (0..=n)
        .map(|k| {
            let (u, m) = traj.at_time(k as f64 * step_s);
            let sample = tp.sample(u);
            cons.iter()
                .filter(|c| c.order() > 0)
                .map(|c| c.utilisation(&sample, &m).powf(1.0 / c.order() as f64))
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

/// One TOPP-RA line: [raw error, excess between grid points, stretched, locally stretched].
fn print_toppra(source: &str, (scheme, grid): (&str, usize), v: [f64; 4], cpu_s: f64) {
    println!(
        "TOPP-RA ({source}) {scheme:<13} grid {grid:>7}: {:+.2e} relative at its grid points, {cpu_s:.4} s; \
         between them {:.5}x the limits; within them: {:+.2e} stretched, {:+.2e} locally (optimistic)",
        v[0], v[1], v[2], v[3]
    );
}

fn bench(c: &mut Criterion) {
    let (tp, stage) = setup();
    print_accuracy(&tp, &stage);
    let mut group = c.benchmark_group("lissajous_va");
    group.sample_size(10);
    for config in configs() {
        let options = options(config);
        group.bench_with_input(config_id(config), &config, |b, _| {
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
