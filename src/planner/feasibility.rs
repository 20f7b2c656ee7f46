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
use super::rest_power::RestPower;
use super::samples::SampleSet;
use super::state::{FEASIBLE, search_margin};
use crate::constraints::Constraint;
use crate::kinematics::{PathSample, UMotion, axis_derivatives};

/// Everything needed to judge a motion at a path sample.
pub(crate) struct Checker<'a> {
    pub(crate) constraints: &'a [Box<dyn Constraint>],
    pub(crate) joint: &'a JointLimits,
    pub(crate) chain: ChainRule,
    /// Number of motion orders computed (u̇ … u⁽ⁿ⁾), = number of g derivatives needed.
    pub orders: usize,
    pub m: f64,
    /// u̇ = g^(1/m) and g = u̇^m without `powf` (the search converts a knot's g for every
    /// window trial).
    to_speed: RestPower,
    to_g: RestPower,
    /// Orders of the constraints, cached (a virtual call per constraint per sample otherwise).
    order_of: Vec<usize>,
    /// Indices of the constraints that scale with speed (order ≥ 1). Position-only limits
    /// (travel) are checked before the search and by the dense verification, not per trial.
    speed_dependent: Vec<usize>,
    /// Some speed-dependent constraint reads the axis derivatives (computed once per sample).
    needs_axis: bool,
    /// The search's margin below the limits ([`super::state::search_margin`]).
    pub(crate) margin: f64,
}

impl<'a> Checker<'a> {
    pub(crate) fn new(
        constraints: &'a [Box<dyn Constraint>],
        joint: &'a JointLimits,
        m: f64,
    ) -> Self {
        let mut orders = constraints.iter().map(|c| c.order()).max().unwrap_or(1);
        let margin = search_margin(orders);
        if joint.active() {
            // the joint check also needs the next order (its window term)
            orders = orders.max(3).max(joint.highest_order() + 1);
        }
        let speed_dependent: Vec<usize> = (0..constraints.len())
            .filter(|&i| constraints[i].order() > 0)
            .collect();
        let needs_axis = speed_dependent
            .iter()
            .any(|&i| constraints[i].uses_axis_derivatives());
        Checker {
            constraints,
            joint,
            chain: ChainRule::new(m),
            orders: orders.clamp(1, 5),
            m,
            to_speed: RestPower::new(1.0 / m),
            to_g: RestPower::new(m),
            order_of: constraints.iter().map(|c| c.order().min(5)).collect(),
            speed_dependent,
            needs_axis,
            margin,
        }
    }

    /// A search trial is accepted when every utilisation on its samples is at most this.
    pub(crate) fn search_feasible(&self) -> f64 {
        FEASIBLE - self.margin
    }

    /// u̇ = g^(1/m) (g ≥ 0).
    pub(crate) fn speed_of(&self, g: f64) -> f64 {
        self.to_speed.of(g)
    }

    /// g = u̇^m (u̇ ≥ 0).
    pub(crate) fn g_of(&self, speed: f64) -> f64 {
        self.to_g.of(speed)
    }

    /// How g = u̇^m is evaluated.
    pub(crate) fn g_power(&self) -> RestPower {
        self.to_g
    }

    pub(crate) fn motion(&self, gd: &[f64]) -> UMotion {
        UMotion(self.chain.motion(gd, self.orders))
    }

    /// Largest utilisation per order (index 1 … 5) of the speed-dependent constraints at one
    /// sample; NaN anywhere gives an infinite entry.
    fn by_order(&self, path: &PathSample, m: &UMotion) -> [f64; 6] {
        let axis = self.axis(path, m);
        let mut by_order = [0.0f64; 6];
        for &i in &self.speed_dependent {
            let c = &self.constraints[i];
            let u = c.utilisation_with(path, m, &axis);
            let o = self.order_of[i];
            by_order[o] = if u.is_nan() {
                f64::INFINITY
            } else {
                by_order[o].max(u)
            };
        }
        by_order
    }

