//! Compact sections (`Section::Compact`: a profile kept as its source, its time table rebuilt
//! whenever it is sampled) play exactly as the same profiles kept whole: the same times, the
//! same samples bit for bit, through the servo check's repair, and a planned program whose
//! sections are compact emits the same file as when they are not.

use nalgebra::Vector3;
use nanofeed::emit::{self, Column, Format};
use nanofeed::path::{BlendMode, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
use nanofeed::pipeline::{self, JobOptions, VerifiedPlan};
use nanofeed::planner::PlannerOptions;
use nanofeed::program::ParseOptions;
use nanofeed::stage::Stage;
use nanofeed::trajectory::closed_form::Trapezoid;
use nanofeed::trajectory::{Profile, ProfileSource, Section, Trajectory};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// A closed-form profile handed out by a source, as the planner hands out its B-splines.
struct TrapezoidSource(Trapezoid);

impl ProfileSource for TrapezoidSource {
    fn build(&self) -> Box<dyn Profile> {
        Box::new(self.0)
    }
    fn u_range(&self) -> (f64, f64) {
        (self.0.u0, self.0.u1)
    }
}

fn trapezoids() -> Vec<Trapezoid> {
    vec![
        Trapezoid {
            u0: 0.0,
            u1: 40.0,
            a: 1.0e5,
            v: 1500.0,
        },
        Trapezoid {
            u0: 40.0,
            u1: 100.0,
            a: 3.0e5,
            v: 2500.0,
        },
    ]
}

/// The moves of `trapezoids` with a dwell between them, whole or compact.
fn sections(compact: bool) -> Vec<Section> {
    let mut out = Vec::new();
    for (k, p) in trapezoids().into_iter().enumerate() {
        if k > 0 {
            out.push(Section::Hold {
                u: p.u0,
                duration_s: 1.3e-3,
            });
        }
        out.push(if compact {
            Section::Compact(Arc::new(TrapezoidSource(p)))
        } else {
            Section::Move(Box::new(p))
        });
    }
    out
}

#[test]
fn compact_sections_play_the_same_times_and_samples() {
    let whole = Trajectory::new(sections(false));
    let compact = Trajectory::new(sections(true));
    assert_eq!(whole.duration_s(), compact.duration_s());
    // Rest to rest with a cruise: L/v + v/a per move, plus the dwell.
    let exact: f64 = trapezoids()
        .iter()
        .map(|p| (p.u1 - p.u0) / p.v + p.v / p.a)
        .sum();
    assert!((compact.duration_s() / (exact + 1.3e-3) - 1.0).abs() < 1e-12);
    let period_s = 1e-5;
    let mut count = 0;
    for (a, b) in whole.samples(period_s).zip(compact.samples(period_s)) {
        assert_eq!(a.0, b.0);
        assert_eq!(a.1, b.1, "u at t = {}", a.0);
        assert_eq!(a.2.0, b.2.0, "motion at t = {}", a.0);
        count += 1;
    }
    assert_eq!(count, compact.sample_count(period_s));
    for k in 0..=100 {
        let t = compact.duration_s() * k as f64 / 100.0;
        assert_eq!(whole.at_time(t).0, compact.at_time(t).0, "at_time({t})");
    }
    // A time-scaled copy too (the servo check's repair plays one).
    let factors = [1.7, 1.0, 1.25];
    let (ws, cs) = (whole.time_scaled(&factors), compact.time_scaled(&factors));
    assert_eq!(ws.duration_s(), cs.duration_s());
    assert!(ws.samples(period_s).eq(cs.samples(period_s)));
}

fn line_100um() -> Toolpath {
    let meta = SegmentMeta {
        line: 2,
        kind: MotionKind::Linear,
        feed_cap: f64::INFINITY,
        blend: BlendMode::ExactPath,
    };
    let (p0, p1) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(100.0, 0.0, 0.0));
    let mut b = ToolpathBuilder::new(nanofeed::units::LengthUnit::Um, p0);
    b.push_line(p0, p1, meta);
    b.finish(2)
}

