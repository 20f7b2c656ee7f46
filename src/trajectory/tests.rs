//! Time integration against closed forms.

use super::closed_form::{JerkTriangle, Trapezoid};
use super::{Section, Trajectory};
use approx::assert_relative_eq;
use proptest::prelude::*;

fn trapezoid(u0: f64, u1: f64, a: f64, v: f64) -> Trapezoid {
    Trapezoid { u0, u1, a, v }
}

#[test]
fn constant_acceleration_duration_and_positions() {
    // No cruise: u̇ = √(2au) then mirrored; D = 2√(L/a).
    let p = trapezoid(0.0, 50.0, 2.0e5, f64::INFINITY);
    let traj = Trajectory::new(vec![Section::Move(Box::new(p))]);
    assert_relative_eq!(
        traj.duration_s(),
        2.0 * (50.0_f64 / 2.0e5).sqrt(),
        max_relative = 1e-13
    );
    for k in 0..=100 {
        let t = traj.duration_s() * k as f64 / 100.0;
        let (u, m) = traj.at_time(t);
        assert_relative_eq!(u, p.u_at(t), epsilon = 1e-11);
        assert!(m.ud() >= 0.0);
    }
    // u = ½at² near the start.
    let (u, _) = traj.at_time(1e-5);
    assert_relative_eq!(u, 0.5 * 2.0e5 * 1e-10, max_relative = 1e-10);
}

#[test]
fn trapezoid_with_cruise_takes_l_over_v_plus_v_over_a() {
    let (l, a, v) = (80.0, 2.0e5, 3000.0);
    let p = trapezoid(10.0, 10.0 + l, a, v);
    let traj = Trajectory::new(vec![Section::Move(Box::new(p))]);
    assert_relative_eq!(traj.duration_s(), l / v + v / a, max_relative = 1e-12);
    for k in 0..=200 {
        let t = traj.duration_s() * k as f64 / 200.0;
        assert_relative_eq!(traj.at_time(t).0, p.u_at(t), epsilon = 1e-10);
    }
}

#[test]
fn jerk_profile_rest_exponent_three_halves() {
    let p = JerkTriangle {
        u0: 0.0,
        u1: 20.0,
        j: 5.0e7,
    };
    let traj = Trajectory::new(vec![Section::Move(Box::new(p))]);
    assert_relative_eq!(traj.duration_s(), p.duration_s(), max_relative = 1e-12);
    for k in 0..=100 {
        let t = traj.duration_s() * k as f64 / 100.0;
        assert_relative_eq!(traj.at_time(t).0, p.u_at(t), epsilon = 1e-11);
    }
}

#[test]
fn samples_are_k_periods_from_rest_to_rest() {
    let p = trapezoid(0.0, 80.0, 2.0e5, 3000.0);
    let traj = Trajectory::new(vec![Section::Move(Box::new(p))]);
    let period = 5e-5;
    let samples: Vec<_> = traj.samples(period).collect();
    let expected = (traj.duration_s() / period).ceil() as usize + 1;
    assert_eq!(samples.len(), expected);
    assert_eq!(traj.sample_count(period), expected as u64);
    for (k, &(t, u, m)) in samples.iter().enumerate() {
        assert_eq!(t, k as f64 * period);
        assert_relative_eq!(u, p.u_at(t), epsilon = 1e-10);
        assert!(m.ud().is_finite());
    }
    let (t0, u0, m0) = samples[0];
    assert_eq!((t0, u0, m0.ud()), (0.0, 0.0, 0.0));
    let &(tn, un, mn) = samples.last().unwrap();
    assert!(tn >= traj.duration_s());
    assert_eq!((un, mn.0), (80.0, [0.0; 5]));
}

#[test]
fn holds_appear_as_held_samples() {
    let a = trapezoid(0.0, 10.0, 1.0e5, f64::INFINITY);
    let b = trapezoid(10.0, 30.0, 1.0e5, f64::INFINITY);
    let hold_s = 2.5e-3;
    let traj = Trajectory::new(vec![
        Section::Move(Box::new(a)),
        Section::Hold {
            u: 10.0,
            duration_s: hold_s,
        },
        Section::Hold {
            u: 10.0,
            duration_s: 0.0,
        },
        Section::Move(Box::new(b)),
    ]);
    let d = a.duration_s() + hold_s + b.duration_s();
    assert_relative_eq!(traj.duration_s(), d, max_relative = 1e-13);
    let period = 1e-4;
    let held = traj
        .samples(period)
        .filter(|&(t, u, _)| u == 10.0 && t > 0.0)
        .count();
    // Every sample in [Dₐ, Dₐ + hold] sits at u = 10 (and possibly one at the boundary).
    let inside =
        ((a.duration_s() + hold_s) / period).floor() - (a.duration_s() / period).ceil() + 1.0;
    assert!(
        held as f64 >= inside && held as f64 <= inside + 1.0,
        "{held} vs {inside}"
    );
    for (t, u, _) in traj.samples(period) {
        let want = if t <= a.duration_s() {
            a.u_at(t)
        } else if t <= a.duration_s() + hold_s {
            10.0
        } else {
            b.u_at(t - a.duration_s() - hold_s)
        };
        assert_relative_eq!(u, want, epsilon = 1e-10);
    }
}

