//! The planner beside the project's reference (`reference::optimal`): the heuristic is never
//! faster than the lower bound, `--planner optimal` returns the reference's own sections, and
//! holds land at the dwell points.

use crate::planner_support;

use approx::assert_relative_eq;
use nanofeed::path::{RestKind, ToolpathBuilder};
use nanofeed::planner::{PlannerKind, PlannerOptions, plan};
use nanofeed::trajectory::Section;
use nanofeed::units::LengthUnit;
use planner_support::*;

#[test]
fn heuristic_is_above_the_reference_on_a_circle() {
    let tp = circle(v3(50.0, 50.0), 30.0, 8);
    let st = stage([Some(3000.0), Some(2.0e5), None, None, None], 20_000.0);
    let p = plan(&tp, &st, &PlannerOptions::default()).expect("plan");
    let ratio = p.duration_s / p.optimal_s;
    eprintln!("circle vs reference::optimal: ratio {ratio:.5}");
    assert!((1.0..=1.003).contains(&ratio), "ratio {ratio}");
    assert!(!p.reference.is_empty());
}

/// Without recording, the plan keeps neither the reference curve nor the scans' knot speeds
/// (memory proportional to the knots), and its times are those of the recorded plan.
#[test]
fn reference_curve_is_kept_only_for_recordings() {
    let tp = circle(v3(50.0, 50.0), 30.0, 8);
    let st = stage([Some(3000.0), Some(2.0e5), None, None, None], 20_000.0);
    let recorded = plan(&tp, &st, &PlannerOptions::default()).expect("plan");
    let options = PlannerOptions {
        record_scans: false,
        ..PlannerOptions::default()
    };
    let bare = plan(&tp, &st, &options).expect("plan");
    assert!(bare.reference.is_empty());
    assert!(bare.scans.iter().all(|s| s.knot_ud.is_empty()));
    assert!(recorded.scans.iter().any(|s| !s.knot_ud.is_empty()));
    assert_eq!(bare.duration_s, recorded.duration_s);
    assert_eq!(bare.optimal_s, recorded.optimal_s);
}

#[test]
fn optimal_kind_returns_the_reference() {
    let (len, v, a) = (100.0, 3000.0, 2.0e5);
    let tp = line(v3(0.0, 0.0), v3(len, 0.0));
    let st = stage([Some(v), Some(a), None, None, None], 20_000.0);
    let options = PlannerOptions {
        kind: PlannerKind::Optimal,
        ..PlannerOptions::default()
    };
    let p = plan(&tp, &st, &options).expect("plan");
    assert_relative_eq!(p.duration_s, len / v + v / a, max_relative = 1e-4);
    assert_relative_eq!(p.duration_s, p.optimal_s, max_relative = 1e-12);
    assert_eq!(p.sections.len(), 1);
}

/// Two lines with a dwell between them and a pause at a corner: moves and holds in order.
#[test]
fn holds_in_timeline_order() {
    let mut b = ToolpathBuilder::new(LengthUnit::Um, v3(0.0, 0.0));
    b.push_line(v3(0.0, 0.0), v3(20.0, 0.0), meta());
    b.rest(RestKind::Dwell { seconds: 0.25 }, 2);
    b.push_line(v3(20.0, 0.0), v3(40.0, 0.0), meta());
    b.push_line(v3(40.0, 0.0), v3(40.0, 20.0), meta());
    b.rest(RestKind::Pause, 4);
    b.push_line(v3(40.0, 20.0), v3(60.0, 20.0), meta());
    let tp = b.finish(5);
    let st = stage([Some(3000.0), Some(2.0e5), None, None, None], 20_000.0);
    let p = plan(
        &tp,
        &st,
        &PlannerOptions {
            knots: Some(32),
            ..PlannerOptions::default()
        },
    )
    .expect("plan");
    let kinds: Vec<String> = p
        .sections
        .iter()
        .map(|s| match s {
            Section::Move(m) => format!("move {:.0}-{:.0}", m.u_range().0, m.u_range().1),
            Section::Compact(m) => format!("compact {:.0}-{:.0}", m.u_range().0, m.u_range().1),
            Section::Hold { u, duration_s } => format!("hold {u:.0} {duration_s}"),
        })
        .collect();
    assert_eq!(
        kinds,
        vec![
            "move 0-20",
            "hold 20 0.25",
            "move 20-40",
            "move 40-60",
            "hold 60 0",
            "move 60-80"
        ]
    );
    let moves: f64 = p.section_stats.iter().map(|s| s.duration_s).sum();
    assert_relative_eq!(p.duration_s, moves + 0.25, max_relative = 1e-12);
}
