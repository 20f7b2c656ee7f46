//! The random-path suite: seeded programs (polylines with random corners and lengths down to
//! 1 nm and near-collinear runs, arcs in every plane and sense, G5/G5.1 chains, point lists
//! with clustered and duplicated points) on every stage file in programs/ and on random stages
//! (each limit drawn over 6 orders of magnitude, with and without piezo), each case through the
//! library pipeline: plan → emit (binary) → `check_stream`, 30 % of them streamed batch by
//! batch (1–3 sections a batch, `pipeline::stream`). A plan is either refused with an
//! error or its file passes the independent check, and the pipeline's own check report agrees
//! with the file's, peak for peak. Panics and hangs are counted, and must be 0.
//!
//! `random_paths_quick_slice` runs a few dozen cases; the large run is
//! `RANDOM_PATH_CASES=10000 cargo test --release --test tests random_paths_large -- --ignored
//! --nocapture` (prints the tally; figures in docs/reliability.md).

use nanofeed::check::{CheckReport, check_stream};
use nanofeed::emit::{self, Column, Format};
use nanofeed::pipeline::stream::StreamError;
use nanofeed::pipeline::{self, JobOptions, PlanRecord, Scaling};
use nanofeed::planner::PlannerOptions;
use nanofeed::program::ParseOptions;
use nanofeed::stage::Stage;
use std::fmt::Write as _;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc;
use std::time::Duration;

/// A case still running after this long is counted as a hang (and left behind).
const CASE_TIMEOUT: Duration = Duration::from_secs(120);
/// Relative agreement of a peak in the pipeline's report and in the file's check.
const PEAK_AGREEMENT: f64 = 1e-9;
/// Cases between two progress lines on stderr.
const PROGRESS_EVERY: usize = 10;
/// Share of the cases planned, verified and written batch by batch (1–3 sections a batch)
/// instead of whole; drawn from the seed mixed with `STREAM_SALT`.
const STREAMED_SHARE: f64 = 0.3;
const STREAM_SALT: u64 = 0x5eed_0f5e_c710_0e55;
const STAGE_FILES: [&str; 4] = ["stage-default", "stage-va", "stage-jerk", "stage-full"];