#[test]
fn duration_multiple_of_period_gets_exact_count() {
    // L = 1, a = 4: D = 2√(1/4) = 1 s; T = 1/1000 → 1001 samples, last at t = 1.
    let traj = Trajectory::new(vec![Section::Move(Box::new(trapezoid(
        0.0,
        1.0,
        4.0,
        f64::INFINITY,
    )))]);
    assert_relative_eq!(traj.duration_s(), 1.0, max_relative = 1e-14);
    let last = traj.samples(1e-3).last().unwrap();
    assert_eq!(traj.sample_count(1e-3), 1001);
    assert_relative_eq!(last.0, 1.0, max_relative = 1e-14);
    assert_eq!(last.1, 1.0);
}

#[test]
fn bad_sections_are_errors() {
    use super::TrajectoryError;
    let hold = Section::Hold {
        u: 0.0,
        duration_s: -1.0,
    };
    assert!(matches!(
        Trajectory::try_new(vec![hold]),
        Err(TrajectoryError::BadHold { .. })
    ));
    let empty = trapezoid(1.0, 1.0, 1.0, 1.0);
    assert!(matches!(
        Trajectory::try_new(vec![Section::Move(Box::new(empty))]),
        Err(TrajectoryError::BadRange { .. })
    ));
    let traj = Trajectory::new(vec![]);
    assert_eq!(traj.samples(1e-3).count(), 1);
}

proptest! {
    #[test]
    fn random_trapezoids_match_closed_form(
        l in 0.01f64..100.0, a in 1e3f64..1e7, v in 10.0f64..1e4, period in 1e-5f64..1e-3
    ) {
        let p = trapezoid(0.0, l, a, v);
        let traj = Trajectory::new(vec![Section::Move(Box::new(p))]);
        // The kinks of u̇ (cruise start and end) converge algebraically under halving.
        prop_assert!((traj.duration_s() / p.duration_s() - 1.0).abs() < 1e-11);
        let mut n = 0u64;
        for (t, u, _) in traj.samples(period) {
            prop_assert!((u - p.u_at(t)).abs() <= 1e-10 * l.max(1.0));
            n += 1;
        }
        prop_assert_eq!(n, traj.sample_count(period));
    }
}

/// Playing a move λ times slower is exact time scaling: D → λD, u(λt) = u(t), and the n-th
/// time derivative divides by λⁿ (a trapezoid's ü = a becomes a/λ²); holds keep their time.
#[test]
fn time_scaled_trajectory_is_exact_time_scaling() {
    let (l, a, v) = (80.0, 2.0e5, 3000.0);
    let base = Trajectory::new(vec![
        Section::Move(Box::new(trapezoid(0.0, l, a, v))),
        Section::Hold {
            u: l,
            duration_s: 0.01,
        },
        Section::Move(Box::new(trapezoid(l, 2.0 * l, a, v))),
    ]);
    let d = l / v + v / a;
    for lambda in [1.0, 1.37, 4.0] {
        let scaled = base.time_scaled(&[lambda, 9.0, 1.0]);
        assert_relative_eq!(
            scaled.section_duration_s(0),
            lambda * d,
            max_relative = 1e-12
        );
        assert_relative_eq!(scaled.section_duration_s(1), 0.01, max_relative = 1e-15);
        assert_relative_eq!(scaled.section_duration_s(2), d, max_relative = 1e-12);
        for k in 1..50 {
            let t = d * k as f64 / 50.0;
            let (u0, m0) = base.at_time(t);
            let (u1, m1) = scaled.at_time(lambda * t);
            assert_relative_eq!(u1, u0, epsilon = 1e-9);
            assert_relative_eq!(
                m1.ud(),
                m0.ud() / lambda,
                max_relative = 1e-8,
                epsilon = 1e-9
            );
            assert_relative_eq!(m1.0[1], m0.0[1] / (lambda * lambda), epsilon = 1e-6);
        }
        // the second move is unchanged, shifted by the first one's stretch
        let (u, _) = scaled.at_time(lambda * d + 0.01 + 0.5 * d);
        assert_relative_eq!(u, base.at_time(d + 0.01 + 0.5 * d).0, epsilon = 1e-9);
    }
}
