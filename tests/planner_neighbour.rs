//! Runs of similar moves start from their predecessor's plan (`planner::neighbour`): a G61
//! polyline of short, slowly turning G1 moves (each its own section) plans within a hair of
//! planning every move cold, in far fewer search trials, and passes the independent check.

use nanofeed::pipeline::{self, JobOptions, VerifiedPlan};
use nanofeed::planner::PlannerOptions;
use nanofeed::program::ParseOptions;
use nanofeed::stage::Stage;

/// `n` G1 moves of 0.4 … 0.8 µm along an arc that turns 3° per move, every joint a stop.
fn polyline(n: usize) -> String {
    let mut s = String::from("G21 G90 G61 F600\nG0 X0.05 Y0.05\n");
    let (mut x, mut y) = (50.0f64, 50.0f64);
    for k in 0..n {
        let len_um = 0.4 + 0.4 * k as f64 / n as f64;
        let angle = (3.0 * k as f64).to_radians();
        x += len_um * angle.cos();
        y += len_um * angle.sin();
        s.push_str(&format!("G1 X{:.7} Y{:.7}\n", x / 1000.0, y / 1000.0));
    }
    s.push_str("M2\n");
    s
}

fn plan(source: &str, neighbour_start: bool) -> VerifiedPlan {
    let options = JobOptions {
        parse: ParseOptions {
            exact: true,
            ..Default::default()
        },
        planner: PlannerOptions {
            neighbour_start,
            ..PlannerOptions::default()
        },
        ..Default::default()
    };
    let stage = Stage::builtin_default();
    let plan = pipeline::plan_program("poly.ngc", source, &stage, &options).expect("plan");
    assert!(plan.check_report().ok, "{:?}", plan.check_report().rows);
    plan
}

/// Every section of the seeded plan is within 1 % of the cold one (and no faster than the
/// v/a optimum), the whole plan within 0.3 %, with at most half the trials.
#[test]
fn similar_moves_start_from_their_predecessor() {
    let source = polyline(24);
    let seeded = plan(&source, true);
    let cold = plan(&source, false);
    let (s, c) = (&seeded.plan().section_stats, &cold.plan().section_stats);
    assert_eq!(s.len(), c.len());
    assert!(s.len() >= 24, "{} sections", s.len());
    for (k, (a, b)) in s.iter().zip(c).enumerate() {
        assert!(a.duration_s >= a.optimal_s, "section {k}: {a:?}");
        let rel = a.duration_s / b.duration_s - 1.0;
        assert!(rel.abs() < 0.01, "section {k}: {rel:+.2e}");
    }
    let total = |p: &VerifiedPlan| {
        p.plan()
            .section_stats
            .iter()
            .map(|x| x.duration_s)
            .sum::<f64>()
    };
    let rel = total(&seeded) / total(&cold) - 1.0;
    assert!(rel < 3e-3, "whole plan {rel:+.2e}");
    let trials = |p: &VerifiedPlan| {
        p.plan()
            .section_stats
            .iter()
            .map(|x| x.trials)
            .sum::<usize>()
    };
    assert!(
        2 * trials(&seeded) <= trials(&cold),
        "{} vs {} trials",
        trials(&seeded),
        trials(&cold)
    );
}