/// splitmix64: a small, well-mixed seeded generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// 10^U(lo, hi).
    fn log(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(self.range(lo, hi))
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// A program in stage units (µm) inside [5, 95]³, and its file name (which picks the parser).
struct Case {
    name: &'static str,
    text: String,
}

fn fmt(x: f64) -> String {
    // G-code has no exponents: fixed notation with enough digits for 1e-6 µm.
    format!("{x:.9}")
}

/// Segment lengths: mostly µm to tens of µm, now and then 1 nm … 1 µm.
fn length(rng: &mut Rng) -> f64 {
    if rng.chance(0.15) {
        rng.log(-3.0, 0.0)
    } else {
        rng.log(0.0, 1.5)
    }
}

fn feed_word(rng: &mut Rng) -> String {
    // F is per minute: 10 … 5000 µm/s.
    format!("F{}", fmt(60.0 * rng.log(1.0, 3.7)))
}

fn polyline(rng: &mut Rng) -> Case {
    let mut p = [rng.range(20.0, 80.0), rng.range(20.0, 80.0)];
    let mut text = format!("G90\nG0 X{} Y{}\n", fmt(p[0]), fmt(p[1]));
    let mut heading = rng.range(0.0, std::f64::consts::TAU);
    let moves = 1 + rng.below(6);
    for i in 0..moves {
        heading += match rng.below(3) {
            0 => rng.log(-7.0, -3.0) * if rng.chance(0.5) { 1.0 } else { -1.0 },
            _ => rng.range(-3.0, 3.0),
        };
        let l = length(rng);
        let mut q = [p[0] + l * heading.cos(), p[1] + l * heading.sin()];
        if q.iter().any(|c| !(5.0..=95.0).contains(c)) {
            heading += std::f64::consts::PI;
            q = [p[0] + l * heading.cos(), p[1] + l * heading.sin()];
        }
        let f = if i == 0 {
            feed_word(rng)
        } else {
            String::new()
        };
        let _ = writeln!(text, "G1 X{} Y{} {f}", fmt(q[0]), fmt(q[1]));
        p = q;
    }
    text.push_str("M2\n");
    Case {
        name: "poly.ngc",
        text,
    }
}

/// Arcs in G17, G18 or G19 (the latter two only when z may move), either sense, IJK centres.
fn arcs(rng: &mut Rng, with_z: bool) -> Case {
    let plane = if with_z { rng.below(3) } else { 0 };
    let (code, a, b, ia, ib) = [
        ("G17", 0, 1, 'I', 'J'),
        ("G18", 2, 0, 'K', 'I'),
        ("G19", 1, 2, 'J', 'K'),
    ][plane];
    let names = ['X', 'Y', 'Z'];
    let mut p = [50.0; 3];
    p[a] = rng.range(40.0, 60.0);
    p[b] = rng.range(40.0, 60.0);
    let mut text = format!(
        "G90 {code}\nG0 X{} Y{} Z{}\n",
        fmt(p[0]),
        fmt(p[1]),
        if with_z { fmt(p[2]) } else { "0".into() }
    );
    if !with_z {
        p[2] = 0.0;
    }
    let mut first = true;
    for _ in 0..1 + rng.below(3) {
        let r = rng.log(-0.5, 1.2);
        let from = rng.range(0.0, std::f64::consts::TAU);
        let centre = [p[a] - r * from.cos(), p[b] - r * from.sin()];
        let sweep = rng.range(0.05, 6.0);
        let sense = if rng.chance(0.5) { "G2" } else { "G3" };
        let to = if sense == "G3" {
            from + sweep
        } else {
            from - sweep
        };
        let end = [centre[0] + r * to.cos(), centre[1] + r * to.sin()];
        let f = if first { feed_word(rng) } else { String::new() };
        first = false;
        let _ = writeln!(
            text,
            "{sense} {}{} {}{} {ia}{} {ib}{} {f}",
            names[a],
            fmt(end[0]),
            names[b],
            fmt(end[1]),
            fmt(centre[0] - p[a]),
            fmt(centre[1] - p[b])
        );
        p[a] = end[0];
        p[b] = end[1];
    }
    text.push_str("M2\n");
    Case {
        name: "arcs.ngc",
        text,
    }
}

/// G5 cubic (I J first control offset, P Q second control offset from the end) and G5.1
/// quadratic chains in XY.
fn splines(rng: &mut Rng) -> Case {
    let mut p = [rng.range(30.0, 70.0), rng.range(30.0, 70.0)];
    let mut text = format!("G90 G17\nG0 X{} Y{}\n", fmt(p[0]), fmt(p[1]));
    let mut first = true;
    for _ in 0..1 + rng.below(4) {
        let q = [
            (p[0] + rng.range(-15.0, 15.0)).clamp(10.0, 90.0),
            (p[1] + rng.range(-15.0, 15.0)).clamp(10.0, 90.0),
        ];
        let c = |rng: &mut Rng| fmt(rng.range(-4.0, 4.0));
        let f = if first { feed_word(rng) } else { String::new() };
        first = false;
        let line = if rng.chance(0.6) {
            format!(
                "G5 I{} J{} P{} Q{} X{} Y{} {f}",
                c(rng),
                c(rng),
                c(rng),
                c(rng),
                fmt(q[0]),
                fmt(q[1])
            )
        } else {
            format!(
                "G5.1 I{} J{} X{} Y{} {f}",
                c(rng),
                c(rng),
                fmt(q[0]),
                fmt(q[1])
            )
        };
        text.push_str(&line);
        text.push('\n');
        p = q;
    }
    text.push_str("M2\n");
    Case {
        name: "g5.ngc",
        text,
    }
}

/// A spline-path point list with clusters (steps of 1 nm … 10 nm) and duplicated points.
fn points(rng: &mut Rng) -> Case {
    let mut text = String::from("@units um\n");
    if rng.chance(0.3) {
        text.push_str("@curve closed\n");
    }
    let mut p = [rng.range(30.0, 70.0), rng.range(30.0, 70.0)];
    for _ in 0..3 + rng.below(12) {
        let _ = writeln!(text, "{} {}", fmt(p[0]), fmt(p[1]));
        if rng.chance(0.08) {
            let _ = writeln!(text, "{} {}", fmt(p[0]), fmt(p[1]));
        }
        let step = if rng.chance(0.2) {
            rng.log(-3.0, -2.0)
        } else {
            rng.range(1.0, 10.0)
        };
        let a = rng.range(0.0, std::f64::consts::TAU);
        p = [
            (p[0] + step * a.cos()).clamp(10.0, 90.0),
            (p[1] + step * a.sin()).clamp(10.0, 90.0),
        ];
    }
    Case {
        name: "points.txt",
        text,
    }
}

/// A stage with x, y (and z when `with_z`) over [0, 100] µm at 20 kHz; each limit the built-in
/// one times 10^U(−3, 3); jerk, jounce, crackle and a feed cap each present at random; piezo on
/// half of them.
fn random_stage(rng: &mut Rng, with_z: bool) -> (String, Stage) {
    let mut text = String::from("units = \"um\"\nsample_rate_hz = 20000\n");
    if rng.chance(0.3) {
        let _ = writeln!(text, "feed = {:e}", 3000.0 * rng.log(-3.0, 0.0));
    }
    let piezo = rng.chance(0.5);
    let axes: &[&str] = if with_z {
        &["x", "y", "z"]
    } else {
        &["x", "y"]
    };
    for axis in axes {
        let _ = writeln!(text, "[axes.{axis}]\ntravel = [0.0, 100.0]");
        let base = [3000.0, 2.0e5, 5.0e7, 2.0e11, 1.0e15];
        let names = ["velocity", "acceleration", "jerk", "jounce", "crackle"];
        let highest = 2 + rng.below(4);
        for (order, (name, limit)) in names.iter().zip(base).enumerate() {
            if order < highest {
                let _ = writeln!(text, "{name} = {:e}", limit * rng.log(-3.0, 3.0));
            }
        }
        if piezo {
            let _ = writeln!(
                text,
                "[axes.{axis}.piezo]\nmoving_mass_kg = {:e}\nflexure_stiffness_n_per_m = 1.0e6\n\
                 damping_n_s_per_m = 15.0\nblocked_force_n = 1000.0\nfree_stroke_um = 120.0\n\
                 preload_n = 20.0",
                rng.log(-2.0, 0.0)
            );
        }
    }
    let stage = Stage::from_toml("random.toml", &text).expect("random stages are valid");
    (text, stage)
}

fn file_stage(name: &str) -> Stage {
    let text = std::fs::read_to_string(format!("programs/{name}.toml")).unwrap();
    Stage::from_toml(name, &text).unwrap()
}

/// What one case came to.
#[derive(Debug)]
enum Outcome {
    Planned {
        max_utilisation: f64,
        ratio: Option<f64>,
        streamed: bool,
    },
    Refused(String),
    /// The file failed the independent check, or the reports disagree: a bug.
    Violation(String),
}

fn run_case(seed: u64) -> Outcome {
    let mut rng = Rng(seed);
    let with_z = rng.chance(0.3);
    let (stage_text, stage) = if rng.chance(0.5) {
        let name = STAGE_FILES[rng.below(STAGE_FILES.len())];
        (name.to_string(), file_stage(name))
    } else {
        random_stage(&mut rng, with_z)
    };
    let case = match rng.below(4) {
        0 => polyline(&mut rng),
        1 => arcs(&mut rng, stage.axes[2].is_some()),
        2 => splines(&mut rng),
        _ => points(&mut rng),
    };
    let options = JobOptions {
        parse: ParseOptions {
            program_in_stage_units: true,
            ..ParseOptions::default()
        },
        scaling: Scaling::AsWritten,
        ..JobOptions::default()
    };
    // Drawn apart from the case, so that a seed's program and stage stay what they were.
    let mut side = Rng(seed ^ STREAM_SALT);
    let streamed = side.chance(STREAMED_SHARE).then(|| 1 + side.below(3));
    let emitted = match streamed {
        None => emit_whole(&case, &stage, &options),
        Some(batch) => emit_streamed(&case, &stage, &options, batch),
    };
    let Emitted {
        bytes,
        planned,
        duration_s,
        optimal_s,
    } = match emitted {
        Ok(e) => e,
        Err(outcome) => return outcome,
    };
    let report = match check_stream("random.bin", Box::new(bytes.as_slice()), &stage, None) {
        Ok(r) => r,
        Err(e) => return Outcome::Violation(format!("the emitted file is unreadable: {e}")),
    };
    let describe = || {
        format!(
            "seed {seed}, {}:\n{}\nstage {stage_text}",
            case.name, case.text
        )
    };
    if !report.ok {
        return Outcome::Violation(format!("{}\n{}", describe(), report.table("um")));
    }
    if let Some(d) = disagreement(&planned, &report) {
        return Outcome::Violation(format!("{}\n{d}", describe()));
    }
    let max_utilisation = report
        .rows
        .iter()
        .filter(|r| r.quantity.time_order().is_some())
        .filter_map(|r| r.utilisation)
        .fold(0.0, f64::max);
    let ratio = (optimal_s.is_finite() && optimal_s > 0.0).then(|| duration_s / optimal_s);
    Outcome::Planned {
        max_utilisation,
        ratio,
        streamed: streamed.is_some(),
    }
}

/// A case's binary file and what the pipeline said of it.
struct Emitted {
    bytes: Vec<u8>,
    planned: CheckReport,
    duration_s: f64,
    optimal_s: f64,
}

fn emit_whole(case: &Case, stage: &Stage, options: &JobOptions) -> Result<Emitted, Outcome> {
    let plan = pipeline::plan_program(case.name, &case.text, stage, options)
        .map_err(|e| Outcome::Refused(e.to_string()))?;
    let mut bytes = Vec::new();
    {
        let mut sink = emit::sink(Format::Bin, &mut bytes);
        let columns = Column::with_extras(&[]);
        let cancel = AtomicBool::new(false);
        emit::emit(&plan, &columns, &mut *sink, &cancel, &mut |_, _| {})
            .map_err(|e| Outcome::Violation(format!("emission failed: {e}")))?;
    }
    Ok(Emitted {
        bytes,
        planned: plan.check_report().clone(),
        duration_s: plan.duration_s(),
        optimal_s: plan.plan().optimal_s,
    })
}

/// The case planned, verified and written `batch` sections at a time (`pipeline::stream`).
fn emit_streamed(
    case: &Case,
    stage: &Stage,
    options: &JobOptions,
    batch: usize,
) -> Result<Emitted, Outcome> {
    let (toolpath, warnings) = pipeline::program_toolpath(case.name, &case.text, stage, options)
        .map_err(|e| Outcome::Refused(e.to_string()))?;
    let planner = PlannerOptions {
        batch_sections: batch,
        ..options.planner.clone()
    };
    let mut file = std::io::Cursor::new(Vec::new());
    let cancel = AtomicBool::new(false);
    let streamed = {
        let mut sink = emit::sink(Format::Bin, &mut file);
        let (streamed, summary) = emit::emit_streamed(
            &toolpath,
            stage,
            (&planner, options.max_samples, warnings),
            (&Column::with_extras(&[]), &mut *sink),
            (&cancel, &mut |_, _| {}),
        )
        .map_err(|e| match e {
            StreamError::Job(e) => Outcome::Refused(e.to_string()),
            StreamError::Sink(e) => Outcome::Violation(format!("emission failed: {e}")),
        })?;
        if summary.samples != streamed.sample_count() {
            return Err(Outcome::Violation(format!(
                "{} rows written, the stream counted {}",
                summary.samples,
                streamed.sample_count()
            )));
        }
        streamed
    };
    let rows = streamed.sample_count();
    emit::bin::set_count(&mut file, rows).map_err(|e| Outcome::Violation(e.to_string()))?;
    Ok(Emitted {
        bytes: file.into_inner(),
        planned: streamed.check_report().clone(),
        duration_s: streamed.duration_s(),
        optimal_s: streamed.plan().optimal_s,
    })
}

/// The first row whose peak differs between the pipeline's report and the file's check.
fn disagreement(planned: &CheckReport, file: &CheckReport) -> Option<String> {
    for b in &planned.rows {
        let Some(a) = file
            .rows
            .iter()
            .find(|a| a.axis == b.axis && a.quantity == b.quantity)
        else {
            return Some(format!(
                "row {} {} missing from the file's check",
                b.axis, b.quantity
            ));
        };
        if (a.peak - b.peak).abs() > PEAK_AGREEMENT * a.peak.abs().max(1.0) {
            return Some(format!("{a:?} vs {b:?}"));
        }
    }
    None
}

#[derive(Debug, Default)]
struct Tally {
    cases: usize,
    planned: usize,
    /// Of the planned, how many were streamed batch by batch.
    streamed: usize,
    refused: usize,
    violations: Vec<String>,
    panics: Vec<u64>,
    hangs: Vec<u64>,
    worst_utilisation: f64,
    worst_utilisation_seed: u64,
    worst_ratio: f64,
    worst_ratio_seed: u64,
    refusals: std::collections::BTreeMap<String, usize>,
}

impl Tally {
    fn summary(&self) -> String {
        let mut s = format!(
            "{} cases: {} planned ({} streamed), {} refused with an error, {} violations, {} \
             panics, {} hangs; worst utilisation {:.6} (seed {}), worst time/optimum {:.4} \
             (seed {})\nrefusals:",
            self.cases,
            self.planned,
            self.streamed,
            self.refused,
            self.violations.len(),
            self.panics.len(),
            self.hangs.len(),
            self.worst_utilisation,
            self.worst_utilisation_seed,
            self.worst_ratio,
            self.worst_ratio_seed
        );
        for (what, n) in &self.refusals {
            let _ = write!(s, "\n  {n:6} {what}");
        }
        for v in self.violations.iter().take(3) {
            let _ = write!(s, "\nviolation: {v}");
        }
        let _ = write!(
            s,
            "\npanics (seeds): {:?}\nhangs (seeds): {:?}",
            self.panics, self.hangs
        );
        s
    }
}

/// The kind of a refusal: its message with numbers and locations blanked.
fn refusal_kind(message: &str) -> String {
    let first = message
        .lines()
        .find(|l| l.contains("error") || !l.trim().is_empty());
    let text: String = first
        .unwrap_or("")
        .chars()
        .map(|c| if c.is_ascii_digit() { '#' } else { c })
        .collect();
    text.chars().take(110).collect()
}

/// Runs cases `first .. first + n` on a worker thread each, with a timeout.
fn run_cases(first: u64, n: u64) -> Tally {
    let mut tally = Tally::default();
    for seed in first..first + n {
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let result = std::panic::catch_unwind(|| run_case(seed));
            let _ = tx.send(result);
        });
        tally.cases += 1;
        if tally.cases.is_multiple_of(PROGRESS_EVERY) {
            eprintln!("{}", tally.summary().lines().next().unwrap_or(""));
        }
        match rx.recv_timeout(CASE_TIMEOUT) {
            Err(_) => {
                eprintln!("seed {seed}: still running after {CASE_TIMEOUT:?}, counted as a hang");
                tally.hangs.push(seed);
            }
            Ok(Err(_)) => {
                eprintln!("seed {seed}: panicked");
                tally.panics.push(seed);
            }
            Ok(Ok(Outcome::Refused(message))) => {
                assert!(!message.trim().is_empty(), "seed {seed}: empty error");
                tally.refused += 1;
                *tally.refusals.entry(refusal_kind(&message)).or_default() += 1;
            }
            Ok(Ok(Outcome::Violation(v))) => tally.violations.push(v),
            Ok(Ok(Outcome::Planned {
                max_utilisation,
                ratio,
                streamed,
            })) => {
                tally.streamed += usize::from(streamed);
                if max_utilisation > tally.worst_utilisation {
                    tally.worst_utilisation_seed = seed;
                }
                tally.planned += 1;
                tally.worst_utilisation = tally.worst_utilisation.max(max_utilisation);
                if let Some(r) = ratio.filter(|&r| r > tally.worst_ratio) {
                    tally.worst_ratio = r;
                    tally.worst_ratio_seed = seed;
                }
            }
        }
    }
    tally
}

fn assert_clean(tally: &Tally) {
    println!("{}", tally.summary());
    assert!(tally.violations.is_empty(), "{}", tally.summary());
    assert!(tally.panics.is_empty(), "{}", tally.summary());
    assert!(tally.hangs.is_empty(), "{}", tally.summary());
    assert!(tally.worst_utilisation <= 1.0 + 1e-6, "{}", tally.summary());
}

#[test]
fn random_paths_quick_slice() {
    let tally = run_cases(1, crate::util::cases(8) as u64);
    assert_clean(&tally);
    assert!(tally.planned > 0, "nothing planned: {}", tally.summary());
}

#[test]
#[ignore = "the large run (≥ 10⁴ cases, minutes to hours): RANDOM_PATH_CASES=N, --release"]
fn random_paths_large() {
    let n = std::env::var("RANDOM_PATH_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000);
    let first = std::env::var("RANDOM_PATH_FIRST")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1_000_000);
    let tally = run_cases(first, n);
    assert_clean(&tally);
}