    /// The axis derivatives at a sample when some constraint reads them (else a placeholder
    /// no constraint looks at).
    fn axis(&self, path: &PathSample, m: &UMotion) -> [nalgebra::Vector3<f64>; 6] {
        if self.needs_axis {
            axis_derivatives(path, m)
        } else {
            [path.d[0]; 6]
        }
    }

    /// Calls `each(constraint, utilisation)` for every constraint (travel included) at one
    /// sample, the axis derivatives computed once for all (the dense check's per-point work).
    pub(crate) fn each_utilisation(
        &self,
        path: &PathSample,
        m: &UMotion,
        mut each: impl FnMut(&dyn Constraint, f64),
    ) {
        let axis = self.axis(path, m);
        for c in self.constraints {
            each(c.as_ref(), c.utilisation_with(path, m, &axis));
        }
    }

    /// Largest utilisation of the speed-dependent constraints at rest at one sample (their
    /// position-only part: the piezo's static force).
    pub(crate) fn rest_utilisation(&self, path: &PathSample) -> f64 {
        let rest = UMotion::at_rest();
        self.speed_dependent
            .iter()
            .map(|&i| self.constraints[i].utilisation(path, &rest))
            .fold(0.0, f64::max)
    }

    /// Excess max_c U_c^(1/o_c) of the speed-dependent constraints at one sample.
    pub(crate) fn excess(&self, path: &PathSample, m: &UMotion) -> f64 {
        order_excess(&self.by_order(path, m))
    }

    /// Excess of the sampled-joint check at joint pair (l, r).
    pub(crate) fn joint_excess(&self, set: &SampleSet, c: &[f64], j: usize) -> f64 {
        self.joint_utilisation(set, c, j).max(0.0).sqrt()
    }

    fn joint_utilisation(&self, set: &SampleSet, c: &[f64], j: usize) -> f64 {
        let (l, r) = set.joints[j];
        let m = self.motion(&set.g_ders(l, c));
        self.joint.utilisation(&set.path[l], &set.path[r], &m)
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

    /// Is the excess over spans lo..=hi at most `cutoff`? Equal to
    /// `max_util(…) <= cutoff` but compares each order's utilisation with cutoff^o (no roots)
    /// and stops at the first sample over.
    ///
    /// `culprit` is a sample index checked first (the one that failed the last trial of the
    /// same search: a search's failing trials mostly fail at the same sample, so they end after
    /// one evaluation); it is set to the sample that fails this one.
    pub(crate) fn within(
        &self,
        set: &SampleSet,
        c: &[f64],
        (lo, hi): (usize, usize),
        cutoff: f64,
        culprit: &mut usize,
    ) -> bool {
        let mut bound = [0.0f64; 6];
        let mut p = 1.0;
        for b in bound.iter_mut().skip(1) {
            p *= cutoff;
            *b = p;
        }
        let over = |i: usize| {
            let m = self.motion(&set.g_ders(i, c));
            let u = self.by_order(&set.path[i], &m);
            // Where standing still already uses more than the margin allows (a piezo near
            // its retracted end without preload: F = 0 is the envelope's edge), the margin
            // cannot be kept: the limit itself applies there.
            let at_edge = set.rest_floor(i);
            (1..6).any(|o| {
                u[o] > if at_edge > bound[o] {
                    FEASIBLE
                } else {
                    bound[o]
                }
            })
        };
        let range = set.range(lo, hi);
        if range.contains(culprit) && over(*culprit) {
            return false;
        }
        for i in range {
            if i != *culprit && over(i) {
                *culprit = i;
                return false;
            }
        }
        if self.joint.active() {
            for j in set.joint_range(lo, hi) {
                let u = self.joint_utilisation(set, c, j);
                if u.is_nan() || u > bound[2] {
                    return false;
                }
            }
        }
        true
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
