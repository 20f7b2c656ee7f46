//! `path::spline`: exact properties of the interpolating C2 cubic spline (interpolation,
//! C1/C2 joints in the knot parameter, end conditions, cubic reproduction, periodic closure,
//! Bézier conversion, the solvers against dense products).
use approx::assert_relative_eq;
use nalgebra::Vector3;
use nanofeed::path::spline::{
    CubicSpline, EndCondition, Parametrisation, SplineError, knots, solve_cyclic_tridiagonal,
    solve_tridiagonal, unit_speed_tangent,
};
use nanofeed::path::{MotionKind, ToolpathBuilder};

type V3 = Vector3<f64>;

/// Relative tolerance for comparisons of solved quantities (a few hundred ulps).
const TOL: f64 = 1e-10;

fn v(x: f64, y: f64, z: f64) -> V3 {
    V3::new(x, y, z)
}

fn wiggly(n: usize) -> Vec<V3> {
    (0..n)
        .map(|i| {
            let t = i as f64;
            v(
                3.0 * t + (t * 1.7).sin(),
                (t * 0.9).cos() * 5.0,
                0.3 * t * t,
            )
        })
        .collect()
}

fn all_cases() -> Vec<(Parametrisation, EndCondition)> {
    let mut out = vec![];
    for p in [
        Parametrisation::ChordLength,
        Parametrisation::Centripetal,
        Parametrisation::Uniform,
    ] {
        for e in [
            EndCondition::Natural,
            EndCondition::NotAKnot,
            EndCondition::Periodic,
            EndCondition::Clamped {
                start: v(1.0, 0.0, 0.0),
                end: v(0.0, -2.0, 1.0),
            },
        ] {
            out.push((p, e));
        }
    }
    out
}

#[test]
fn interpolates_every_point() {
    for n in [3, 4, 5, 9] {
        let pts = wiggly(n);
        for (param, ends) in all_cases() {
            let s = CubicSpline::interpolate(&pts, param, ends).unwrap();
            for (i, p) in pts.iter().enumerate() {
                if i < s.pieces() {
                    assert_relative_eq!(s.evaluate(i, s.knots[i])[0], *p, epsilon = TOL);
                }
                if i > 0 {
                    let at = s.evaluate(i - 1, s.knots[i])[0];
                    assert_relative_eq!(at, *p, epsilon = TOL);
                }
            }
        }
    }
}

#[test]
fn c1_and_c2_at_every_interior_knot() {
    let pts = wiggly(8);
    for (param, ends) in all_cases() {
        let s = CubicSpline::interpolate(&pts, param, ends).unwrap();
        for i in 1..s.pieces() {
            let left = s.evaluate(i - 1, s.knots[i]);
            let right = s.evaluate(i, s.knots[i]);
            let scale = left[1].norm() + left[2].norm();
            assert_relative_eq!(left[1], right[1], epsilon = TOL * scale);
            assert_relative_eq!(left[2], right[2], epsilon = TOL * scale);
        }
    }
}

#[test]
fn natural_ends_have_zero_second_derivative() {
    let s = CubicSpline::interpolate(
        &wiggly(7),
        Parametrisation::ChordLength,
        EndCondition::Natural,
    )
    .unwrap();
    let n = s.pieces();
    assert_relative_eq!(s.evaluate(0, s.knots[0])[2], V3::zeros(), epsilon = TOL);
    assert_relative_eq!(s.evaluate(n - 1, s.knots[n])[2], V3::zeros(), epsilon = TOL);
}

#[test]
fn not_a_knot_reproduces_a_cubic_polynomial() {
    // Uniform knots tᵢ = i, so pᵢ = C(i) samples the cubic C in the spline's own parameter.
    let c = |t: f64| {
        v(
            1.0 - 2.0 * t + 0.5 * t.powi(3),
            3.0 * t * t - t.powi(3),
            2.0 + t,
        )
    };
    let dc = |t: f64| v(-2.0 + 1.5 * t * t, 6.0 * t - 3.0 * t * t, 1.0);
    for n in [4, 5, 8] {
        let pts: Vec<V3> = (0..n).map(|i| c(i as f64)).collect();
        let s = CubicSpline::interpolate(&pts, Parametrisation::Uniform, EndCondition::NotAKnot)
            .unwrap();
        for i in 0..s.pieces() {
            for k in 0..=4 {
                let t = i as f64 + k as f64 / 4.0;
                let d = s.evaluate(i, t);
                assert_relative_eq!(d[0], c(t), epsilon = TOL * 100.0);
                assert_relative_eq!(d[1], dc(t), epsilon = TOL * 100.0);
            }
        }
    }
}

