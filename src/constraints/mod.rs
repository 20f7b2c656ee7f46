//! Constraints in the paper's form C(u, u̇, ü, u⃛, …) ≤ 0, evaluated on plain data at one path
//! sample. A constraint knows nothing about the search that uses it; adding one touches no
//! planner code (see [`for_stage`]).
//!
//! One file per constraint: [`travel`] (order 0), `velocity`, `feed` (order 1),
//! `acceleration`, `piezo` (order 2), [`higher_order`] (jerk, jounce, crackle: orders 3–5,
//! one parameterised constraint per order).
//! Axis derivatives come from the chain rule (`kinematics::axis_derivatives`); the order ≤ 2
//! constraints use its first terms directly, v = P'u̇ and a = P''u̇² + P'ü (see
//! [`axis_velocity`], [`axis_acceleration`]), which are cheaper and equal.
//!
//! Absent axes: the constraints limit only the stage's present axes; a toolpath that moves
//! along an absent axis is rejected before planning by [`travel::check_travel`].

pub(crate) mod acceleration;
pub(crate) mod feed;
pub mod higher_order;
pub(crate) mod piezo;
pub mod travel;
pub(crate) mod velocity;

use crate::kinematics::{PathSample, UMotion};
use crate::stage::Stage;
use nalgebra::Vector3;

/// One limit of the stage, evaluated at a path sample.
pub trait Constraint: Send + Sync {
    /// Short name for reports, e.g. `"acceleration"`.
    fn name(&self) -> &'static str;

    /// Highest time derivative of u involved: 1 (u̇) … 5 (u⁽⁵⁾).
    fn order(&self) -> usize;

    /// Utilisation at the sample: the largest |quantity| / limit over what it limits
    /// (≤ 1 is feasible).
    fn utilisation(&self, sample: &PathSample, motion: &UMotion) -> f64;

    /// True when [`Self::utilisation_with`] reads the axis derivatives, so that a caller
    /// checking many constraints at one sample computes them once for all.
    fn uses_axis_derivatives(&self) -> bool {
        false
    }

    /// The utilisation given `axis` = `kinematics::axis_derivatives(sample, motion)`, already
    /// computed by the caller (equal to [`Self::utilisation`]; the default ignores `axis`).
    fn utilisation_with(
        &self,
        sample: &PathSample,
        motion: &UMotion,
        _axis: &[Vector3<f64>; 6],
    ) -> f64 {
        self.utilisation(sample, motion)
    }

    /// For constraints of order ≤ 2, the admissible interval of ü at speed u̇ (used by the
    /// time-optimal reference). `lo > hi` means u̇ itself is infeasible. `None` for order > 2.
    fn ddu_bounds(&self, _sample: &PathSample, _ud: f64) -> Option<(f64, f64)> {
        None
    }

    /// For constraints of order ≤ 1 that can say so in closed form: the largest admissible u̇
    /// at the sample (0 if none); below it the constraint does not restrict ü. Consistently
    /// `Some` or `None` for a given constraint. Lets the reference find the maximum-velocity
    /// curve without bisecting on a yes/no answer.
    fn ud_max(&self, _sample: &PathSample) -> Option<f64> {
        None
    }

    /// At a sample on a line (P'' = … = P⁽⁵⁾ = 0, so every axis quantity of order o is
    /// P'·u⁽ᵒ⁾): the weight w with utilisation = |u⁽ᵒ⁾|·w (o the constraint's order), for
    /// constraints of that form. Consistently `Some` or `None` for a given constraint (`None`:
    /// position-dependent forms such as the piezo envelope). The search computes w once per
    /// sample, so that a trial there costs one product instead of the axis derivatives.
    fn line_weight(&self, _sample: &PathSample) -> Option<f64> {
        None
    }

    /// At a line sample, for an order-2 constraint whose utilisation there is
    /// max over rows of |a + b·u̇ + c·ü| with a, b, c fixed by the sample (the piezo envelope:
    /// per axis F = m·P'ₖ·ü + c·P'ₖ·u̇ + static force): appends those rows and returns true.
    /// Consistently true or false for a given constraint (false, the default: no such form).
    fn line_rows(&self, _sample: &PathSample, _rows: &mut Vec<LineRow>) -> bool {
        false
    }

    /// For a constraint of order o ≤ 2 whose utilisation U at the sample has TOPP-RA's
    /// second-order form U^(2/o) = max over rows (α, β) of |α·u̇² + β·ü|, with α, β fixed by
    /// the sample: velocity and feed (o = 1, U² = (P'ₖ/Vₖ)²·u̇², β = 0), acceleration
    /// (U = |P''ₖu̇² + P'ₖü|/Aₖ). Appends the rows and returns true. Consistently true or false
    /// for a given constraint (false, the default: no such form — the piezo envelope's static
    /// force and damping term do not fit it). With g = u̇² the rows are linear in g and g'
    /// (ü = g'/2), so the search can raise one knot to its limit in closed form.
    fn phase_rows(&self, _sample: &PathSample, _rows: &mut Vec<PhaseRow>) -> bool {
        false
    }
}

