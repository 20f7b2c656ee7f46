//! Curved paths: the heuristic against the time-optimal reference (no jerk limits), and the
//! servo-rate feasibility of the result.

use crate::planner_support;

use nanofeed::path::Toolpath;
use nanofeed::planner::{PlannerOptions, plan};
use planner_support::*;

const RATE_HZ: f64 = 20_000.0;

fn ratio_case(name: &str, tp: &Toolpath, options: &PlannerOptions, limit_ratio: f64) -> f64 {
    let st = stage([Some(3000.0), Some(2.0e5), None, None, None], RATE_HZ);
    let plan = plan(tp, &st, options).expect("plan");
    let optimal: f64 = tp
        .sections()
        .iter()
        .map(|&s| reference_time(tp, &st, s, 40_000))
        .sum();
    let ratio = plan.duration_s / optimal;
    // the project's reference (`reference::optimal`) agrees with this independent scan
    assert!(
        (plan.optimal_s / optimal - 1.0).abs() < 1e-3,
        "{} vs {optimal}",
        plan.optimal_s
    );
    eprintln!(
        "{name}: heuristic {:.6} s, optimal {:.6} s, ratio {:.5}, knots {}, scans {}, planning {:.3} s, repairs {:?}",
        plan.duration_s,
        optimal,
        ratio,
        plan.knot_count,
        plan.scans.len(),
        plan.planning_s,
        plan.repairs
    );
    assert!(
        ratio >= 1.0 - 1e-4,
        "{name}: below the lower bound: {ratio}"
    );
    assert!(ratio <= limit_ratio, "{name}: ratio {ratio}");
    assert!(servo_max_utilisation(tp, &plan, &st) <= 1.0 + 1e-9);
    ratio
}

#[test]
fn circle_without_jerk() {
    let tp = circle(v3(50.0, 50.0), 30.0, 8);
    ratio_case("circle R30", &tp, &PlannerOptions::default(), 1.003);
}

#[test]
fn lissajous_without_jerk() {
    ratio_case(
        "lissajous",
        &lissajous(96),
        &PlannerOptions::default(),
        1.003,
    );
}

/// The airfoil's sharp leading and trailing edges need fine knots: with 2048 spans the
/// heuristic is within 0.3 % of the optimum (the paper reports 0.44 %; 1024 spans give 0.4 %).
/// The search is a long chain of discrete accept/reject steps, so its end point moves with
/// rounding: retraction factors 1e-7 apart gave ratios from 1.0024 to 1.0033 (measured over
/// twelve). The claim is checked on five of them: each within 0.35 %, the median within 0.3 %.
#[test]
fn airfoil_without_jerk() {
    let mut ratios: Vec<f64> = (-2..=2)
        .map(|k| {
            let options = PlannerOptions {
                knots: Some(2048),
                retract: 0.63 + k as f64 * 1e-7,
                ..PlannerOptions::default()
            };
            ratio_case("airfoil", &airfoil(80.0, 24), &options, 1.0035)
        })
        .collect();
    ratios.sort_by(f64::total_cmp);
    assert!(ratios[2] <= 1.003, "median ratio {}: {ratios:?}", ratios[2]);
}

/// Refining stops where it no longer buys time: on a velocity/acceleration stage a section
/// asked for 10k spans ends on a coarser level (at least the first nested one, 1,250 spans)
/// when a level bought less than the tolerance, within 3× the tolerance of the plan refined all
/// the way (`all_levels`), which ends on exactly the spans asked for; both within the limits.
#[test]
fn refining_stops_where_it_no_longer_buys_time() {
    let st = stage([Some(3000.0), Some(2.0e5), None, None, None], RATE_HZ);
    let tp = lissajous(96);
    let asked = PlannerOptions {
        knots: Some(10_000),
        tolerance: 1e-3,
        ..PlannerOptions::default()
    };
    let all_levels = PlannerOptions {
        all_levels: true,
        ..asked.clone()
    };
    let stopped = plan(&tp, &st, &asked).expect("plan");
    let refined = plan(&tp, &st, &all_levels).expect("plan");
    let (s, r) = (
        stopped.section_stats[0].spans,
        refined.section_stats[0].spans,
    );
    eprintln!(
        "stopped at {s} spans: {:.7} s; all levels ({r} spans): {:.7} s",
        stopped.duration_s, refined.duration_s
    );
    assert_eq!(r, 10_000);
    assert!((1_250..10_000).contains(&s), "stopped at {s} spans");
    assert!(stopped.duration_s <= refined.duration_s * (1.0 + 3.0 * asked.tolerance));
    for p in [&stopped, &refined] {
        assert!(servo_max_utilisation(&tp, p, &st) <= 1.0 + 1e-9);
    }
}
