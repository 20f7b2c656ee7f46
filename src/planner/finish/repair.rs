//! Repair of an infeasible profile: lower the knots near a violation, smoothly.
//!
//! A warm start (the reference optimum, or a level's profile on newly placed samples) or the
//! dense verification may find samples with excess E = max U^(1/o) > 1. The control points
//! acting on that span are lowered in u̇ by the factor f = (1 − 2·margin)/E, which alone would
//! make that sample feasible with the search's margin to spare (stretching time locally by E
//! scales an order-o quantity by E^−o; not so a piezo envelope's static part), and
//! the lowering is tapered (f^w, w a cos² weight) over a number of knots on each side: an
//! abrupt dip where the acceleration already binds creates new violations on its flanks, since
//! lowering u̇ by a fraction ε over a width W costs an extra acceleration ≈ ε·u̇²/W. So the
//! repair tries widening tapers, `TAPER_KNOTS`·2^r knots in round r, each applied once to the
//! original profile (no compounding), and keeps the first that is feasible. No global
//! scale-down in these repairs: one hot spot must not slow the whole section. That is
//! `slow_uniformly`, which callers use where a local repair fails and the scans that follow
//! raise the profile again.

use crate::planner::search::state::State;

/// Knots on each side over which a local lowering fades out.
pub(crate) const TAPER_KNOTS: usize = 4;

/// Excess of every span (max over its samples and joints).
pub(crate) fn span_excess(st: &State) -> Vec<f64> {
    (0..st.kv.spans())
        .map(|s| st.chk.max_util(&st.set, &st.c, s, s, f64::INFINITY))
        .collect()
}

/// Lowering factors (per control point) for spans `bad` = (span, excess), to `margin` below
/// the limits, fading out over `taper` knots on each side.
pub(crate) fn local_factors(
    n: usize,
    margin: f64,
    (taper, bad): (usize, impl Iterator<Item = (usize, f64)>),
) -> Vec<f64> {
    let mut factor = vec![1.0f64; n];
    let weight: Vec<f64> = (0..=taper)
        .map(|d| {
            (0.5 * std::f64::consts::PI * d as f64 / (taper as f64 + 1.0))
                .cos()
                .powi(2)
        })
        .collect();
    for (s, e) in bad {
        let f = if e.is_finite() {
            (1.0 - 2.0 * margin) / e
        } else {
            0.5
        };
        let (lo, hi) = (s, (s + 5).min(n - 1));
        let from = lo.saturating_sub(taper);
        let to = (hi + taper).min(n - 1);
        for (i, fi) in factor.iter_mut().enumerate().take(to + 1).skip(from) {
            // f^w ≥ f (f < 1, w ≤ 1): a factor already at most f stays
            if *fi <= f {
                continue;
            }
            let d = lo.saturating_sub(i).max(i.saturating_sub(hi));
            *fi = fi.min(f.powf(weight[d]));
        }
    }
    factor
}

/// Lowers knots near the violations on the search samples until all are feasible, widening
/// the taper round by round; returns the taper used, or None if `max_rounds` did not suffice
/// (the profile is then left as it was).
pub(crate) fn repair_local(st: &mut State, max_rounds: usize) -> Option<usize> {
    let ex = span_excess(st);
    let feasible = st.chk.search_feasible();
    if ex.iter().all(|&e| e <= feasible) {
        return Some(0);
    }
    let bad: Vec<(usize, f64)> = ex
        .iter()
        .enumerate()
        .filter(|(_, e)| **e > feasible)
        .map(|(s, &e)| (s, e))
        .collect();
    // Spans no lowered control acts on keep their (feasible) excess: only the others are
    // checked again.
    repair_tapered(st, max_rounds, &bad, |st, factor| {
        lowered_spans(st.kv.spans(), factor)
            .all(|s| st.chk.max_util(&st.set, &st.c, s, s, feasible) <= feasible)
    })
}