/// A row (α, β) of a second-order form: |α·u̇² + β·ü| ([`Constraint::phase_rows`]).
pub type PhaseRow = [f64; 2];

/// A row (a, b, c) of an order-2 utilisation on a line: |a + b·u̇ + c·ü|
/// ([`Constraint::line_rows`]).
pub type LineRow = [f64; 3];

/// True when the sample's path derivatives beyond P' are zero: a point of a line, where
/// [`Constraint::line_weight`] applies.
pub fn on_line(sample: &PathSample) -> bool {
    sample.d[2..].iter().all(|d| *d == Vector3::zeros())
}

/// The weight of a per-axis limit at a line sample: max over limited axes of |P'ₖ|/limitₖ
/// (see [`Constraint::line_weight`]).
pub(crate) fn line_axis_weight(sample: &PathSample, inverse_limits: &[Option<f64>; 3]) -> f64 {
    max_ratio(&sample.d[1], inverse_limits)
}

/// The interval of all ü: the constraint does not restrict ü at this u̇.
pub const UNBOUNDED: (f64, f64) = (f64::NEG_INFINITY, f64::INFINITY);

/// The empty interval: u̇ itself is infeasible.
pub(crate) const EMPTY: (f64, f64) = (f64::INFINITY, f64::NEG_INFINITY);

/// Intersection of two ü intervals.
pub(crate) fn intersect(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0.max(b.0), a.1.min(b.1))
}

/// The ü interval where `lo ≤ rest + k·ü ≤ hi` (rest, k fixed): the shape every order-2
/// constraint takes. With k = 0 it is all ü or none.
pub(crate) fn linear_ddu_interval(rest: f64, k: f64, lo: f64, hi: f64) -> (f64, f64) {
    if k == 0.0 {
        return if (lo..=hi).contains(&rest) {
            UNBOUNDED
        } else {
            EMPTY
        };
    }
    let (a, b) = ((lo - rest) / k, (hi - rest) / k);
    if k > 0.0 { (a, b) } else { (b, a) }
}

/// Axis velocity v = P'u̇ (= `axis_derivatives(..)[1]`).
pub fn axis_velocity(sample: &PathSample, ud: f64) -> Vector3<f64> {
    sample.d[1] * ud
}

/// Axis acceleration a = P''u̇² + P'ü (= `axis_derivatives(..)[2]`).
pub fn axis_acceleration(sample: &PathSample, ud: f64, udd: f64) -> Vector3<f64> {
    sample.d[2] * (ud * ud) + sample.d[1] * udd
}

/// max over limited axes of |value_k| / limit_k (0 when nothing is limited), from the
/// reciprocals of the limits ([`reciprocals`]: a product per axis instead of a division, in
/// the search's innermost loop).
pub(crate) fn max_ratio(values: &Vector3<f64>, inverse_limits: &[Option<f64>; 3]) -> f64 {
    (0..3)
        .filter_map(|k| inverse_limits[k].map(|inv| values[k].abs() * inv))
        .fold(0.0, f64::max)
}

/// 1/limit_k per axis (`None` where unlimited).
pub(crate) fn reciprocals(limits: &[Option<f64>; 3]) -> [Option<f64>; 3] {
    limits.map(|l| l.map(|l| 1.0 / l))
}

/// The per-axis limits of one derivative order (1 = velocity … 5 = crackle); absent axes and
/// unlimited orders are `None`.
pub(crate) fn axis_limits(stage: &Stage, order: usize) -> [Option<f64>; 3] {
    std::array::from_fn(|k| stage.axes[k].as_ref().and_then(|a| a.limit(order)))
}

