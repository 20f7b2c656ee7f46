//! Property: on random smooth closed paths and random stages the plan exists, every limit holds
//! at every servo-rate sample, and its time is never below the time-optimal lower bound.

use crate::planner_support;

use nanofeed::planner::{PlannerOptions, plan};
use planner_support::*;
use proptest::prelude::*;

fn points() -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec((10.0..90.0f64, 10.0..90.0f64), 4..7)
}

fn limits() -> impl Strategy<Value = [Option<f64>; 5]> {
    (
        500.0..5000.0f64,
        5.0e4..5.0e5f64,
        prop::option::of(1.0e7..2.0e8f64),
        prop::option::of(5.0e10..1.0e12f64),
    )
        .prop_map(|(v, a, j, s)| {
            // a jounce limit only together with a jerk limit (as stage files do in practice)
            let s = if j.is_some() { s } else { None };
            [Some(v), Some(a), j, s, None]
        })
}

proptest! {
    #![proptest_config(crate::util::proptest_config(12))]

    #[test]
    fn every_limit_holds_at_servo_rate(pts in points(), lim in limits()) {
        let pts: Vec<_> = pts.iter().map(|&(x, y)| v3(x, y)).collect();
        // points too close together make a degenerate spline; skip those draws
        let min_gap = pts
            .iter()
            .zip(pts.iter().cycle().skip(1))
            .map(|(a, b)| (a - b).norm())
            .fold(f64::INFINITY, f64::min);
        prop_assume!(min_gap > 5.0);
        let tp = closed_spline(&pts);
        let st = stage(lim, 20_000.0);
        let options = PlannerOptions { knots: Some(96), ..PlannerOptions::default() };
        let plan = plan(&tp, &st, &options).expect("a plan");
        let worst = servo_max_utilisation(&tp, &plan, &st);
        prop_assert!(worst <= 1.0 + 1e-9, "utilisation {worst} with limits {lim:?}");
        let lower: f64 = tp
            .sections()
            .iter()
            .map(|&s| reference_time(&tp, &st, s, 10_000))
            .sum();
        prop_assert!(plan.duration_s >= lower * (1.0 - 1e-3), "{} < {lower}", plan.duration_s);
    }
}
