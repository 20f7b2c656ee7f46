//! Feasibility of a profile on a set of samples: the stage's constraints C(u, u̇, ü, …) ≤ 0
//! as utilisations ≤ 1, plus the sampled-joint check ([`super::joint`]) at joint pairs.
//!
//! The motion [u̇, ü, …] at a sample comes from g and its u-derivatives by the chain rule
//! ([`super::motion`]); only the orders some constraint needs are computed.
//!
//! The search works with the *excess* E = max_c U_c^(1/o_c) (o_c the constraint's order)
//! rather than the utilisation U: E ≤ 1 ⇔ every U ≤ 1, and since stretching time uniformly by
//! 1/λ scales an order-o quantity by λ^o, 1/E is exactly the uniform speed factor that makes a
//! sample feasible. Repairs use that. The sampled-joint terms mix orders (a jerk jump seen as
//! jounce scales as λ³, an acceleration jump as λ²), so its excess is U^(1/2), conservative.

use super::joint::JointLimits;
use super::motion::ChainRule;
use super::samples::SampleSet;
use crate::constraints::Constraint;
use crate::kinematics::{PathSample, UMotion};

/// Everything needed to judge a motion at a path sample.
pub(crate) struct Checker<'a> {
    pub(crate) constraints: &'a [Box<dyn Constraint>],
    pub(crate) joint: &'a JointLimits,
    pub(crate) chain: ChainRule,
    /// Number of motion orders computed (u̇ … u⁽ⁿ⁾), = number of g derivatives needed.
    pub(crate) orders: usize,
    pub(crate) m: f64,
}

impl<'a> Checker<'a> {
    pub(crate) fn new(
        constraints: &'a [Box<dyn Constraint>],
        joint: &'a JointLimits,
        m: f64,
    ) -> Self {
        let mut orders = constraints.iter().map(|c| c.order()).max().unwrap_or(1);
        if joint.active() {
            // the joint check also needs the next order (its window term)
            orders = orders.max(3).max(joint.highest_order() + 1);
        }
        Checker {
            constraints,
            joint,
            chain: ChainRule::new(m),
            orders: orders.clamp(1, 5),
            m,
        }
    }

    pub(crate) fn motion(&self, gd: &[f64]) -> UMotion {
        UMotion(self.chain.motion(gd, self.orders))
    }

    /// Excess max_c U_c^(1/o_c) of all constraints at one sample.
    pub(crate) fn excess(&self, path: &PathSample, m: &UMotion) -> f64 {
        let mut by_order = [0.0f64; 6];
        for c in self.constraints {
            let u = c.utilisation(path, m);
            if u.is_nan() {
                return f64::INFINITY;
            }
            let o = c.order();
            if o == 0 {
                // Position-only limits (travel) do not scale with speed: pass or fail.
                if u > 1.0 {
                    return f64::INFINITY;
                }
                continue;
            }
            let o = o.min(5);
            by_order[o] = by_order[o].max(u);
        }
        order_excess(&by_order)
    }

    /// Excess of the sampled-joint check at joint pair (l, r).
    pub(crate) fn joint_excess(&self, set: &SampleSet, c: &[f64], j: usize) -> f64 {
        let (l, r) = set.joints[j];
        let m = self.motion(&set.g_ders(l, c));
        self.joint
            .utilisation(&set.path[l], &set.path[r], &m)
            .max(0.0)
            .sqrt()
    }

    /// Largest excess over spans lo..=hi (samples and joints); stops early once it
    /// exceeds `cutoff`.
    pub(crate) fn max_util(
        &self,
        set: &SampleSet,
        c: &[f64],
        lo: usize,
        hi: usize,
        cutoff: f64,
    ) -> f64 {
        let mut worst: f64 = 0.0;
        for i in set.range(lo, hi) {
            let m = self.motion(&set.g_ders(i, c));
            worst = worst.max(self.excess(&set.path[i], &m));
            if worst > cutoff {
                return worst;
            }
        }
        if self.joint.active() {
            for j in set.joint_range(lo, hi) {
                worst = worst.max(self.joint_excess(set, c, j));
                if worst > cutoff {
                    return worst;
                }
            }
        }
        worst
    }
}

/// max over orders o of U_o^(1/o) from the largest utilisation per order.
pub(crate) fn order_excess(by_order: &[f64; 6]) -> f64 {
    let mut e = by_order[1];
    if by_order[2] > 0.0 {
        e = e.max(by_order[2].sqrt());
    }
    if by_order[3] > 0.0 {
        e = e.max(by_order[3].cbrt());
    }
    if by_order[4] > 0.0 {
        e = e.max(by_order[4].sqrt().sqrt());
    }
    if by_order[5] > 0.0 {
        e = e.max(by_order[5].powf(0.2));
    }
    e
}
