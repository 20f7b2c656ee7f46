//! The sampled-joint check: what the servo-rate setpoints see at a segment joint.
//!
//! On a cubic toolpath P'' and P''' may jump at a joint, so the axis acceleration and jerk
//! jump there although the feedrate profile is C⁴. The stage is fed samples at period T, and
//! any finite-difference estimate of a higher derivative spreads such a jump over a few samples:
//! a jump Δ_q in the q-th derivative adds Δ_q·(t − t₀)₊^q/q! to the position, whose o-th
//! difference over T is Δ_q·T^(q−o)·Δᵒ[(n − θ)₊^q/q!] (θ ∈ [0, 1): where the joint falls between
//! two samples). The worst case over θ is the coefficient κ(q, o) (computed numerically below):
//! κ(3, 4) = 2/3 (the cubic B-spline's peak: a jerk jump Δj shows a jounce ≈ (2/3)·Δj/T),
//! κ(2, 3) = 3/4, κ(3, 5) ≈ 0.545, …
//!
//! The jump Δ_q ∝ u̇^q is taken at the fastest speed of the o·T window after it,
//! u̇ + |ü|·w + |u⃛|·w²/2 with w = o·T (u̇ changes over the few samples that see the jump; at a
//! speed dip ü = 0 but u⃛ > 0, which alone adds ≈ 1 % to the sampled jounce).
//! The smooth part of the o-th difference is a weighted average of x⁽ᵒ⁾ over the o·T wide
//! window of the difference, so it can exceed the value at the joint by up to (o/2)·T·|x⁽ᵒ⁺¹⁾|.
//!
//! At a joint sample pair (left/right one-sided geometry, one motion), per axis and limited
//! order o ≥ 2:
//!   value_o = max(|x⁽ᵒ⁾_l|, |x⁽ᵒ⁾_r|) + (o/2)·T·max(|x⁽ᵒ⁺¹⁾_l|, |x⁽ᵒ⁺¹⁾_r|)
//!             + Σ_{q<o} κ(q, o)·|x⁽q⁾_r − x⁽q⁾_l|·T^(q−o)
//! and the check's utilisation is value_o / limit_o (conservative: the terms add up).

use crate::kinematics::{PathSample, UMotion, axis_derivatives};

/// θ resolution when maximising the finite-difference response over the joint's phase.
const PHASE_STEPS: usize = 400;

/// Per-axis limits by derivative order (index 1 = velocity … 5 = crackle) and the servo period.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimits {
    pub(crate) period_s: f64,
    pub(crate) limits: [[Option<f64>; 6]; 3],
    kappa: [[f64; 6]; 6],
}

impl JointLimits {
    pub(crate) fn new(period_s: f64, limits: [[Option<f64>; 6]; 3]) -> Self {
        JointLimits {
            period_s,
            limits,
            kappa: *KAPPA.get_or_init(kappa_table),
        }
    }

    /// Highest limited order (0 if none).
    pub(crate) fn highest_order(&self) -> usize {
        (1..6)
            .rev()
            .find(|&o| self.limits.iter().any(|axis| axis[o].is_some()))
            .unwrap_or(0)
    }

    /// True when some order ≥ 3 is limited (only then can a jump at a joint bind).
    pub(crate) fn active(&self) -> bool {
        self.period_s > 0.0
            && self
                .limits
                .iter()
                .any(|axis| axis[3..].iter().any(Option::is_some))
    }

    /// κ(q, o): worst sampled o-th derivative of a unit jump in the q-th derivative (× T^(o−q)).
    #[cfg(test)]
    pub(crate) fn kappa(&self, q: usize, o: usize) -> f64 {
        self.kappa[q][o]
    }

    /// Utilisation of the sampled joint (≤ 1 feasible).
    pub(crate) fn utilisation(&self, left: &PathSample, right: &PathSample, m: &UMotion) -> f64 {
        let dl = axis_derivatives(left, m);
        let dr = axis_derivatives(right, m);
        let t = self.period_s;
        let mut worst: f64 = 0.0;
        for (axis, lim) in self.limits.iter().enumerate() {
            for o in 2..6 {
                let Some(limit) = lim[o] else { continue };
                let mut value = dl[o][axis].abs().max(dr[o][axis].abs());
                if o < 5 {
                    let next = dl[o + 1][axis].abs().max(dr[o + 1][axis].abs());
                    value += 0.5 * o as f64 * t * next;
                }
                let w = o as f64 * t;
                let grow = if m.0[0] > 0.0 {
                    1.0 + (m.0[1].abs() * w + 0.5 * m.0[2].abs() * w * w) / m.0[0]
                } else {
                    1.0
                };
                for q in 1..o {
                    let jump = (dr[q][axis] - dl[q][axis]).abs();
                    if jump > 0.0 {
                        value += self.kappa[q][o]
                            * jump
                            * grow.powi(q as i32)
                            * t.powi(q as i32 - o as i32);
                    }
                }
                worst = worst.max(value / limit);
            }
        }
        worst
    }
}

/// κ(q, o) for 1 ≤ q < o ≤ 5, the same for every stage: computed once per process (on a
/// 384-knot plan it was 4 % of the plan's time).
static KAPPA: std::sync::OnceLock<[[f64; 6]; 6]> = std::sync::OnceLock::new();

fn kappa_table() -> [[f64; 6]; 6] {
    let mut kappa = [[0.0; 6]; 6];
    for (q, row) in kappa.iter_mut().enumerate().skip(1) {
        for (o, k) in row.iter_mut().enumerate().skip(q + 1) {
            *k = response(q, o);
        }
    }
    kappa
}

/// max over θ and n of |Δᵒ f(n)|, f(x) = (x − θ)₊^q / q!.
fn response(q: usize, o: usize) -> f64 {
    let fact: f64 = (1..=q).map(|k| k as f64).product();
    let n_pts = o + q + 3;
    let mut best: f64 = 0.0;
    for step in 0..PHASE_STEPS {
        let theta = step as f64 / PHASE_STEPS as f64;
        let mut f: Vec<f64> = (0..n_pts)
            .map(|n| {
                let x = n as f64 - 1.0 - theta;
                if x > 0.0 {
                    x.powi(q as i32) / fact
                } else {
                    0.0
                }
            })
            .collect();
        for _ in 0..o {
            f = f.windows(2).map(|w| w[1] - w[0]).collect();
        }
        best = best.max(f.iter().fold(0.0f64, |a, v| a.max(v.abs())));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn kappa_matches_b_spline_peaks() {
        let j = JointLimits::new(1e-4, [[None; 6]; 3]);
        assert_relative_eq!(j.kappa(3, 4), 2.0 / 3.0, epsilon = 1e-4);
        assert_relative_eq!(j.kappa(2, 3), 0.75, epsilon = 1e-4);
        assert_relative_eq!(j.kappa(1, 2), 1.0, epsilon = 1e-4);
        // first difference of the sampled quadratic B-spline: max at θ = 1/3 is 2/3
        assert_relative_eq!(j.kappa(2, 4), 2.0 / 3.0, epsilon = 1e-3);
        assert!(!j.active());
    }
}