/// The constraints a stage imposes, from its present limits: travel, axis velocity, tangential
/// feed, axis acceleration, then the piezo envelope and jerk, jounce, crackle when limited.
pub fn for_stage(stage: &Stage) -> Vec<Box<dyn Constraint>> {
    let mut list: Vec<Box<dyn Constraint>> = vec![
        Box::new(travel::Travel::new(stage)),
        Box::new(velocity::Velocity::new(stage)),
        Box::new(feed::Feed::new(stage)),
        Box::new(acceleration::Acceleration::new(stage)),
    ];
    if let Some(c) = piezo::PiezoForce::new(stage) {
        list.push(Box::new(c));
    }
    for order in 3..=5 {
        if let Some(c) = higher_order::AxisOrderLimit::new(stage, order) {
            list.push(Box::new(c));
        }
    }
    list
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::axis_derivatives;
    use approx::assert_relative_eq;

    /// A line sample through `x` with unit direction `dir` and block feed cap `feed`.
    fn line_sample(x: [f64; 3], dir: [f64; 3], feed: f64) -> PathSample {
        let zero = Vector3::zeros();
        PathSample {
            u: 1.0,
            d: [
                Vector3::from(x),
                Vector3::from(dir).normalize(),
                zero,
                zero,
                zero,
                zero,
            ],
            feed_cap: feed,
        }
    }

    /// Every constraint with a line weight: |u⁽ᵒ⁾|·w equals its full utilisation at line
    /// samples (directions along an axis, diagonal, skew; motions of both signs; a feed cap
    /// and none); the piezo's line rows give its utilisation; travel has neither.
    #[test]
    fn line_weights_equal_the_full_utilisation_on_lines() {
        let stage = Stage::builtin_default();
        let constraints = for_stage(&stage);
        let cases: [([f64; 3], [f64; 3], f64); 4] = [
            ([50.0, 50.0, 0.0], [1.0, 0.0, 0.0], f64::INFINITY),
            ([10.0, 80.0, 0.0], [1.0, -1.0, 0.0], 800.0),
            ([95.0, 5.0, 0.0], [0.3, 0.9, 0.0], 50.0),
            ([0.0, 0.0, 0.0], [-0.2, -0.7, 0.0], f64::INFINITY),
        ];
        let motions = [
            UMotion([1.5e3, 2.0e5, -3.0e7, 1.0e11, -4.0e14]),
            UMotion([0.5, -1.0e4, 2.0e8, -5.0e10, 3.0e14]),
        ];
        let mut weighted = 0;
        for (x, dir, feed) in cases {
            let s = line_sample(x, dir, feed);
            assert!(on_line(&s));
            for c in &constraints {
                let Some(w) = c.line_weight(&s) else {
                    let mut rows = Vec::new();
                    if c.line_rows(&s, &mut rows) {
                        assert_eq!(c.name(), "piezo");
                        for m in &motions {
                            let by_rows = rows
                                .iter()
                                .map(|r| (r[0] + r[1] * m.0[0] + r[2] * m.0[1]).abs())
                                .fold(0.0, f64::max);
                            let full = c.utilisation(&s, m);
                            assert_relative_eq!(by_rows, full, max_relative = 1e-12);
                        }
                    } else {
                        assert_eq!(c.name(), "travel");
                    }
                    continue;
                };
                weighted += 1;
                for m in &motions {
                    let full = c.utilisation_with(&s, m, &axis_derivatives(&s, m));
                    let by_weight = m.0[c.order() - 1].abs() * w;
                    assert_relative_eq!(by_weight, full, max_relative = 1e-12);
                }
            }
        }
        // velocity, feed, acceleration, jerk, jounce, crackle at each of the 4 samples
        assert_eq!(weighted, 6 * 4);
        let mut curved = line_sample([1.0; 3], [1.0, 0.0, 0.0], f64::INFINITY);
        curved.d[2] = Vector3::new(0.0, 1e-3, 0.0);
        assert!(!on_line(&curved));
    }

    /// Velocity, feed and acceleration in second-order form: U^(2/o) = max |α·u̇² + β·ü| over
    /// their rows at curved samples (both signs of ü, a feed cap and none); the piezo, travel
    /// and the higher orders have no rows.
    #[test]
    fn phase_rows_give_the_utilisation_in_second_order_form() {
        let stage = Stage::builtin_default();
        let constraints = for_stage(&stage);
        let mut sample = line_sample([30.0, 40.0, 0.0], [0.6, -0.8, 0.0], 700.0);
        sample.d[2] = Vector3::new(0.05, 0.03, 0.0);
        let mut uncapped = sample;
        uncapped.feed_cap = f64::INFINITY;
        let motions = [
            UMotion([800.0, 3.0e4, 0.0, 0.0, 0.0]),
            UMotion([120.0, -9.0e4, 0.0, 0.0, 0.0]),
        ];
        let mut with_rows = Vec::new();
        for c in &constraints {
            for s in [&sample, &uncapped] {
                let mut rows = Vec::new();
                if !c.phase_rows(s, &mut rows) {
                    continue;
                }
                with_rows.push(c.name());
                for m in &motions {
                    let x = m.ud() * m.ud();
                    let form = rows
                        .iter()
                        .map(|[a, b]| (a * x + b * m.0[1]).abs())
                        .fold(0.0, f64::max);
                    let u = c.utilisation(s, m);
                    let expected = if c.order() == 1 { u * u } else { u };
                    assert_relative_eq!(form, expected, max_relative = 1e-12);
                }
            }
        }
        with_rows.dedup();
        assert_eq!(with_rows, ["velocity", "feed", "acceleration"]);
    }
}