/// The spans (of `spans`) on which some control with factor < 1 acts, in order: span s is
/// acted on by controls s … s + 5.
fn lowered_spans(spans: usize, factor: &[f64]) -> impl Iterator<Item = usize> + '_ {
    (0..spans).filter(move |&s| {
        factor[s..(s + 6).min(factor.len())]
            .iter()
            .any(|&f| f < 1.0)
    })
}

/// Tries tapers TAPER_KNOTS·2^r for r < rounds on the original profile; keeps the first that
/// `ok` accepts (given the lowered profile and the factors applied).
pub(crate) fn repair_tapered(
    st: &mut State,
    rounds: usize,
    bad: &[(usize, f64)],
    mut ok: impl FnMut(&State, &[f64]) -> bool,
) -> Option<usize> {
    let saved = st.c.clone();
    for taper in tapers(rounds, st.controls()) {
        let factor = local_factors(st.controls(), st.chk.margin, (taper, bad.iter().copied()));
        lower(st, &factor);
        if ok(st, &factor) {
            return Some(taper);
        }
        st.c.copy_from_slice(&saved);
        st.retime();
    }
    None
}

/// The tapers of a repair of `rounds` rounds on `controls` controls: `TAPER_KNOTS`·2^r, up to
/// the first wider than the section.
fn tapers(rounds: usize, controls: usize) -> impl Iterator<Item = usize> {
    let mut wider = false;
    (0..rounds)
        .map(|r| TAPER_KNOTS << r)
        .take_while(move |&taper| !std::mem::replace(&mut wider, taper > controls))
}

/// Slows the whole profile to the search's margin below the limits on its search samples:
/// u̇ by f = (1 − margin)/E with E its worst excess (exact under time scaling for limits that
/// scale with it). Returns f, or None (the profile untouched) where some excess is unbounded
/// or not a number: no factor makes those samples feasible.
pub(crate) fn slow_uniformly(st: &mut State) -> Option<f64> {
    let excess = span_excess(st);
    if excess.iter().any(|e| !e.is_finite()) {
        return None;
    }
    let worst = excess.into_iter().fold(1.0, f64::max);
    let f = (1.0 - st.chk.margin) / worst;
    lower(st, &vec![f; st.controls()]);
    Some(f)
}

