//! One knot raised to its limit in closed form, where every limit is second-order.
//!
//! With g = u̇² (m = 2, the rest exponent of velocity/acceleration stages) a sample's motion is
//! u̇² = g, ü = g'/2, so a row (α, β) of a second-order form
//! ([`crate::constraints::Constraint::phase_rows`]) reads r = α·g + β·g'/2: linear in g.
//! Control i enters g through its basis function: moving cᵢ from x₀ to x moves g by
//! (x − x₀)·Nᵢ and g' by (x − x₀)·Nᵢ', so
//!
//!   r(x) = r₀ + (x − x₀)·d,   d = α·Nᵢ + β·Nᵢ'/2.
//!
//! A search trial accepts |r| ≤ L with L = cutoff² (the order-2 bound, and the square of the
//! order-1 one: U² = α·u̇²), so each row caps x:
//!
//!   d > 0: x ≤ x₀ + (L − r₀)/d,   d < 0: x ≤ x₀ + (L + r₀)/(−d),
//!
//! and the largest value the trials would accept is the least cap over the samples of the six
//! spans Nᵢ touches: the doubling/halving search's answer without its trials and without its
//! tolerance (the search stops within 2·10⁻³ of g below it). A window move that changes
//! several controls along a direction δ (g by t·Σⱼ δⱼNⱼ) is the same with Nᵢ replaced by that
//! sum.
//!
//! Preconditions: every speed-dependent limit has the form and the samples carry their rows
//! (`SampleSet::set_phase_rows`); no sampled-joint check (it exists for
//! orders ≥ 3 only). A start that some row already refuses (or a NaN) gives
//! `ALREADY_OVER`: nothing is raised, as every trial would be refused.

use crate::planner::feasibility::samples::SampleSet;
use crate::planner::search::slope_cache::Slope;
use crate::planner::spline::basis::ORDER;

/// L is lowered by this fraction: the trials compute r through u̇ = √g and the axis
/// quantities, whose rounding differs from r's by far less.
const ROUNDING_SLACK: f64 = 1e-9;

/// What [`largest_step`] returns when the controls c are already refused: some row of the
/// samples is over ±cutoff² or not a number (a trial would refuse every step).
pub(crate) const ALREADY_OVER: f64 = -1.0;

/// The largest t ≥ 0 for which the controls c + t·δ keep every row of the samples of spans
/// lo..=hi within ±cutoff² (see the module doc), δ zero except `dir` on controls
/// `first`…; +∞ when no row limits it; [`ALREADY_OVER`] when c itself is refused.
/// `slopes`: (g, g') of those samples for c, in sample order ([`crate::planner::search::slope_cache`]).
pub(crate) fn largest_step(
    set: &SampleSet,
    slopes: &[Slope],
    (first, dir): (usize, &[f64]),
    (lo, hi): (usize, usize),
    cutoff: f64,
) -> f64 {
    let bound = cutoff * cutoff;
    let limit = bound * (1.0 - ROUNDING_SLACK);
    let mut best = f64::INFINITY;
    // Branch-free over the rows: the sign of d varies from row to row, and a branch on it
    // was mispredicted often enough to dominate the kernel.
    let mut refused = false;
    for (s, &[g, dg]) in set.range(lo, hi).zip(slopes) {
        let (n, dn) = direction_at(set, s, (first, dir));
        let slope = 0.5 * dg;
        let half_dn = 0.5 * dn;
        for &[alpha, beta] in set.phase_rows(s) {
            let r0 = alpha * g + beta * slope;
            let d = alpha * n + beta * half_dn;
            // a NaN is refused too, as the trials refuse it
            refused |= r0.is_nan() | (r0.abs() > bound) | d.is_nan();
            // d > 0: (L − r₀)/d; d < 0: (L + r₀)/(−d); d = 0: no cap
            let rate = d.abs();
            let room = limit - 1.0f64.copysign(d) * r0;
            let quotient = room / rate;
            let cap = if rate > 0.0 { quotient } else { f64::INFINITY };
            // A NaN cap (a NaN r₀ or d, which `refused` reports, or an infinite cutoff) is
            // skipped, as `f64::min` skipped it; a plain comparison keeps `min`'s NaN handling
            // off the loop-carried chain.
            if cap < best {
                best = cap;
            }
        }
    }
    if refused { ALREADY_OVER } else { best }
}

