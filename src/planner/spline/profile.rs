//! The planned feedrate of one section: g(u) = u̇^m as a clamped quintic B-spline, evaluated
//! through the chain rule ([`crate::planner::spline::chain_rule`]) as a [`crate::trajectory::Profile`].
//!
//! u̇ = g^(1/m), ü = ½ d(u̇²)/du, and each higher order is u̇·d/du of the previous one. The ends
//! are rest points (g = 0, g' > 0), so u̇ ∝ (u − u₀)^(1/m) there and the traverse time is finite.

use crate::kinematics::UMotion;
use crate::planner::spline::basis::{KnotVector, ORDER};
use crate::planner::spline::chain_rule::ChainRule;
use crate::planner::spline::rest_power::RestPower;
use crate::trajectory::{Profile, ProfileSource};

/// A section's feedrate: a clamped quintic B-spline in g = u̇^m over u, at rest at both ends.
#[derive(Debug, Clone)]
pub struct SplineProfile {
    kv: KnotVector,
    m: f64,
    chain: ChainRule,
    power: RestPower,
    /// Per span, the Taylor coefficients g⁽ᵏ⁾/k! at one of its ends (one-sided): the end where
    /// g is smaller, so g stays exact to rounding where it goes to 0 at a rest (a sum of
    /// O(max g) terms that cancel would not). One end, not both: 48 bytes a span, kept for
    /// every section of a program until its file is written.
    taylor: Vec<[f64; ORDER]>,
    /// Per span, whether its Taylor coefficients are at its right end.
    at_right: Vec<bool>,
}

impl SplineProfile {
    pub(crate) fn new(kv: KnotVector, c: Vec<f64>, m: f64) -> Self {
        let (taylor, at_right) = (0..kv.spans())
            .map(|s| {
                let (u0, u1) = kv.span_range(s);
                let (left, right) = (taylor_at(&kv, &c, s, u0), taylor_at(&kv, &c, s, u1));
                if right[0].abs() < left[0].abs() {
                    (right, true)
                } else {
                    (left, false)
                }
            })
            .unzip();
        SplineProfile {
            kv,
            m,
            chain: ChainRule::new(m),
            power: RestPower::new(1.0 / m),
            taylor,
            at_right,
        }
    }

    /// [g, g', …, g⁽⁴⁾] at u (inside the range) from the span's Taylor coefficients.
    pub(crate) fn g_ders(&self, u: f64, nd: usize) -> [f64; ORDER] {
        self.g_ders_in(self.kv.span_of(u), u, nd)
    }

    /// The span [`SplineProfile::g_ders`] evaluates u in, searched forward from span `from`
    /// (≤ that span): O(1) for a march along the section.
    pub(crate) fn span_from(&self, from: usize, u: f64) -> usize {
        let br = self.kv.breaks();
        let mut s = from.min(self.kv.spans() - 1);
        while s + 1 < self.kv.spans() && br[s + 1] <= u {
            s += 1;
        }
        s
    }

    /// [`SplineProfile::g_ders`] on span `s` (the one holding u).
    pub(crate) fn g_ders_in(&self, s: usize, u: f64, nd: usize) -> [f64; ORDER] {
        let (u0, u1) = self.kv.span_range(s);
        let a = &self.taylor[s];
        let x = if self.at_right[s] { u - u1 } else { u - u0 };
        let mut out = [0.0; ORDER];
        for (k, o) in out.iter_mut().enumerate().take(nd) {
            // d^k/dx^k Σ aⱼ xʲ = Σ_{j≥k} j!/(j−k)! aⱼ x^(j−k)
            let mut acc = 0.0;
            for j in (k..ORDER).rev() {
                acc = acc * x + a[j] * FALLING[j][k];
            }
            *o = acc;
        }
        out
    }
}

/// j!/(j−k)! for j, k < 6.
const FALLING: [[f64; ORDER]; ORDER] = [
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 2.0, 2.0, 0.0, 0.0, 0.0],
    [1.0, 3.0, 6.0, 6.0, 0.0, 0.0],
    [1.0, 4.0, 12.0, 24.0, 24.0, 0.0],
    [1.0, 5.0, 20.0, 60.0, 120.0, 120.0],
];