/// Multiplies u̇ of control i by factor[i] (g by factor^m), pinned ends untouched.
pub(crate) fn lower(st: &mut State, factor: &[f64]) {
    let m = st.chk.m;
    let n = st.controls();
    for (c, &f) in st.c[1..n - 1].iter_mut().zip(&factor[1..n - 1]) {
        if f < 1.0 {
            *c *= f.powf(m);
        }
    }
    st.retime_edited(|i| i > 0 && i + 1 < n && factor[i] < 1.0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::search::state::State;
    use crate::planner::test_support::{VaFixture, start};

    /// Control j acts on spans j − 5 … j (clipped to the section).
    #[test]
    fn a_lowered_control_marks_the_six_spans_it_acts_on() {
        let spans = 10;
        let cases: [(usize, std::ops::RangeInclusive<usize>); 4] =
            [(0, 0..=0), (3, 0..=3), (8, 3..=8), (14, 9..=9)];
        for (j, want) in cases {
            let mut factor = vec![1.0; spans + 5];
            factor[j] = 0.9;
            let got: Vec<usize> = lowered_spans(spans, &factor).collect();
            assert_eq!(got, want.collect::<Vec<_>>(), "control {j}");
        }
        assert_eq!(lowered_spans(spans, &vec![1.0; spans + 5]).count(), 0);
    }

    /// The uniform slow-down before a re-search leaves the worst sample exactly the search's
    /// margin below the limits (v and a scale exactly with time) and every sample feasible,
    /// from starts over the limits in one place or everywhere; it refuses an unbounded excess.
    #[test]
    fn a_uniform_slow_down_lands_the_worst_sample_at_the_margin() {
        let fx = VaFixture::new();
        let chk = fx.checker();
        let kv = fx.knots(48);
        for (knots, scale) in [(20..23, 40.0), (1..52, 30.0), (40..44, 60.0)] {
            let mut c = start(&kv);
            knots.clone().for_each(|i| c[i] *= scale);
            let mut st = State::new(&fx.tp, kv.clone(), c, &chk);
            let before = span_excess(&st);
            let worst_before = before.iter().copied().fold(0.0, f64::max);
            assert!(
                worst_before > 1.0,
                "knots {knots:?} ×{scale} start over the limits"
            );
            let before_c = st.c.clone();
            let f = slow_uniformly(&mut st).expect("a finite excess");
            // the factor returned is the one applied to u̇ (g = u̇²)
            for (after, before) in st.c.iter().zip(&before_c) {
                approx::assert_relative_eq!(*after, before * f * f, max_relative = 1e-12);
            }
            let after = span_excess(&st);
            let worst = after.iter().copied().fold(0.0, f64::max);
            approx::assert_relative_eq!(worst, 1.0 - chk.margin, max_relative = 1e-9);
            assert!(after.iter().all(|&e| e <= chk.search_feasible()));
        }
        // An unbounded excess: no factor helps, the profile stays as it was.
        let mut c = start(&kv);
        c[10] = f64::INFINITY;
        let mut st = State::new(&fx.tp, kv.clone(), c.clone(), &chk);
        assert_eq!(slow_uniformly(&mut st), None);
        assert_eq!(st.c, c);
    }

    /// Tapers double from `TAPER_KNOTS` for the rounds given and end with the first wider
    /// than the section.
    #[test]
    fn tapers_double_up_to_the_first_wider_than_the_section() {
        let t = TAPER_KNOTS;
        let cases: [(usize, usize, Vec<usize>); 7] = [
            (5, 1000, vec![t, 2 * t, 4 * t, 8 * t, 16 * t]),
            (8, 1000, (0..8).map(|r| t << r).collect()),
            (8, 25 * t, (0..6).map(|r| t << r).collect()),
            // a section exactly as wide as a taper: the next one is the first wider
            (8, 16 * t, (0..6).map(|r| t << r).collect()),
            (8, t, vec![t, 2 * t]),
            (8, 1, vec![t]),
            (0, 1000, vec![]),
        ];
        for (rounds, controls, want) in cases {
            let got: Vec<usize> = tapers(rounds, controls).collect();
            assert_eq!(got, want, "{rounds} rounds, {controls} controls");
        }
    }

    /// A local repair re-checks only the spans a lowered knot acts on; whenever it reports
    /// success every span is within the search's cutoff, from starts raised above the limits in
    /// one place (one knot, a few) or everywhere.
    #[test]
    fn a_local_repair_leaves_every_span_feasible() {
        let fx = VaFixture::new();
        let chk = fx.checker();
        let (tp, kv) = (&fx.tp, fx.knots(48));
        let feasible = chk.search_feasible();
        let mut repaired = 0;
        let raised: [(std::ops::Range<usize>, f64); 5] = [
            (20..21, 40.0),
            (30..34, 25.0),
            (10..14, 60.0),
            (1..52, 30.0),
            (40..52, 100.0),
        ];
        for (knots, scale) in raised {
            let mut c = start(&kv);
            for i in knots.clone() {
                c[i] *= scale;
            }
            let mut st = State::new(tp, kv.clone(), c, &chk);
            assert!(
                span_excess(&st).iter().any(|&e| e > feasible),
                "knots {knots:?} ×{scale} start over the limits"
            );
            if repair_local(&mut st, 8).is_some() {
                repaired += 1;
                let worst = span_excess(&st).into_iter().fold(0.0, f64::max);
                assert!(worst <= feasible, "knots {knots:?} ×{scale}: {worst}");
            }
        }
        assert!(repaired >= 3, "{repaired} repairs");
    }
}
