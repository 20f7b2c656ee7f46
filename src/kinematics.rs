//! Chain rule from path derivatives and time derivatives of u to axis derivatives.
//!
//! With x = P(u(t)) and primes for d/du:
//! - v = P'u̇
//! - a = P''u̇² + P'ü
//! - j = P'''u̇³ + 3P''u̇ü + P'u⃛
//! - s = P⁗u̇⁴ + 6P'''u̇²ü + P''(3ü² + 4u̇u⃛) + P'u⁗
//! - c = P⁽⁵⁾u̇⁵ + 10P⁗u̇³ü + P'''(15u̇ü² + 10u̇²u⃛) + P''(10üu⃛ + 5u̇u⁗) + P'u⁽⁵⁾
//!
//! Cubic toolpaths have P⁗ = P⁽⁵⁾ = 0 and lines also P'' = P''' = 0; those terms are skipped
//! there (exact arcs have all five).

use nalgebra::Vector3;

/// Path geometry at one parameter value: `d[k]` is the k-th derivative dᵏP/duᵏ (`d[0]` = P).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSample {
    /// Path parameter (stage units, ≈ arc length).
    pub u: f64,
    /// `d[k]` = dᵏP/duᵏ for k = 0 … 5 (stage units per unit of u to the k).
    pub d: [Vector3<f64>; 6],
    /// Tangential speed cap of the block at this sample (stage units/s); infinite if none.
    pub feed_cap: f64,
}

/// Time derivatives of the path parameter: `[u̇, ü, u⃛, u⁗, u⁽⁵⁾]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UMotion(pub [f64; 5]);

impl UMotion {
    /// All derivatives zero: standing still.
    pub fn at_rest() -> Self {
        UMotion([0.0; 5])
    }
    /// u̇, the parameter speed (stage units/s).
    pub fn ud(&self) -> f64 {
        self.0[0]
    }
}

