//! Exact analytic cases of the planner: straight lines rest to rest.

use crate::planner_support;

use approx::assert_relative_eq;
use nanofeed::planner::{PlannerOptions, plan};
use planner_support::*;

const RATE_HZ: f64 = 20_000.0;

/// Line L, |v| ≤ v, |a| ≤ a along x: the optimum is the trapezoid L/v + v/a (v reached when
/// L ≥ v²/a). The heuristic must be within 0.3 % above it.
#[test]
fn line_velocity_acceleration() {
    let (len, v, a) = (100.0, 3000.0, 2.0e5);
    let tp = line(v3(0.0, 0.0), v3(len, 0.0));
    let st = stage([Some(v), Some(a), None, None, None], RATE_HZ);
    let plan = plan(&tp, &st, &PlannerOptions::default()).expect("plan");
    let exact = len / v + v / a;
    let ratio = plan.duration_s / exact;
    eprintln!(
        "line v/a: {:.6} s vs exact {:.6} s, ratio {:.5}, scans {}, planning {:.3} s, repairs {:?}",
        plan.duration_s,
        exact,
        ratio,
        plan.scans.len(),
        plan.planning_s,
        plan.repairs
    );
    assert!(ratio >= 1.0 - 1e-9, "below the optimum: {ratio}");
    assert!(ratio <= 1.003, "ratio {ratio}");
    assert!(servo_max_utilisation(&tp, &plan, &st) <= 1.0 + 1e-9);
    assert_relative_eq!(plan.rest_exponent, 2.0);
}

/// With jerk j binding and v, a reached (v ≥ a²/j, L ≥ v²/a + va/j), the double-S optimum is
/// L/v + v/a + a/j: the heuristic within 1 %.
///
/// The formula: the acceleration phase is a jerk-up (a/j), a constant-a part and a jerk-down
/// (a/j) reaching v in v/a + a/j seconds over (v/2)(v/a + a/j); braking is symmetric, so the
/// cruise covers L − v(v/a + a/j) at v and the total is L/v + v/a + a/j.
#[test]
fn line_with_jerk() {
    let (len, v, a, j) = (100.0, 3000.0, 2.0e5, 5.0e7);
    assert!(v >= a * a / j && len >= v * v / a + v * a / j);
    let tp = line(v3(0.0, 0.0), v3(len, 0.0));
    let st = stage([Some(v), Some(a), Some(j), None, None], RATE_HZ);
    let plan = plan(&tp, &st, &PlannerOptions::default()).expect("plan");
    let exact = len / v + v / a + a / j;
    let ratio = plan.duration_s / exact;
    eprintln!(
        "line v/a/j: {:.6} s vs exact {:.6} s, ratio {:.5}, scans {}, planning {:.3} s, repairs {:?}",
        plan.duration_s,
        exact,
        ratio,
        plan.scans.len(),
        plan.planning_s,
        plan.repairs
    );
    assert!(ratio >= 1.0 - 1e-9);
    assert!(ratio <= 1.01, "ratio {ratio}");
    assert!(servo_max_utilisation(&tp, &plan, &st) <= 1.0 + 1e-9);
    assert_relative_eq!(plan.rest_exponent, 1.5);
}

/// The double-S formula itself, integrated numerically (independent of the planner): a
/// piecewise-constant jerk ±j simulated with a tiny step reaches L in L/v + v/a + a/j.
#[test]
fn double_s_formula_by_simulation() {
    let (len, v, a, j) = (100.0, 3000.0, 2.0e5, 5.0e7);
    let (tj, ta) = (a / j, v / a - a / j); // jerk ramp, constant-a part
    let t_acc = 2.0 * tj + ta;
    let d_acc = 0.5 * v * t_acc;
    let t_cruise = (len - 2.0 * d_acc) / v;
    let total = 2.0 * t_acc + t_cruise;
    let jerk = |t: f64| {
        let phase = |t: f64| {
            if t < tj {
                j
            } else if t < tj + ta {
                0.0
            } else if t < t_acc {
                -j
            } else {
                0.0
            }
        };
        if t < t_acc {
            phase(t)
        } else if t < t_acc + t_cruise {
            0.0
        } else {
            -phase(t - t_acc - t_cruise)
        }
    };
    let dt = 1e-7;
    let (mut x, mut vel, mut acc, mut t) = (0.0, 0.0, 0.0, 0.0);
    while t < total {
        let jj = jerk(t + 0.5 * dt);
        x += vel * dt + 0.5 * acc * dt * dt + jj * dt * dt * dt / 6.0;
        vel += acc * dt + 0.5 * jj * dt * dt;
        acc += jj * dt;
        t += dt;
    }
    assert_relative_eq!(x, len, max_relative = 1e-5);
    assert!(vel.abs() < 1e-2 * v);
    assert_relative_eq!(total, len / v + v / a + a / j, max_relative = 1e-12);
}

/// `programs/line.ngc` on a v/a stage whose piezo envelope binds (limits raised far above
/// it): the envelope has a static part that time does not scale, so the search keeps the
/// 2·10⁻⁴ margin there (at the v/a stages' 2·10⁻⁵ this failed: "piezo at 1.0001× the limit
/// after every repair").
#[test]
fn line_on_a_velocity_acceleration_stage_with_piezos() {
    let piezo = "moving_mass_kg = 0.15\nflexure_stiffness_n_per_m = 1.0e6\ndamping_n_s_per_m = 15.0\n\
                 blocked_force_n = 1000.0\nfree_stroke_um = 120.0\npreload_n = 20.0\nretracted_at = 0.0\n";
    let axis = |a: &str| {
        format!(
            "[axes.{a}]\ntravel = [0.0, 100.0]\nvelocity = 3.0e5\nacceleration = 1.0e10\n[axes.{a}.piezo]\n{piezo}"
        )
    };
    let src = format!(
        "units = \"um\"\nsample_rate_hz = 20000\n{}{}",
        axis("x"),
        axis("y")
    );
    let st = nanofeed::stage::Stage::from_toml("va-piezo.toml", &src).expect("stage");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let program = std::fs::read_to_string(root.join("programs/line.ngc")).expect("line.ngc");
    let job = nanofeed::pipeline::JobOptions::default();
    let (tp, _) = nanofeed::pipeline::program_toolpath("line.ngc", &program, &st, &job).unwrap();
    let plan = plan(&tp, &st, &PlannerOptions::default()).expect("plans");
    assert!(servo_max_utilisation(&tp, &plan, &st) <= 1.0 + 1e-9);
    assert!(
        plan.repairs.iter().all(|r| !r.starts_with("global")),
        "{:?}",
        plan.repairs
    );
}