#[test]
fn not_a_knot_through_three_points_is_the_parabola() {
    let q = |t: f64| v(t, t * t, 1.0 - t);
    let pts = [q(0.0), q(1.0), q(3.0)];
    // Chord knots differ from the parabola's own t; uniform ones do not match 0,1,3 either,
    // so build the spline in uniform t on samples of q at 0, 1, 2.
    let pts2 = [q(0.0), q(1.0), q(2.0)];
    let s =
        CubicSpline::interpolate(&pts2, Parametrisation::Uniform, EndCondition::NotAKnot).unwrap();
    assert_relative_eq!(s.evaluate(0, 0.5)[0], q(0.5), epsilon = TOL);
    assert_relative_eq!(s.evaluate(1, 1.5)[0], q(1.5), epsilon = TOL);
    assert_relative_eq!(s.evaluate(1, 1.5)[3], V3::zeros(), epsilon = TOL);
    assert!(
        CubicSpline::interpolate(&pts, Parametrisation::ChordLength, EndCondition::NotAKnot)
            .is_ok()
    );
}

#[test]
fn clamped_reproduces_a_cubic_polynomial_with_its_end_derivatives() {
    let c = |t: f64| {
        v(
            1.0 - 2.0 * t + 0.5 * t.powi(3),
            3.0 * t * t - t.powi(3),
            2.0 + t,
        )
    };
    let dc = |t: f64| v(-2.0 + 1.5 * t * t, 6.0 * t - 3.0 * t * t, 1.0);
    for n in [2, 3, 6] {
        let pts: Vec<V3> = (0..n).map(|i| c(i as f64)).collect();
        let last = (n - 1) as f64;
        let ends = EndCondition::Clamped {
            start: dc(0.0),
            end: dc(last),
        };
        let s = CubicSpline::interpolate(&pts, Parametrisation::Uniform, ends).unwrap();
        for i in 0..s.pieces() {
            let t = i as f64 + 0.3;
            assert_relative_eq!(s.evaluate(i, t)[0], c(t), epsilon = TOL * 100.0);
        }
        assert_relative_eq!(s.evaluate(0, 0.0)[1], dc(0.0), epsilon = TOL * 100.0);
    }
}

#[test]
fn unit_speed_tangents_have_the_chord_speed() {
    let d = v(3.0, 4.0, 0.0);
    let table = [
        (Parametrisation::ChordLength, 1.0),
        (Parametrisation::Centripetal, 2.0),
        (Parametrisation::Uniform, 4.0),
    ];
    for (p, speed) in table {
        let t = unit_speed_tangent(d, 4.0, p);
        assert_relative_eq!(t, d / 5.0 * speed, epsilon = 1e-15);
    }
    assert_eq!(
        unit_speed_tangent(V3::zeros(), 4.0, Parametrisation::Uniform),
        V3::zeros()
    );
}

#[test]
fn two_points_give_the_straight_line() {
    let pts = [v(1.0, 2.0, 3.0), v(4.0, 6.0, 3.0)];
    for ends in [EndCondition::Natural, EndCondition::NotAKnot] {
        let s = CubicSpline::interpolate(&pts, Parametrisation::ChordLength, ends).unwrap();
        let mid = s.evaluate(0, 2.5)[0];
        assert_relative_eq!(mid, v(2.5, 4.0, 3.0), epsilon = TOL);
        assert_relative_eq!(s.evaluate(0, 1.0)[1].norm(), 1.0, epsilon = TOL);
    }
}

#[test]
fn periodic_closes_with_c2_across_the_seam() {
    let pts: Vec<V3> = (0..7)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / 7.0;
            v(2.0 * a.cos(), a.sin() + 0.2 * (2.0 * a).sin(), 0.0)
        })
        .collect();
    for param in [Parametrisation::ChordLength, Parametrisation::Centripetal] {
        let s = CubicSpline::interpolate(&pts, param, EndCondition::Periodic).unwrap();
        let n = s.pieces();
        assert_eq!(n, 7);
        let start = s.evaluate(0, s.knots[0]);
        let end = s.evaluate(n - 1, s.knots[n]);
        for k in 0..3 {
            assert_relative_eq!(start[k], end[k], epsilon = TOL);
        }
    }
}

#[test]
fn periodic_circle_samples_stay_near_the_circle() {
    // Independent accuracy check: 24 points on the unit circle, error O(h⁴) ≈ 1e-5.
    let pts: Vec<V3> = (0..24)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / 24.0;
            v(a.cos(), a.sin(), 0.0)
        })
        .collect();
    let s = CubicSpline::interpolate(&pts, Parametrisation::ChordLength, EndCondition::Periodic)
        .unwrap();
    for i in 0..s.pieces() {
        let t = 0.5 * (s.knots[i] + s.knots[i + 1]);
        assert!((s.evaluate(i, t)[0].norm() - 1.0).abs() < 2e-5);
    }
}