/// Axis derivatives `[x, v, a, j, s, c]` (position up to crackle) at a sample. The terms of
/// path derivatives that are zero are skipped (lines have P'' = P''' = 0, cubic pieces
/// P⁗ = P⁽⁵⁾ = 0): the search evaluates this at every sample of every trial.
pub fn axis_derivatives(s: &PathSample, m: &UMotion) -> [Vector3<f64>; 6] {
    let [p0, p1, p2, p3, p4, p5] = s.d;
    let [u1, u2, u3, u4, u5] = m.0;
    let zero = Vector3::zeros();
    let higher = p4 != zero || p5 != zero;
    if !higher && p2 == zero && p3 == zero {
        return [p0, p1 * u1, p1 * u2, p1 * u3, p1 * u4, p1 * u5];
    }
    let v = p1 * u1;
    let a = p2 * (u1 * u1) + p1 * u2;
    let j = p3 * (u1 * u1 * u1) + p2 * (3.0 * u1 * u2) + p1 * u3;
    let mut snap = p3 * (6.0 * u1 * u1 * u2) + p2 * (3.0 * u2 * u2 + 4.0 * u1 * u3) + p1 * u4;
    let mut crackle = p3 * (15.0 * u1 * u2 * u2 + 10.0 * u1 * u1 * u3)
        + p2 * (10.0 * u2 * u3 + 5.0 * u1 * u4)
        + p1 * u5;
    if higher {
        let u1_3 = u1 * u1 * u1;
        snap += p4 * (u1_3 * u1);
        crackle += p5 * (u1_3 * u1 * u1) + p4 * (10.0 * u1_3 * u2);
    }
    [p0, v, a, j, snap, crackle]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Checks the chain rule against a closed form: P(u) = (u², u³, sin u) along u(t) = t + t³/3.
    #[test]
    fn chain_rule_matches_closed_form() {
        for &t in &[0.0, 0.3, 0.7, 1.1] {
            let u = t + t * t * t / 3.0;
            let m = UMotion([1.0 + t * t, 2.0 * t, 2.0, 0.0, 0.0]);
            let d = [
                Vector3::new(u * u, u.powi(3), u.sin()),
                Vector3::new(2.0 * u, 3.0 * u * u, u.cos()),
                Vector3::new(2.0, 6.0 * u, -u.sin()),
                Vector3::new(0.0, 6.0, -u.cos()),
                Vector3::new(0.0, 0.0, u.sin()),
                Vector3::new(0.0, 0.0, u.cos()),
            ];
            let s = PathSample {
                u,
                d,
                feed_cap: f64::INFINITY,
            };
            let got = axis_derivatives(&s, &m);
            // Numerical time derivatives of x(t) by central differences of the closed form.
            let x = |t: f64| {
                let u = t + t * t * t / 3.0;
                Vector3::new(u * u, u.powi(3), u.sin())
            };
            let h = 1e-3;
            let fd1 = (x(t + h) - x(t - h)) / (2.0 * h);
            let fd2 = (x(t + h) - 2.0 * x(t) + x(t - h)) / (h * h);
            let fd3 = (x(t + 2.0 * h) - 2.0 * x(t + h) + 2.0 * x(t - h) - x(t - 2.0 * h))
                / (2.0 * h * h * h);
            for k in 0..3 {
                assert_relative_eq!(got[1][k], fd1[k], epsilon = 1e-5, max_relative = 1e-5);
                assert_relative_eq!(got[2][k], fd2[k], epsilon = 1e-4, max_relative = 1e-4);
                assert_relative_eq!(got[3][k], fd3[k], epsilon = 1e-3, max_relative = 1e-3);
            }
        }
    }

    /// The full Faà di Bruno sums, term by term (the reference for the shortcuts).
    fn full(s: &PathSample, m: &UMotion) -> [Vector3<f64>; 6] {
        let [p0, p1, p2, p3, p4, p5] = s.d;
        let [u1, u2, u3, u4, u5] = m.0;
        [
            p0,
            p1 * u1,
            p2 * u1.powi(2) + p1 * u2,
            p3 * u1.powi(3) + p2 * (3.0 * u1 * u2) + p1 * u3,
            p4 * u1.powi(4)
                + p3 * (6.0 * u1 * u1 * u2)
                + p2 * (3.0 * u2 * u2 + 4.0 * u1 * u3)
                + p1 * u4,
            p5 * u1.powi(5)
                + p4 * (10.0 * u1.powi(3) * u2)
                + p3 * (15.0 * u1 * u2 * u2 + 10.0 * u1 * u1 * u3)
                + p2 * (10.0 * u2 * u3 + 5.0 * u1 * u4)
                + p1 * u5,
        ]
    }

    /// Lines (P'' … P⁽⁵⁾ = 0), cubic pieces (P⁗ = P⁽⁵⁾ = 0), a piece with only P⁽⁵⁾ and a
    /// general one: the skipped terms change nothing.
    #[test]
    fn skipped_terms_are_exact() {
        let v = |a: f64, b: f64, c: f64| Vector3::new(a, b, c);
        let zero = Vector3::zeros();
        let general = [
            v(1.0, 2.0, 3.0),
            v(0.6, -0.8, 0.0),
            v(3.0, -1.0, 2.0),
            v(-7.0, 0.5, 1.0),
            v(11.0, 4.0, -2.0),
            v(-5.0, 9.0, 0.3),
        ];
        let shapes = [
            [general[0], general[1], zero, zero, zero, zero],
            [general[0], general[1], general[2], general[3], zero, zero],
            [general[0], general[1], zero, zero, zero, general[5]],
            general,
        ];
        let m = UMotion([2.5, -40.0, 3e3, -2e5, 7e6]);
        for d in shapes {
            let s = PathSample {
                u: 0.3,
                d,
                feed_cap: f64::INFINITY,
            };
            let (got, want) = (axis_derivatives(&s, &m), full(&s, &m));
            for o in 0..6 {
                for k in 0..3 {
                    assert_relative_eq!(got[o][k], want[o][k], max_relative = 1e-14);
                }
            }
        }
    }
}