/// (Σⱼ δⱼNⱼ, Σⱼ δⱼNⱼ') at sample s: the change of g and g' per unit step.
fn direction_at(set: &SampleSet, s: usize, (first, dir): (usize, &[f64])) -> (f64, f64) {
    // only the six controls span … span + 5 act on the sample's span
    let span = set.span(s);
    let (lo, hi) = (first.max(span), (first + dir.len()).min(span + ORDER));
    let (mut n, mut dn) = (0.0, 0.0);
    for control in lo..hi {
        let (b, db) = set.basis_value_slope(s, control - span);
        let d = dir[control - first];
        n += d * b;
        dn += d * db;
    }
    (n, dn)
}

#[cfg(test)]
mod tests {
    use super::ALREADY_OVER;
    use crate::planner::search::state::State;
    use crate::planner::test_support::{VaFixture, start};

    /// The closed form agrees with the trials it replaces: each knot (and a window along a
    /// bump) at the step found is accepted by `within`, a step 10⁻⁵ larger is refused, on the
    /// line, the curve and across their joint.
    #[test]
    fn the_largest_step_is_the_edge_of_what_the_trials_accept() {
        let fx = VaFixture::new();
        let chk = fx.checker();
        assert!(
            chk.phase_rowed,
            "velocity, feed and acceleration have second-order rows"
        );
        let (tp, kv) = (&fx.tp, fx.knots(24));
        let c = start(&kv);
        let st = State::new(tp, kv, c.clone(), &chk);
        let cutoff = chk.search_feasible();
        let accepts = |c: &[f64], lo: usize, hi: usize| {
            let mut culprit = usize::MAX;
            st.within_c(c, (lo, hi), cutoff, &mut culprit)
        };
        assert!(accepts(&c, 1, c.len() - 2), "the start is feasible");
        for i in 1..c.len() - 1 {
            let t = st.largest_step(&c, (i, &[1.0])).expect("bounded");
            assert!(t > 0.0, "knot {i} can rise from the start");
            let mut at = c.clone();
            at[i] += t;
            assert!(
                accepts(&at, i, i),
                "knot {i} at its largest value is accepted"
            );
            let mut over = c.clone();
            over[i] += t + 1e-5 * at[i];
            assert!(!accepts(&over, i, i), "knot {i} just above is refused");
        }
        let (lo, hi) = (6, 12);
        let dir: Vec<f64> = (lo..=hi)
            .map(|j| 2.0 * c[j] * (j - lo + 1) as f64)
            .collect();
        let t = st.largest_step(&c, (lo, &dir)).expect("bounded");
        let moved = |t: f64| {
            let mut m = c.clone();
            for (k, d) in dir.iter().enumerate() {
                m[lo + k] += t * d;
            }
            m
        };
        assert!(accepts(&moved(t), lo, hi));
        assert!(!accepts(&moved(t * (1.0 + 1e-5)), lo, hi));
    }

    /// From an infeasible start (×30, ×100, ×400 the feasible one) every knot whose samples a
    /// trial refuses gets `ALREADY_OVER`, and only those; a window over refused samples too.
    #[test]
    fn a_refused_start_raises_nothing() {
        let fx = VaFixture::new();
        let chk = fx.checker();
        let (tp, kv) = (&fx.tp, fx.knots(24));
        let cutoff = chk.search_feasible();
        let mut refused = 0;
        for scale in [30.0, 100.0, 400.0] {
            let c: Vec<f64> = start(&kv).iter().map(|g| g * scale).collect();
            let st = State::new(tp, kv.clone(), c.clone(), &chk);
            for i in 1..c.len() - 1 {
                let mut culprit = usize::MAX;
                let accepted = st.within_c(&c, (i, i), cutoff, &mut culprit);
                let t = st.largest_step(&c, (i, &[1.0]));
                if accepted {
                    assert!(t.is_some_and(|t| t >= 0.0), "knot {i} ×{scale}: {t:?}");
                } else {
                    refused += 1;
                    assert_eq!(t, Some(ALREADY_OVER), "knot {i} ×{scale}");
                }
            }
            let dir = vec![1.0; 5];
            let mut culprit = usize::MAX;
            if !st.within_c(&c, (10, 14), cutoff, &mut culprit) {
                assert_eq!(st.largest_step(&c, (10, &dir)), Some(ALREADY_OVER));
            }
        }
        assert!(refused > 0, "the scaled starts are refused somewhere");
    }
}