#[test]
fn bezier_pieces_are_the_same_cubic() {
    let s = CubicSpline::interpolate(
        &wiggly(6),
        Parametrisation::Centripetal,
        EndCondition::Natural,
    )
    .unwrap();
    for i in 0..s.pieces() {
        let b = s.bezier(i);
        for k in 0..=5 {
            let tau = k as f64 / 5.0;
            let w = 1.0 - tau;
            let bez = b[0] * w.powi(3)
                + b[1] * (3.0 * w * w * tau)
                + b[2] * (3.0 * w * tau * tau)
                + b[3] * tau.powi(3);
            let t = s.knots[i] + tau * (s.knots[i + 1] - s.knots[i]);
            assert_relative_eq!(bez, s.evaluate(i, t)[0], epsilon = TOL * 10.0);
        }
    }
}

#[test]
fn solvers_match_dense_products() {
    let n = 6;
    let sub: Vec<f64> = (0..n).map(|i| 0.5 + 0.1 * i as f64).collect();
    let sup: Vec<f64> = (0..n).map(|i| 0.7 - 0.05 * i as f64).collect();
    let diag: Vec<f64> = (0..n).map(|i| 3.0 + 0.2 * i as f64).collect();
    let r: Vec<V3> = (0..n)
        .map(|i| v(i as f64, 1.0, -(i as f64).sqrt()))
        .collect();
    for cyclic in [false, true] {
        let x = if cyclic {
            solve_cyclic_tridiagonal(&sub, &diag, &sup, &r)
        } else {
            solve_tridiagonal(&sub, &diag, &sup, &r)
        };
        for i in 0..n {
            let mut ax = x[i] * diag[i];
            if i > 0 {
                ax += x[i - 1] * sub[i];
            } else if cyclic {
                ax += x[n - 1] * sub[0];
            }
            if i + 1 < n {
                ax += x[i + 1] * sup[i];
            } else if cyclic {
                ax += x[0] * sup[n - 1];
            }
            assert_relative_eq!(ax, r[i], epsilon = TOL);
        }
    }
}

#[test]
fn knot_spacings() {
    let pts = [v(0.0, 0.0, 0.0), v(3.0, 4.0, 0.0), v(3.0, 4.0, 9.0)];
    let table = [
        (Parametrisation::ChordLength, [0.0, 5.0, 14.0]),
        (
            Parametrisation::Centripetal,
            [0.0, 5f64.sqrt(), 5f64.sqrt() + 3.0],
        ),
        (Parametrisation::Uniform, [0.0, 1.0, 2.0]),
    ];
    for (p, want) in table {
        let got = knots(&pts, p);
        for (g, w) in got.iter().zip(want) {
            assert_relative_eq!(*g, w, max_relative = 1e-15);
        }
    }
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let p = v(1.0, 1.0, 0.0);
    let q = v(2.0, 1.0, 0.0);
    let cases: Vec<(Vec<V3>, EndCondition, SplineError)> = vec![
        (
            vec![p],
            EndCondition::Natural,
            SplineError::TooFewPoints { need: 2, got: 1 },
        ),
        (
            vec![p, q],
            EndCondition::Periodic,
            SplineError::TooFewPoints { need: 3, got: 2 },
        ),
        (
            vec![p, q, q],
            EndCondition::Natural,
            SplineError::CoincidentPoints { index: 1, next: 2 },
        ),
        (
            vec![p, q, p],
            EndCondition::Periodic,
            SplineError::CoincidentPoints { index: 2, next: 0 },
        ),
        (
            vec![p, v(f64::NAN, 0.0, 0.0)],
            EndCondition::Natural,
            SplineError::NotFinite { index: 1 },
        ),
    ];
    for (pts, ends, want) in cases {
        let got = CubicSpline::interpolate(&pts, Parametrisation::ChordLength, ends);
        assert_eq!(got, Err(want));
    }
}

#[test]
fn toolpath_pieces_join_without_corners() {
    use nanofeed::units::LengthUnit;
    let pts = wiggly(9);
    let s = CubicSpline::interpolate(&pts, Parametrisation::ChordLength, EndCondition::NotAKnot)
        .unwrap();
    let mut b = ToolpathBuilder::new(LengthUnit::Um, pts[0]);
    let lines: Vec<usize> = (1..=9).collect();
    s.push_to(&mut b, &lines, 50.0);
    let tp = b.finish(9);
    assert_eq!(tp.segments.len(), 8);
    assert_eq!(tp.rest_points.len(), 2, "only Start and End");
    for (i, seg) in tp.segments.iter().enumerate() {
        assert_relative_eq!(seg.curve.start(), pts[i], epsilon = TOL);
        assert_relative_eq!(seg.curve.end(), pts[i + 1], epsilon = 1e-9);
        assert_eq!(seg.meta.line, i + 1);
        assert_eq!(seg.meta.kind, MotionKind::Spline);
    }
}