fn emit_bytes(plan: &VerifiedPlan) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut sink = emit::sink(Format::Bin, &mut out);
        let cancel = AtomicBool::new(false);
        let columns = Column::with_extras(&[Column::Vx, Column::Ax, Column::Jx]);
        emit::emit(plan, &columns, &mut *sink, &cancel, &mut |_, _| {}).unwrap();
    }
    out
}

/// A profile twice as fast as the v/a stage allows (3000 µm/s) is slowed by the servo
/// check, compact or whole, to the same trajectory and file.
#[test]
fn compact_sections_are_repaired_like_whole_ones() {
    let text = std::fs::read_to_string("programs/stage-va.toml").unwrap();
    let stage = Stage::from_toml("stage-va.toml", &text).unwrap();
    let fast = |compact: bool| {
        let p = Trapezoid {
            u0: 0.0,
            u1: 100.0,
            a: 1.0e5,
            v: 6000.0,
        };
        let section = if compact {
            Section::Compact(Arc::new(TrapezoidSource(p)))
        } else {
            Section::Move(Box::new(p))
        };
        pipeline::verify_sections(vec![section], line_100um(), &stage).unwrap()
    };
    let (whole, compact) = (fast(false), fast(true));
    assert!(!compact.repairs().is_empty(), "the profile exceeds v");
    assert_eq!(whole.repairs(), compact.repairs());
    assert_eq!(whole.duration_s(), compact.duration_s());
    assert!(compact.check_report().ok);
    assert_eq!(emit_bytes(&whole), emit_bytes(&compact));
}

/// 30 G61 moves (each its own section) and a dwell.
fn polyline() -> String {
    let mut s = String::from("G21 G90 G61 F600\nG0 X0.05 Y0.05\n");
    let (mut x, mut y) = (50.0f64, 50.0f64);
    for k in 0..30 {
        let angle = (13.0 * k as f64).to_radians();
        x += (0.3 + 0.1 * (k % 4) as f64) * angle.cos();
        y += (0.3 + 0.1 * (k % 4) as f64) * angle.sin();
        s.push_str(&format!("G1 X{:.7} Y{:.7}\n", x / 1000.0, y / 1000.0));
        if k == 12 {
            s.push_str("G4 P0.002\n");
        }
    }
    s.push_str("M2\n");
    s
}

#[test]
fn a_program_planned_compact_emits_the_same_file() {
    let options = |compact_above_sections: usize| JobOptions {
        parse: ParseOptions {
            exact: true,
            ..Default::default()
        },
        planner: PlannerOptions {
            compact_above_sections,
            record_scans: false,
            ..PlannerOptions::default()
        },
        ..Default::default()
    };
    let stage = Stage::builtin_default();
    // Above the bound the planner hands out compact sections, below it whole ones.
    let kinds = |bound: usize| {
        let o = options(bound);
        let (toolpath, _) =
            pipeline::program_toolpath("poly.ngc", &polyline(), &stage, &o).unwrap();
        let p = nanofeed::planner::plan(&toolpath, &stage, &o.planner).unwrap();
        let compact = p
            .sections
            .iter()
            .filter(|s| matches!(s, Section::Compact(_)));
        let moves = p
            .sections
            .iter()
            .filter(|s| !matches!(s, Section::Hold { .. }));
        (compact.count(), moves.count())
    };
    let (_, moves) = kinds(usize::MAX);
    assert!(moves >= 30, "{moves} sections");
    assert_eq!(kinds(0), (moves, moves));
    assert_eq!(kinds(moves), (0, moves));
    let plan = |bound: usize| {
        pipeline::plan_program("poly.ngc", &polyline(), &stage, &options(bound)).expect("plan")
    };
    let (whole, compact) = (plan(usize::MAX), plan(0));
    assert!(compact.check_report().ok);
    assert_eq!(whole.duration_s(), compact.duration_s());
    assert_eq!(whole.check_report().rows, compact.check_report().rows);
    assert_eq!(emit_bytes(&whole), emit_bytes(&compact));
    assert!(emit_bytes(&compact).len() > 1000);
}
