//! The heuristic against an independent jerk-limited time-optimal solver: `copp`'s TOPP3-SOCP
//! (two SCP rounds from a TOPP2-RA start) on the same geometry, sampled on a uniform u grid,
//! per-axis velocity, acceleration and jerk limits, rest to rest with zero acceleration.
//! copp checks its limits at the grid points only (so it can be slightly optimistic); the
//! heuristic is verified at the servo rate. The ratio is reported; on smooth paths ≤ 1.02.

use crate::planner_support;

use copp::robot::Robot;
use copp::solver::topp2_ra::{ReachSet2OptionsBuilder, Topp2ProblemBuilder, topp2_ra};
use copp::solver::topp3_socp::{
    ClarabelOptionsBuilder, Topp3ProblemBuilder, s_to_t_topp3, topp3_socp,
};
use nalgebra::DMatrix;
use nanofeed::path::Toolpath;
use nanofeed::planner::{PlannerOptions, plan};
use planner_support::*;

const DIM: usize = 2;

/// copp's jerk-limited minimum time of the section [a, b] (grid of n stations). The problem
/// is solved in scaled units (length v²/a, time v/a: velocity and acceleration limits 1) so
/// that the conic solver sees numbers of order one.
fn copp_time(tp: &Toolpath, (a, b): (f64, f64), lim: [f64; 3], n: usize) -> f64 {
    let len_unit = lim[0] * lim[0] / lim[1];
    let time_unit = lim[0] / lim[1];
    let lim = [1.0, 1.0, lim[2] * time_unit.powi(3) / len_unit];
    let s: Vec<f64> = (0..n)
        .map(|k| (a + (b - a) * k as f64 / (n - 1) as f64) / len_unit)
        .collect();
    let mut q = [
        DMatrix::zeros(DIM, n),
        DMatrix::zeros(DIM, n),
        DMatrix::zeros(DIM, n),
        DMatrix::zeros(DIM, n),
    ];
    for (k, &u) in s.iter().enumerate() {
        let d = tp.sample(u * len_unit).d;
        for (order, m) in q.iter_mut().enumerate() {
            // q' = q/ℓ as a function of s' = s/ℓ: dᵏq'/ds'ᵏ = ℓ^(k−1) dᵏq/dsᵏ
            let scale = len_unit.powi(order as i32 - 1);
            for axis in 0..DIM {
                m[(axis, k)] = d[order][axis] * scale;
            }
        }
    }
    let mut robot = Robot::with_capacity(DIM, n);
    let (vmax, vmin) = (vec![lim[0]; DIM], vec![-lim[0]; DIM]);
    let (amax, amin) = (vec![lim[1]; DIM], vec![-lim[1]; DIM]);
    let (jmax, jmin) = (vec![lim[2]; DIM], vec![-lim[2]; DIM]);
    robot
        .with_s(s.as_slice())
        .expect("stations")
        .with_q(
            &q[0].as_view(),
            &q[1].as_view(),
            &q[2].as_view(),
            Some(&q[3].as_view()),
            0,
        )
        .expect("path")
        .with_axial_velocity((vmax.as_slice(), n), (vmin.as_slice(), n), 0)
        .expect("v")
        .with_axial_acceleration((amax.as_slice(), n), (amin.as_slice(), n), 0)
        .expect("a")
        .with_axial_jerk((jmax.as_slice(), n), (jmin.as_slice(), n), 0)
        .expect("j");
    let interval = (0, n - 1);
    let a_ra = {
        let p = Topp2ProblemBuilder::new(&robot, interval, (0.0, 0.0))
            .build()
            .expect("topp2");
        topp2_ra(&p, &ReachSet2OptionsBuilder::new().build().expect("opts")).expect("ra")
    };
    robot.constraints.amax_substitute(&a_ra, 0).expect("amax");
    let opts = ClarabelOptionsBuilder::new()
        .allow_almost_solved(true)
        .build()
        .expect("opts");
    let mut lin = a_ra;
    let mut best = f64::INFINITY;
    for _ in 0..2 {
        let p = Topp3ProblemBuilder::new(&mut robot, 0, &lin, (0.0, 0.0), (0.0, 0.0))
            .build_with_linearization()
            .expect("topp3");
        let prof = topp3_socp(&p, &opts).expect("socp");
        let (t, _) = s_to_t_topp3(&s, prof.as_parts(), 0.0).expect("time");
        best = best.min(t * time_unit);
        lin = prof.a.clone();
    }
    best
}

fn compare(name: &str, tp: &Toolpath, knots: usize, bound: f64) {
    let lim = [3000.0, 2.0e5, 5.0e7];
    let st = stage(
        [Some(lim[0]), Some(lim[1]), Some(lim[2]), None, None],
        20_000.0,
    );
    let options = PlannerOptions {
        knots: Some(knots),
        ..PlannerOptions::default()
    };
    let p = plan(tp, &st, &options).expect("plan");
    let t_copp: f64 = tp
        .sections()
        .iter()
        .map(|&sec| copp_time(tp, sec, lim, 1001))
        .sum();
    let ratio = p.duration_s / t_copp;
    eprintln!(
        "{name} with jerk: heuristic {:.6} s, copp TOPP3 {:.6} s, ratio {:.4}, v/a bound {:.6} s, planning {:.2} s",
        p.duration_s, t_copp, ratio, p.optimal_s, p.planning_s
    );
    assert!(ratio <= bound, "{name}: ratio {ratio}");
}

#[test]
fn c2_circle_against_copp() {
    compare("C2 circle", &c2_circle(v3(50.0, 50.0), 30.0, 32), 256, 1.02);
}

#[test]
fn lissajous_against_copp() {
    compare("Lissajous", &lissajous(96), 1024, 1.02);
}

#[test]
fn airfoil_against_copp() {
    // the leading edge (radius ≈ 1.3 µm) is jerk-bound; copp's 1001-station grid and two SCP
    // rounds end above the heuristic here (ratio ≈ 0.90)
    compare("airfoil", &airfoil(80.0, 24), 1024, 1.02);
}