/// Taylor coefficients g⁽ᵏ⁾(u)/k! of span s's polynomial at u.
fn taylor_at(kv: &KnotVector, c: &[f64], s: usize, u: f64) -> [f64; ORDER] {
    let ders = kv.basis_ders(s, u, ORDER);
    let mut out = [0.0; ORDER];
    let mut factorial = 1.0;
    for (k, o) in out.iter_mut().enumerate() {
        if k > 0 {
            factorial *= k as f64;
        }
        let d: f64 = ders[k]
            .iter()
            .zip(&c[s..s + ORDER])
            .map(|(n, c)| n * c)
            .sum();
        *o = d / factorial;
    }
    out
}

impl Profile for SplineProfile {
    fn u_range(&self) -> (f64, f64) {
        (self.kv.a(), self.kv.b())
    }

    fn motion(&self, u: f64) -> UMotion {
        let u = u.clamp(self.kv.a(), self.kv.b());
        let gd = self.g_ders(u, 5);
        UMotion(self.chain.motion(&gd, 5))
    }

    fn speed(&self, u: f64) -> f64 {
        let u = u.clamp(self.kv.a(), self.kv.b());
        self.power.of(self.g_ders(u, 1)[0].max(0.0))
    }

    fn breaks(&self) -> Vec<f64> {
        let br = self.kv.breaks();
        br[1..br.len() - 1].to_vec()
    }

    fn rest_exponent(&self) -> f64 {
        self.m
    }
}

/// A section's feedrate as its B-spline alone (knots and coefficients, ~16 bytes a span): the
/// [`SplineProfile`] with its Taylor form is built from it when the section is sampled.
pub(crate) struct SplineSource {
    pub(crate) kv: KnotVector,
    pub(crate) c: Vec<f64>,
    pub(crate) m: f64,
}

impl ProfileSource for SplineSource {
    fn build(&self) -> Box<dyn Profile> {
        Box::new(SplineProfile::new(self.kv.clone(), self.c.clone(), self.m))
    }

    fn u_range(&self) -> (f64, f64) {
        (self.kv.a(), self.kv.b())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The forward span search of a march gives `span_of`'s span, breaks and both ends included.
    #[test]
    fn forward_span_search_matches_span_of() {
        let kv = KnotVector::clamped(2.0, 5.0, &[2.1, 2.9, 3.5, 4.7, 4.95]);
        let profile = SplineProfile::new(kv.clone(), vec![1.0; kv.controls()], 2.0);
        let mut us: Vec<f64> = (0..=300).map(|k| 2.0 + 3.0 * k as f64 / 300.0).collect();
        us.extend(kv.breaks());
        us.sort_by(f64::total_cmp);
        let mut s = 0;
        for u in us {
            s = profile.span_from(s, u);
            assert_eq!(s, kv.span_of(u), "u = {u}");
        }
    }

    /// The Taylor form agrees with the B-spline's own evaluation on every span, and stays
    /// exact (relative) next to both rests, where g → 0.
    #[test]
    fn taylor_form_matches_the_b_spline() {
        let kv = KnotVector::clamped(2.0, 5.0, &[2.1, 2.9, 3.5, 4.7, 4.95]);
        let c: Vec<f64> = (0..kv.controls())
            .map(|i| {
                if i == 0 || i + 1 == kv.controls() {
                    0.0
                } else {
                    1.0 + 0.3 * i as f64
                }
            })
            .collect();
        let p = SplineProfile::new(kv.clone(), c.clone(), 1.25);
        for k in 0..=300 {
            let u = 2.0 + 3.0 * k as f64 / 300.0;
            let want = kv.eval(&c, u, 5);
            let got = p.g_ders(u, 5);
            for d in 0..5 {
                assert_relative_eq!(got[d], want[d], epsilon = 1e-9, max_relative = 1e-10);
            }
        }
        for x in [1e-12, 1e-9, 1e-6] {
            for u in [2.0 + x, 5.0 - x] {
                let want = kv.eval(&c, u, 1)[0];
                assert_relative_eq!(p.g_ders(u, 1)[0], want, max_relative = 1e-9);
            }
        }
    }
}
