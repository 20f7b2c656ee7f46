//! Jerk and higher limits on curves: every limit holds at the servo samples, the time stays
//! above the velocity/acceleration optimum, and the sampled-joint term is respected.

use crate::planner_support;

use nanofeed::planner::{PlannerOptions, plan};
use nanofeed::stage::Stage;
use planner_support::*;

fn jerk_case(name: &str, tp: &nanofeed::path::Toolpath, st: &Stage, knots: usize) -> f64 {
    let options = PlannerOptions {
        knots: Some(knots),
        ..PlannerOptions::default()
    };
    let p = plan(tp, st, &options).expect("plan");
    let ratio = p.duration_s / p.optimal_s;
    eprintln!(
        "{name}: {:.6} s, v/a optimum {:.6} s, ratio {:.4}, scans {}, planning {:.2} s, repairs {:?}",
        p.duration_s,
        p.optimal_s,
        ratio,
        p.scans.len(),
        p.planning_s,
        p.repairs
    );
    assert!(ratio >= 1.0, "{name}: below the lower bound");
    assert!(servo_max_utilisation(tp, &p, st) <= 1.0 + 1e-9);
    ratio
}

/// On a C2 circle the jerk limit (5e7 µm/s³) binds only in the start and stop ramps:
/// about a/j = 4 ms (≈ 4.6 %) over the v/a optimum; the heuristic stays within 5.5 %.
#[test]
fn c2_circle_with_jerk() {
    let st = stage(
        [Some(3000.0), Some(2.0e5), Some(5.0e7), None, None],
        20_000.0,
    );
    let ratio = jerk_case(
        "C2 circle, jerk",
        &c2_circle(v3(50.0, 50.0), 30.0, 32),
        &st,
        256,
    );
    assert!(ratio <= 1.055, "ratio {ratio}");
}

/// The airfoil with a jerk limit: the leading edge (radius ≈ 1.3 µm) is jerk-bound.
#[test]
fn airfoil_with_jerk() {
    let st = stage(
        [Some(3000.0), Some(2.0e5), Some(5.0e7), None, None],
        20_000.0,
    );
    let ratio = jerk_case("airfoil, jerk", &airfoil(80.0, 24), &st, 1024);
    assert!(ratio <= 1.3, "ratio {ratio}");
}

/// The built-in stage (jerk, jounce, crackle, piezo envelope; m = 5/4): the sampled-joint
/// check makes the jerk jumps at the spline joints bind; the plan is still verified.
#[test]
fn builtin_stage_on_a_c2_circle() {
    let st = Stage::builtin_default();
    jerk_case(
        "C2 circle, built-in stage",
        &c2_circle(v3(50.0, 50.0), 30.0, 32),
        &st,
        256,
    );
}
