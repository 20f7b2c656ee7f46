//! Feasibility of a profile on a set of samples: the stage's constraints C(u, u̇, ü, …) ≤ 0
//! as utilisations ≤ 1, plus the sampled-joint check ([`crate::planner::feasibility::joint`]) at joint pairs.
//!
//! The motion [u̇, ü, …] at a sample comes from g and its u-derivatives by the chain rule
//! ([`crate::planner::spline::chain_rule`]); only the orders some constraint needs are computed.
//!
//! The search works with the *excess* E = max_c U_c^(1/o_c) (o_c the constraint's order)
//! rather than the utilisation U: E ≤ 1 ⇔ every U ≤ 1, and since stretching time uniformly by
//! 1/λ scales an order-o quantity by λ^o, 1/E is exactly the uniform speed factor that makes a
//! sample feasible. Repairs use that. The sampled-joint terms mix orders (a jerk jump seen as
//! jounce scales as λ³, an acceleration jump as λ²), so its excess is U^(1/2), conservative.
//!
//! On a line sample (P'' = … = P⁽⁵⁾ = 0) every axis quantity of order o is P'·u⁽ᵒ⁾, so a
//! per-axis limit's utilisation is |u⁽ᵒ⁾|·w and the piezo envelope's is |a + b·u̇ + c·ü| per
//! axis, with w, a, b, c fixed by the sample ([`Constraint::line_weight`],
//! [`Constraint::line_rows`]). The sample set keeps them, and the search's trials evaluate
//! those forms there instead of the axis derivatives (the same values up to rounding, far
//! cheaper; the measurement is in docs/planner.md's design log).

use crate::constraints::{Constraint, LineRow, PhaseRow, on_line};
use crate::kinematics::{PathSample, UMotion, axis_derivatives};
use crate::planner::feasibility::joint::JointLimits;
use crate::planner::feasibility::margin::{FEASIBLE, search_margin};
use crate::planner::feasibility::samples::SampleSet;
use crate::planner::spline::chain_rule::ChainRule;
use crate::planner::spline::rest_power::RestPower;

/// Everything needed to judge a motion at a path sample.
pub(crate) struct Checker<'a> {
    pub(crate) constraints: &'a [Box<dyn Constraint>],
    pub(crate) joint: &'a JointLimits,
    pub(crate) chain: ChainRule,
    /// Number of motion orders computed (u̇ … u⁽ⁿ⁾), = number of g derivatives needed.
    pub orders: usize,
    /// Path derivatives P, P', … the dense check computes: up to the highest of the
    /// constraints' orders and the motion orders (the axis derivatives are formed up to those).
    pub(crate) path_derivatives: usize,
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
    /// The search's margin below the limits ([`crate::planner::feasibility::margin::search_margin`]).
    pub(crate) margin: f64,
    /// Speed-dependent constraints of order 2 without a line weight but with line rows…
    line_rowed: Vec<usize>,
    /// …and those with neither (evaluated in full at line samples too), and whether one of
    /// them reads the axis derivatives.
    line_general: Vec<usize>,
    line_general_axis: bool,
    /// g = u̇² and every speed-dependent constraint has second-order rows
    /// ([`Constraint::phase_rows`]), no joint check: a single knot's largest feasible value
    /// has a closed form ([`crate::planner::search::exact_raise`]).
    pub(crate) phase_rowed: bool,
}

impl<'a> Checker<'a> {
    pub(crate) fn new(
        constraints: &'a [Box<dyn Constraint>],
        joint: &'a JointLimits,
        (m, tolerance): (f64, f64),
    ) -> Self {
        let constraint_order = constraints.iter().map(|c| c.order()).max().unwrap_or(1);
        let mut orders = constraint_order;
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
        let probe = line_probe();
        let (line_rowed, line_general): (Vec<usize>, Vec<usize>) = speed_dependent
            .iter()
            .copied()
            .filter(|&i| constraints[i].line_weight(&probe).is_none())
            .partition(|&i| {
                constraints[i].order() == 2 && constraints[i].line_rows(&probe, &mut Vec::new())
            });
        let line_general_axis = line_general
            .iter()
            .any(|&i| constraints[i].uses_axis_derivatives());
        // The margin follows the constraints' own highest order, not the joint check's
        // (which is active only with limits of order ≥ 3 anyway).
        let homogeneous = line_rowed.is_empty() && line_general.is_empty();
        let margin = search_margin(constraint_order, homogeneous, tolerance);
        let phase_rowed = m == 2.0
            && orders >= 2
            && !joint.active()
            && speed_dependent.iter().all(|&i| {
                constraints[i].order() <= 2 && constraints[i].phase_rows(&probe, &mut Vec::new())
            });
        Checker {
            constraints,
            joint,
            chain: ChainRule::new(m),
            orders: orders.clamp(1, 5),
            path_derivatives: (orders.clamp(1, 5).max(constraint_order) + 1).min(6),
            m,
            to_speed: RestPower::new(1.0 / m),
            to_g: RestPower::new(m),
            order_of: constraints.iter().map(|c| c.order().min(5)).collect(),
            speed_dependent,
            needs_axis,
            margin,
            line_rowed,
            line_general,
            line_general_axis,
            phase_rowed,
        }
    }

