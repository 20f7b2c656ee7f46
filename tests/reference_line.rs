//! The reference on straight lines against the closed form: rest to rest with |v| ≤ V and
//! |a| ≤ A along the path, T = L/V + V/A when L ≥ V²/A, else 2√(L/A).

use approx::assert_relative_eq;
use nalgebra::Vector3;
use nanofeed::constraints::for_stage;
use nanofeed::path::{BlendMode, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
use nanofeed::reference::{default_grid_step, optimal};
use nanofeed::stage::Stage;
use nanofeed::trajectory::Profile;
use nanofeed::units::LengthUnit;
use proptest::prelude::*;

fn stage(v: [f64; 2], a: [f64; 2], feed: Option<f64>) -> Stage {
    let feed = feed.map_or(String::new(), |f| format!("feed = {f:e}\n"));
    let text = format!(
        "units = \"um\"\nsample_rate_hz = 20000\n{feed}[axes.x]\ntravel = [-200.0, 200.0]\n\
         velocity = {:e}\nacceleration = {:e}\n[axes.y]\ntravel = [-200.0, 200.0]\n\
         velocity = {:e}\nacceleration = {:e}\n",
        v[0], a[0], v[1], a[1]
    );
    Stage::from_toml("line.toml", &text).unwrap()
}

/// A straight line from the origin split into `pieces` collinear segments (joints inside).
fn line(length: f64, angle: f64, pieces: usize, feed_cap: f64) -> Toolpath {
    let dir = Vector3::new(angle.cos(), angle.sin(), 0.0);
    let meta = SegmentMeta {
        line: 1,
        kind: MotionKind::Linear,
        feed_cap,
        blend: BlendMode::ExactPath,
    };
    let mut b = ToolpathBuilder::new(LengthUnit::Um, Vector3::zeros());
    for k in 0..pieces {
        let p0 = dir * (length * k as f64 / pieces as f64);
        let p1 = dir * (length * (k + 1) as f64 / pieces as f64);
        b.push_line(p0, p1, meta);
    }
    b.finish(1)
}

fn closed_form(length: f64, v: f64, a: f64) -> f64 {
    if length >= v * v / a {
        length / v + v / a
    } else {
        2.0 * (length / a).sqrt()
    }
}

#[test]
fn trapezoid_and_triangle_match_the_closed_form() {
    let s = stage([3000.0, 3000.0], [2.0e5, 2.0e5], None);
    let cs = for_stage(&s);
    // (length, angle, expected): along x, V²/A = 45 µm; diagonal (0.6, 0.8): V = 3750, A = 2.5e5.
    let diag = (0.8f64).atan2(0.6);
    let table = [
        (50.0, 0.0, 50.0 / 3000.0 + 3000.0 / 2.0e5),
        (20.0, 0.0, 2.0 * (20.0f64 / 2.0e5).sqrt()),
        (100.0, diag, 100.0 / 3750.0 + 3750.0 / 2.5e5),
        (30.0, diag, 2.0 * (30.0f64 / 2.5e5).sqrt()),
    ];
    for (length, angle, want) in table {
        let tp = line(length, angle, 3, f64::INFINITY);
        let r = optimal(
            &tp,
            (0.0, length),
            &cs,
            default_grid_step(&tp, (0.0, length)),
        );
        assert_relative_eq!(r.duration_s(), want, max_relative = 1e-4);
        assert!(r.max_grid_utilisation(&tp, &cs) <= 1.0 + 1e-9);
        assert_eq!(r.curve().first().unwrap().1, 0.0);
        assert_eq!(r.curve().last().unwrap().1, 0.0);
    }
}

#[test]
fn feed_caps_bind() {
    // The block's F word (1000 µm/s) and the stage's feed cap (1500 µm/s) both cap |v|.
    let table = [
        (None, 1000.0, 1000.0),
        (Some(1500.0), f64::INFINITY, 1500.0),
    ];
    for (stage_feed, block_cap, v) in table {
        let s = stage([3000.0, 3000.0], [2.0e5, 2.0e5], stage_feed);
        let cs = for_stage(&s);
        let tp = line(40.0, 0.3, 2, block_cap);
        let r = optimal(&tp, (0.0, 40.0), &cs, 0.0);
        let a = 2.0e5 / 0.3f64.cos();
        assert_relative_eq!(r.duration_s(), closed_form(40.0, v, a), max_relative = 1e-4);
    }
}

#[test]
fn profile_interface_is_consistent_with_the_curve() {
    let s = stage([3000.0, 3000.0], [2.0e5, 2.0e5], None);
    let cs = for_stage(&s);
    let tp = line(50.0, 0.0, 1, f64::INFINITY);
    let r = optimal(&tp, (0.0, 50.0), &cs, 0.05);
    assert_eq!(r.u_range(), (0.0, 50.0));
    assert_eq!(r.rest_exponent(), 2.0);
    // Constant acceleration from rest: u̇ = √(2Au), ü = A on the ramp; cruise at V, ü = 0.
    let m = r.motion(10.0).0;
    assert_relative_eq!(m[0], (2.0 * 2.0e5 * 10.0f64).sqrt(), max_relative = 1e-9);
    assert_relative_eq!(m[1], 2.0e5, max_relative = 1e-9);
    let m = r.motion(25.0).0;
    assert_relative_eq!(m[0], 3000.0, max_relative = 1e-9);
    assert!(m[1].abs() < 1e-6);
    let m = r.motion(49.99).0;
    assert_relative_eq!(m[1], -2.0e5, max_relative = 1e-9);
    let t = r.times_s();
    assert_relative_eq!(*t.last().unwrap(), r.duration_s(), max_relative = 1e-12);
    // Time to the end of the ramp (22.5 µm at u̇ = 3000): V/A.
    let i = r
        .curve()
        .iter()
        .position(|&(u, _)| u >= 22.5 - 1e-9)
        .unwrap();
    assert_relative_eq!(t[i], 3000.0 / 2.0e5, max_relative = 1e-9);
}

#[test]
fn refining_the_grid_converges_monotonically() {
    let s = stage([3000.0, 3000.0], [2.0e5, 2.0e5], None);
    let cs = for_stage(&s);
    let tp = line(50.0, 0.4, 1, f64::INFINITY);
    let want = closed_form(50.0, 3000.0 / 0.4f64.cos(), 2.0e5 / 0.4f64.cos());
    let mut last = f64::INFINITY;
    // Grids that do not contain the switch points, nested by halving.
    for k in 0..6 {
        let step = 50.0 / (7.0 * 2f64.powi(k));
        let t = optimal(&tp, (0.0, 50.0), &cs, step).duration_s();
        assert!(
            t >= want * (1.0 - 1e-12),
            "grid {k}: {t} below the optimum {want}"
        );
        assert!(t <= last, "grid {k}: {t} > {last}");
        last = t;
    }
    assert_relative_eq!(last, want, max_relative = 1e-4);
}

proptest! {
    #![proptest_config(crate::util::proptest_config(48))]
    #[test]
    fn random_lines_and_stages_match_the_closed_form(
        length in 1.0f64..150.0,
        angle in 0.0f64..std::f64::consts::TAU,
        vx in 500.0f64..5000.0, vy in 500.0f64..5000.0,
        ax in 1.0e4f64..1.0e6, ay in 1.0e4f64..1.0e6,
        feed in proptest::option::of(300.0f64..6000.0),
        pieces in 1usize..4,
    ) {
        let s = stage([vx, vy], [ax, ay], feed);
        let cs = for_stage(&s);
        let tp = line(length, angle, pieces, f64::INFINITY);
        let (c, sn) = (angle.cos().abs(), angle.sin().abs());
        let lim = |x: f64, y: f64| (x / c).min(y / sn);
        let v = lim(vx, vy).min(feed.unwrap_or(f64::INFINITY));
        let a = lim(ax, ay);
        let r = optimal(&tp, (0.0, length), &cs, 0.0);
        let want = closed_form(length, v, a);
        prop_assert!((r.duration_s() / want - 1.0).abs() <= 1e-4, "{} vs {want}", r.duration_s());
        prop_assert!(r.max_grid_utilisation(&tp, &cs) <= 1.0 + 1e-9);
    }
}

#[test]
fn time_and_position_follow_constant_acceleration_kinematics() {
    let s = stage([3000.0, 3000.0], [2.0e5, 2.0e5], None);
    let cs = for_stage(&s);
    let tp = line(50.0, 0.0, 2, f64::INFINITY);
    let r = optimal(&tp, (0.0, 50.0), &cs, 0.01);
    let times = r.times_s();
    let a: f64 = 2.0e5;
    // On the ramp from rest: u = ½At², u̇ = At.
    for t in [0.0, 1.0e-3, 7.3e-3, 1.4e-2] {
        let (u, m) = r.at_time(&times, t);
        assert_relative_eq!(u, 0.5 * a * t * t, epsilon = 1e-9, max_relative = 1e-9);
        assert_relative_eq!(m.0[0], a * t, epsilon = 1e-9, max_relative = 1e-9);
        assert_relative_eq!(r.time_at(u), t, epsilon = 1e-12, max_relative = 1e-9);
    }
    // Cruise at 3000 µm/s after the ramp (22.5 µm in V/A = 15 ms) until u = 27.5.
    let (u, m) = r.at_time(&times, 0.016);
    assert_relative_eq!(u, 22.5 + 3000.0 * 0.001, max_relative = 1e-9);
    assert_relative_eq!(m.0[0], 3000.0, max_relative = 1e-9);
    // Braking: τ after the cruise ends at 15 ms + 5/3 ms, u = 27.5 + Vτ − ½Aτ².
    let tau = 0.02 - (0.015 + 5.0 / 3000.0);
    let (u, m) = r.at_time(&times, 0.02);
    assert_relative_eq!(
        u,
        27.5 + 3000.0 * tau - 0.5 * a * tau * tau,
        max_relative = 1e-9
    );
    assert_relative_eq!(m.0[0], 3000.0 - a * tau, max_relative = 1e-9);
    assert_relative_eq!(m.0[1], -a, max_relative = 1e-9);
    // The end: at rest at u = 50 at the duration, and clamped beyond.
    let (u, m) = r.at_time(&times, r.duration_s() + 1.0);
    assert_relative_eq!(u, 50.0, max_relative = 1e-12);
    assert_eq!(m.0[0], 0.0);
    assert_relative_eq!(r.time_at(50.0), r.duration_s(), max_relative = 1e-12);
}

#[test]
fn every_section_of_a_square_is_planned() {
    let s = stage([3000.0, 2000.0], [2.0e5, 1.0e5], None);
    let cs = for_stage(&s);
    let meta = SegmentMeta {
        line: 1,
        kind: MotionKind::Linear,
        feed_cap: f64::INFINITY,
        blend: BlendMode::ExactPath,
    };
    let p = |x, y| Vector3::new(x, y, 0.0);
    let corners = [
        p(0.0, 0.0),
        p(60.0, 0.0),
        p(60.0, 10.0),
        p(0.0, 10.0),
        p(0.0, 0.0),
    ];
    let mut b = ToolpathBuilder::new(LengthUnit::Um, corners[0]);
    for w in corners.windows(2) {
        b.push_line(w[0], w[1], meta);
    }
    let tp = b.finish(4);
    let refs = nanofeed::reference::optimal_sections(&tp, &cs);
    // Corners are rest points: x sides (60 µm, V = 3000, A = 2e5), y sides (10 µm, A = 1e5).
    let want = [
        closed_form(60.0, 3000.0, 2.0e5),
        closed_form(10.0, 2000.0, 1.0e5),
        closed_form(60.0, 3000.0, 2.0e5),
        closed_form(10.0, 2000.0, 1.0e5),
    ];
    assert_eq!(refs.len(), 4);
    for (r, want) in refs.iter().zip(want) {
        assert_relative_eq!(r.duration_s(), want, max_relative = 1e-4);
    }
}
