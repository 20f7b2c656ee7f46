//! The double-S: the exact minimum time of a rest-to-rest 1-D move of length L under
//! |ẋ| ≤ v, |ẍ| ≤ a, |x⃛| ≤ j (jerk ∞ gives the trapezoid).
//!
//! The optimum is bang-bang in jerk with plateaus (Biagiotti & Melchiorri, *Trajectory
//! Planning for Automatic Machines and Robots*, §3.4). Its acceleration phase takes
//! - T_acc = v/a + a/j when v·j ≥ a² (the acceleration limit is reached), else 2√(v/j);
//!
//! and covers v·T_acc/2. Then:
//! - L ≥ v·T_acc: T = L/v + T_acc (cruise at v);
//! - else, the peak speed v_p < v: with a reached (L ≥ 2a³/j²)
//!   v_p = (a/2)(√(a²/j² + 4L/a) − a/j), T = 2(v_p/a + a/j);
//! - else jerk alone: T = 4·(L/(2j))^(1/3).

/// Minimum time (s) of a rest-to-rest move of length `l` under speed `v`, acceleration `a`
/// and jerk `j` bounds (all > 0; `j` may be ∞). 0 for l ≤ 0.
pub fn double_s_s(l: f64, v: f64, a: f64, j: f64) -> f64 {
    if l <= 0.0 {
        return 0.0;
    }
    if j.is_infinite() {
        let t_acc = v / a;
        return if l >= v * t_acc {
            l / v + t_acc
        } else {
            2.0 * (l / a).sqrt()
        };
    }
    let t_acc = if v * j >= a * a {
        v / a + a / j
    } else {
        2.0 * (v / j).sqrt()
    };
    if l >= v * t_acc {
        return l / v + t_acc;
    }
    if v * j >= a * a && l >= 2.0 * a.powi(3) / (j * j) {
        let r = a / j;
        let vp = 0.5 * a * ((r * r + 4.0 * l / a).sqrt() - r);
        return 2.0 * (vp / a + r);
    }
    4.0 * (l / (2.0 * j)).cbrt()
}

#[cfg(test)]
mod tests {
    use super::double_s_s;
    use approx::assert_relative_eq;

    /// Each branch against its hand-derived value, and continuity across the branch edges.
    #[test]
    fn branches_and_their_edges() {
        let (v, a, j) = (3000.0, 2.0e5, 5.0e7);
        // cruise: L/v + v/a + a/j
        assert_relative_eq!(double_s_s(1000.0, v, a, j), 1000.0 / v + v / a + a / j);
        // jerk only: L = 2jT³, T = 4·T_j
        let tj: f64 = 1.0e-4;
        assert_relative_eq!(
            double_s_s(2.0 * j * tj.powi(3), v, a, j),
            4.0 * tj,
            max_relative = 1e-12
        );
        // trapezoid without jerk limit
        assert_relative_eq!(double_s_s(1000.0, v, a, f64::INFINITY), 1000.0 / v + v / a);
        assert_relative_eq!(
            double_s_s(20.0, v, a, f64::INFINITY),
            2.0 * (20.0 / a).sqrt()
        );
        // edges: cruise ↔ no cruise (L = v·T_acc), a reached ↔ not (L = 2a³/j²)
        for edge in [v * (v / a + a / j), 2.0 * a.powi(3) / (j * j)] {
            let (lo, hi) = (
                double_s_s(edge * (1.0 - 1e-9), v, a, j),
                double_s_s(edge * (1.0 + 1e-9), v, a, j),
            );
            assert_relative_eq!(lo, hi, max_relative = 1e-7);
        }
        // v·j < a²: T_acc = 2√(v/j)
        let (v2, j2) = (10.0, 1.0e5);
        assert_relative_eq!(double_s_s(100.0, v2, a, j2), 10.0 + 2.0 * (v2 / j2).sqrt());
    }
}