    /// Appends the second-order rows of every speed-dependent constraint at a sample (see
    /// [`Self::phase_rowed`]).
    pub(crate) fn phase_rows(&self, path: &PathSample, rows: &mut Vec<PhaseRow>) {
        for &i in &self.speed_dependent {
            self.constraints[i].phase_rows(path, rows);
        }
    }

    /// At a line sample, the largest line weight per order of the speed-dependent constraints
    /// that have one ([`Constraint::line_weight`]), the order-2 rows of those that have them
    /// appended to `rows` ([`Constraint::line_rows`]); None elsewhere.
    pub(crate) fn line_form(&self, path: &PathSample, rows: &mut Vec<LineRow>) -> Option<[f64; 6]> {
        if !on_line(path) {
            return None;
        }
        let mut w = [0.0f64; 6];
        for &i in &self.speed_dependent {
            if let Some(wi) = self.constraints[i].line_weight(path) {
                let o = self.order_of[i];
                w[o] = w[o].max(wi);
            }
        }
        for &i in &self.line_rowed {
            self.constraints[i].line_rows(path, rows);
        }
        Some(w)
    }

    /// [`Self::by_order`] at a line sample of form (`w`, `rows`) ([`Self::line_form`]): the
    /// weighted orders as |u⁽ᵒ⁾|·wₒ, the rows as |a + b·u̇ + c·ü|, the other constraints in
    /// full.
    fn by_order_line(
        &self,
        path: &PathSample,
        m: &UMotion,
        (w, rows): (&[f64; 6], &[LineRow]),
    ) -> [f64; 6] {
        let mut by_order = [0.0f64; 6];
        for (o, &wo) in w.iter().enumerate().skip(1) {
            if wo > 0.0 {
                fold_in(&mut by_order, o, m.0[o - 1].abs() * wo);
            }
        }
        for r in rows {
            fold_in(
                &mut by_order,
                2,
                (r[0] + r[1] * m.0[0] + r[2] * m.0[1]).abs(),
            );
        }
        if !self.line_general.is_empty() {
            let axis = if self.line_general_axis {
                axis_derivatives(path, m)
            } else {
                [path.d[0]; 6]
            };
            self.fold_full(&mut by_order, &self.line_general, (path, m, &axis));
        }
        by_order
    }

