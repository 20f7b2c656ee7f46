//! End to end check of the sampled-joint term: setpoints sampled at the servo period around a
//! joint where P''' (so the jerk) jumps; their 4th finite differences (the jounce a checker
//! sees) stay within the jounce limit (to 0.5 %). Without the joint term the planner allows a
//! jerk jump whose sampled jounce (≈ (2/3)·Δj/T) is 1.33× the limit on this path.

use crate::planner_support;

use nalgebra::Vector3;
use nanofeed::path::{Cubic, ToolpathBuilder};
use nanofeed::planner::{PlannerOptions, plan};
use nanofeed::trajectory::Section;
use nanofeed::units::LengthUnit;
use planner_support::*;

/// Gauss–Legendre 5-point nodes/weights on [-1, 1].
const GL5: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

#[test]
fn sampled_jounce_at_a_jerk_jump_is_within_the_limit() {
    // Two pieces, C2 at the joint (u = 40) with an inflection there (P'' = 0: the curvature
    // does not slow the motion): y = α(s − 40)³, then y = −α s³, so P''' jumps by 12α.
    let alpha = 2e-4;
    let l1: f64 = 40.0;
    let p0 = Vector3::new(0.0, 10.0, 0.0);
    let c1 = Cubic {
        c: [
            p0,
            Vector3::new(1.0, 3.0 * alpha * l1 * l1, 0.0),
            Vector3::new(0.0, -3.0 * alpha * l1, 0.0),
            Vector3::new(0.0, alpha, 0.0),
        ],
        len: l1,
    };
    let pj = c1.position(l1);
    let d = c1.derivatives(l1);
    let c2 = Cubic {
        c: [pj, d[1], d[2] / 2.0, Vector3::new(0.0, -alpha, 0.0)],
        len: 40.0,
    };
    let mut b = ToolpathBuilder::new(LengthUnit::Um, p0);
    b.push(Some(c1), meta());
    b.push(Some(c2), meta());
    let tp = b.finish(1);
    let (period, jounce) = (1e-3, 1e10);
    let st = stage(
        [Some(3000.0), Some(2.0e5), Some(1.0e7), Some(jounce), None],
        1.0 / period,
    );
    let options = PlannerOptions {
        knots: Some(128),
        ..PlannerOptions::default()
    };
    let p = plan(&tp, &st, &options).expect("plan");
    let Section::Move(prof) = &p.sections[0] else {
        panic!("a move")
    };
    // time from a reference point before the joint: t(u) = ∫ du/u̇ (smooth there)
    let u_ref = l1 - 5.0;
    let t_of = |u: f64| {
        let n = 200;
        let h = (u - u_ref) / n as f64;
        (0..n)
            .map(|k| {
                let mid = u_ref + (k as f64 + 0.5) * h;
                GL5.iter()
                    .map(|&(x, w)| w / prof.motion(mid + 0.5 * h * x).ud())
                    .sum::<f64>()
                    * 0.5
                    * h
            })
            .sum::<f64>()
    };
    let u_at = |t: f64| {
        let mut u = u_ref + prof.motion(u_ref).ud() * t;
        for _ in 0..30 {
            u -= (t_of(u) - t) * prof.motion(u).ud();
        }
        u
    };
    let t_joint = t_of(l1);
    let mut worst: f64 = 0.0;
    for phase in 0..8 {
        let t0 = t_joint - 4.0 * period + phase as f64 * period / 8.0;
        let y: Vec<f64> = (0..10)
            .map(|k| tp.position(u_at(t0 + k as f64 * period)).y)
            .collect();
        for k in 0..6 {
            let d4 = y[k] - 4.0 * y[k + 1] + 6.0 * y[k + 2] - 4.0 * y[k + 3] + y[k + 4];
            worst = worst.max(d4.abs() / period.powi(4) / jounce);
        }
    }
    let ud = prof.motion(l1).ud();
    let dj = 12.0 * alpha * ud.powi(3);
    eprintln!(
        "joint: u̇ {ud:.2}, jerk jump {dj:.4e}, (2/3)Δj/T = {:.3}× the jounce limit, sampled jounce {worst:.4}× the limit",
        2.0 / 3.0 * dj / period / jounce
    );
    // Measured: 1.0018× (the planner's joint model predicts ≤ 1; this reconstruction of the
    // servo samples agrees with it to 0.2 %). Without the joint term the same path reaches
    // 1.33× the limit at the joint, so this bound does fail without it.
    assert!(worst <= 1.005, "sampled jounce {worst}× the limit");
    // the joint binds: the jump alone uses a good part of the limit
    assert!(2.0 / 3.0 * dj / period / jounce > 0.3);
}
