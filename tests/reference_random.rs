//! The reference on random smooth paths and random stages: every grid point within every
//! order ≤ 2 limit (checked independently from the chain rule), under the maximum-velocity
//! curve, at rest at both ends, and not faster than the speed limits allow.

use nalgebra::Vector3;
use nanofeed::constraints::for_stage;
use nanofeed::path::{BlendMode, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
use nanofeed::reference::optimal;
use nanofeed::stage::Stage;
use nanofeed::trajectory::Profile;
use nanofeed::units::LengthUnit;
use proptest::prelude::*;

/// Round-off allowance on utilisations and limits.
const LIMIT_SLACK: f64 = 1e-9;

fn stage(v: f64, a: f64, piezo: bool) -> Stage {
    let piezo_block = |axis: &str| {
        if piezo {
            format!(
                "[axes.{axis}.piezo]\nmoving_mass_kg = 0.15\nflexure_stiffness_n_per_m = 1.0e6\n\
                 damping_n_s_per_m = 15.0\nblocked_force_n = 1000.0\nfree_stroke_um = 120.0\n\
                 preload_n = 20.0\n"
            )
        } else {
            String::new()
        }
    };
    let text = format!(
        "units = \"um\"\nsample_rate_hz = 20000\n[axes.x]\ntravel = [0.0, 100.0]\n\
         velocity = {v:e}\nacceleration = {a:e}\n{}[axes.y]\ntravel = [0.0, 100.0]\n\
         velocity = {v:e}\nacceleration = {:e}\n{}",
        piezo_block("x"),
        a * 0.7,
        piezo_block("y")
    );
    Stage::from_toml("random.toml", &text).unwrap()
}

/// A C1 chain of Bézier pieces through the given points with tangents from neighbours.
fn smooth_path(points: &[(f64, f64)]) -> Toolpath {
    let p: Vec<Vector3<f64>> = points
        .iter()
        .map(|&(x, y)| Vector3::new(x, y, 0.0))
        .collect();
    let n = p.len();
    let tangent = |i: usize| (p[(i + 1).min(n - 1)] - p[i.saturating_sub(1)]) / 6.0;
    let meta = SegmentMeta {
        line: 1,
        kind: MotionKind::Spline,
        feed_cap: f64::INFINITY,
        blend: BlendMode::ExactPath,
    };
    let mut b = ToolpathBuilder::new(LengthUnit::Um, p[0]);
    for i in 0..n - 1 {
        b.push_bezier(
            [p[i], p[i] + tangent(i), p[i + 1] - tangent(i + 1), p[i + 1]],
            meta,
        );
    }
    b.finish(1)
}

proptest! {
    #![proptest_config(crate::util::proptest_config(32))]
    #[test]
    fn random_paths_stay_within_limits(
        points in proptest::collection::vec((20.0f64..80.0, 20.0f64..80.0), 3..7),
        v in 500.0f64..5000.0,
        a in 1.0e4f64..1.0e6,
        piezo in any::<bool>(),
    ) {
        let tp = smooth_path(&points);
        let cs = for_stage(&stage(v, a, piezo));
        for (u0, u1) in tp.sections() {
            let r = optimal(&tp, (u0, u1), &cs, (u1 - u0) / 3000.0);
            let t = r.duration_s();
            prop_assert!(t.is_finite() && t > 0.0);
            // Not faster than the fastest tangential speed the axis limits allow.
            prop_assert!(t >= (u1 - u0) / (2f64.sqrt() * v) * (1.0 - 1e-12));
            let util = r.max_grid_utilisation(&tp, &cs);
            prop_assert!(util <= 1.0 + LIMIT_SLACK, "utilisation {util} on {:?}", (u0, u1));
            let curve = r.curve();
            prop_assert_eq!(curve[0].1, 0.0);
            prop_assert_eq!(curve[curve.len() - 1].1, 0.0);
            let mvc = r.max_velocity_curve();
            for (i, &(u, ud)) in curve.iter().enumerate() {
                prop_assert!(ud <= mvc[i].1 * (1.0 + LIMIT_SLACK));
                // Independent of the constraint code: v = P'u̇, a = P''u̇² + P'ü.
                let m = r.motion(u).0;
                let s = tp.sample(u);
                let vel = s.d[1] * m[0];
                let acc = s.d[2] * (m[0] * m[0]) + s.d[1] * m[1];
                prop_assert!(vel.x.abs().max(vel.y.abs()) <= v * (1.0 + LIMIT_SLACK));
                prop_assert!(acc.x.abs() <= a * (1.0 + LIMIT_SLACK), "{acc:?}");
                prop_assert!(acc.y.abs() <= 0.7 * a * (1.0 + LIMIT_SLACK), "{acc:?}");
            }
        }
    }
}