    /// Folds the full utilisations of the constraints `which` (indices) into `by_order`.
    fn fold_full(
        &self,
        by_order: &mut [f64; 6],
        which: &[usize],
        (path, m, axis): (&PathSample, &UMotion, &[nalgebra::Vector3<f64>; 6]),
    ) {
        for &i in which {
            let u = self.constraints[i].utilisation_with(path, m, axis);
            fold_in(by_order, self.order_of[i], u);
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
        self.fold_full(&mut by_order, &self.speed_dependent, (path, m, &axis));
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
    /// `max_util(…) <= cutoff` (up to rounding at line samples, which use their line forms) but
    /// compares each order's utilisation with cutoff^o (no roots) and stops at the first sample
    /// over.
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
            let u = match set.line_form(i) {
                Some(form) => self.by_order_line(&set.path[i], &m, form),
                None => self.by_order(&set.path[i], &m),
            };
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

/// Folds utilisation u of order o into `by_order` (NaN counts as infinite).
fn fold_in(by_order: &mut [f64; 6], o: usize, u: f64) {
    by_order[o] = if u.is_nan() {
        f64::INFINITY
    } else {
        by_order[o].max(u)
    };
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

/// A point of the line P(u) = u·x̂ (for asking constraints whether they have a line weight).
fn line_probe() -> PathSample {
    let zero = nalgebra::Vector3::zeros();
    PathSample {
        u: 0.0,
        d: [zero, nalgebra::Vector3::x(), zero, zero, zero, zero],
        feed_cap: f64::INFINITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::for_stage;
    use crate::planner::types::DEFAULT_TOLERANCE;
    use crate::stage::Stage;
    use approx::assert_relative_eq;
    use nalgebra::Vector3;

    /// At line samples the weighted evaluation (the piezo by its rows) gives every order's
    /// utilisation of the full one, on the built-in stage (all five orders and the piezo).
    #[test]
    fn line_evaluation_matches_the_full_one() {
        let stage = Stage::builtin_default();
        let constraints = for_stage(&stage);
        let joint = JointLimits::new(1e-4, [[None; 6]; 3]);
        let chk = Checker::new(&constraints, &joint, (1.25, DEFAULT_TOLERANCE));
        assert!(chk.line_general.is_empty(), "every limit has a line form");
        let zero = Vector3::zeros();
        let points = [
            ([20.0, 60.0, 0.0], [0.6, 0.8, 0.0]),
            ([90.0, 3.0, 0.0], [-1.0, 0.0, 0.0]),
        ];
        let motions = [
            UMotion([900.0, 1.2e5, -2.0e7, 4.0e10, 1.0e14]),
            UMotion([3.0, -2.0e3, 5.0e6, -1.0e10, -2.0e13]),
        ];
        for (x, dir) in points {
            let s = PathSample {
                u: 0.5,
                d: [Vector3::from(x), Vector3::from(dir), zero, zero, zero, zero],
                feed_cap: 600.0,
            };
            let mut rows = Vec::new();
            let w = chk.line_form(&s, &mut rows).expect("a line sample");
            assert_eq!(rows.len(), 2, "one piezo row per axis");
            for m in &motions {
                let line = chk.by_order_line(&s, m, (&w, &rows));
                let full = chk.by_order(&s, m);
                for o in 1..6 {
                    assert_relative_eq!(line[o], full[o], max_relative = 1e-12);
                }
            }
        }
        let mut arc = PathSample {
            u: 0.5,
            d: [
                Vector3::new(1.0, 1.0, 0.0),
                Vector3::x(),
                zero,
                zero,
                zero,
                zero,
            ],
            feed_cap: 600.0,
        };
        arc.d[2] = Vector3::new(0.0, 0.04, 0.0);
        assert!(chk.line_form(&arc, &mut Vec::new()).is_none());
    }

    /// A limit on |jerk| of the path's x axis with neither line form (the trait's default).
    struct JerkWithoutLineForm;
    impl Constraint for JerkWithoutLineForm {
        fn name(&self) -> &'static str {
            "test jerk"
        }
        fn order(&self) -> usize {
            3
        }
        fn utilisation(&self, sample: &PathSample, motion: &UMotion) -> f64 {
            axis_derivatives(sample, motion)[3][0].abs() / 1e6
        }
    }

    /// A constraint without a line form is evaluated in full at line samples, beside the
    /// weighted ones: the line evaluation still equals the full one, and its order is the
    /// largest of the two there.
    #[test]
    fn constraints_without_line_forms_are_evaluated_in_full() {
        let stage = Stage::builtin_default();
        let mut constraints = for_stage(&stage);
        constraints.push(Box::new(JerkWithoutLineForm));
        let joint = JointLimits::new(1e-4, [[None; 6]; 3]);
        let chk = Checker::new(&constraints, &joint, (1.25, DEFAULT_TOLERANCE));
        assert_eq!(chk.line_general, vec![constraints.len() - 1]);
        let zero = Vector3::zeros();
        let s = PathSample {
            u: 0.5,
            d: [
                Vector3::new(50.0, 50.0, 0.0),
                Vector3::new(0.8, 0.6, 0.0),
                zero,
                zero,
                zero,
                zero,
            ],
            feed_cap: f64::INFINITY,
        };
        let mut rows = Vec::new();
        let w = chk.line_form(&s, &mut rows).expect("a line sample");
        let m = UMotion([900.0, 1.2e5, -2.0e9, 4.0e10, 1.0e14]);
        let line = chk.by_order_line(&s, &m, (&w, &rows));
        let full = chk.by_order(&s, &m);
        for o in 1..6 {
            assert_relative_eq!(line[o], full[o], max_relative = 1e-12);
        }
        // the test jerk (0.8·2e9/1e6 = 1600) dominates the stage's own jerk limit here
        assert_relative_eq!(line[3], 1600.0, max_relative = 1e-12);
    }
}
