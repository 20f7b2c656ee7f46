//! Starting a section from a recent similar section's plan: runs of straight moves (a G1
//! polyline with exact stops, a grid of short strokes) are planned one from another instead of
//! each from zero.
//!
//! A straight section (line pieces only) starts from the one closest in length among the last
//! `SEED_POOL` planned of its chain, if their lengths differ by at most `MAX_LENGTH_RATIO`.
//! On a line P(u) = A + (u − a)·d, |d| = 1, every axis quantity of order o is dₓ·u⁽ᵒ⁾: the
//! problem is one-dimensional, and a neighbouring line's optimum differs
//! only by its length and its direction's per-axis scale. So the seed's profile g(x),
//! x = (u − a)/(b − a), is stretched onto [a, b] (its knots with it) and scaled uniformly in
//! time: multiplying u̇ by λ multiplies every order-o quantity by λᵒ, so with E the worst excess
//! (max U^(1/o)) the factor λ = (1 − 2·margin)/E puts the start just under the limits — raised
//! when the seed was slower, lowered when faster. The finest level's scans then only
//! refine it (the measurements are in docs/planner.md's design log).
//!
//! Chains are at most `CHAIN_MAX` sections long and start cold, so runs stay parallel and the
//! result does not depend on the number of threads.

use crate::path::Toolpath;
use crate::planner::finish::repair::span_excess;
use crate::planner::search::state::State;
use crate::planner::spline::basis::KnotVector;
use std::ops::Range;

/// What a section hands to a similar successor: its knots, its control points and, per search
/// kind, the last raise each knot's search found (the first step of the successor's search: a
/// converged neighbour's raises are small, and starting there saves halvings from 5 %).
#[derive(Debug, Clone)]
pub(crate) struct Seed {
    pub(crate) kv: KnotVector,
    pub(crate) c: Vec<f64>,
    pub(crate) last_raise: Vec<Vec<f64>>,
    /// The seed's learned search samples, as fractions of its length.
    pub(crate) learned: Vec<f64>,
}

/// Largest ratio of the lengths of two sections one of which starts from the other.
pub(crate) const MAX_LENGTH_RATIO: f64 = 1.5;
/// Sections in one chain at most (its first is planned cold).
pub(crate) const CHAIN_MAX: usize = 64;
/// Planned sections a seed is chosen from (the most recent ones of the chain).
pub(crate) const SEED_POOL: usize = 8;

/// Pieces overlapping a section by less than this fraction of its length are its neighbours
/// touching it (their ends differ from the section's by rounding of u).
const TOUCH_REL: f64 = 1e-6;

/// The length of [a, b] when it is straight: only line pieces (consecutive lines inside a
/// section are collinear: a turn of more than `CORNER_ANGLE_RAD` is a rest point, hence a
/// section end, and blends are not lines). G-code rounded to 1 nm makes many consecutive
/// 12 nm moves exactly collinear, so a straight section often holds two or three lines.
fn straight_length(toolpath: &Toolpath, (a, b): (f64, f64)) -> Option<f64> {
    let first = toolpath
        .locate(a)
        .saturating_sub(1)
        .min(toolpath.segments.len().checked_sub(1)?);
    let touch = TOUCH_REL * (b - a);
    let mut pieces = toolpath.segments[first..]
        .iter()
        .take_while(|s| s.u_start < b - touch)
        .filter(|s| s.u_end() > a + touch)
        .peekable();
    pieces.peek()?;
    if !pieces.all(|s| s.curve.degree() == Some(1)) {
        return None;
    }
    let len = b - a;
    (len > 0.0 && len.is_finite()).then_some(len)
}

/// Consecutive runs of straight sections (and single other sections), at most [`CHAIN_MAX`]
/// long; together they cover `sections` in order. `lengths[k]` is section k's length when it
/// is straight.
pub(crate) fn chains(
    toolpath: &Toolpath,
    sections: &[(f64, f64)],
) -> (Vec<Range<usize>>, Vec<Option<f64>>) {
    let lengths: Vec<Option<f64>> = sections
        .iter()
        .map(|&s| straight_length(toolpath, s))
        .collect();
    let runs = chain_runs(sections.len(), |k| {
        lengths[k - 1].is_some() && lengths[k].is_some()
    });
    (runs, lengths)
}

/// Of the last [`SEED_POOL`] planned straight sections of a chain (their lengths, in order),
/// the one closest in length to a straight section of length `len`, if within
/// [`MAX_LENGTH_RATIO`]: its index in `planned`. Rounded G-code alternates lengths (one 12 nm
/// move, then two collinear ones merged into a 25 nm section), so the predecessor alone is
/// often no match while one two back is.
pub(crate) fn closest(planned: &[Option<f64>], len: f64) -> Option<usize> {
    let from = planned.len().saturating_sub(SEED_POOL);
    planned[from..]
        .iter()
        .enumerate()
        .rev()
        .filter_map(|(i, l)| l.map(|l| (from + i, (l / len).ln().abs())))
        .filter(|&(_, d)| d <= MAX_LENGTH_RATIO.ln())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// Runs over 0..n cut before every k where `linked(k)` (k may start from k − 1) is false and
/// after [`CHAIN_MAX`] members.
fn chain_runs(n: usize, linked: impl Fn(usize) -> bool) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for k in 1..=n {
        if k == n || k - start >= CHAIN_MAX || !linked(k) {
            out.push(start..k);
            start = k;
        }
    }
    out
}

/// The knot vector `kv` stretched linearly onto [a, b] (None if rounding merged break points).
pub(crate) fn stretched(kv: &KnotVector, (a, b): (f64, f64)) -> Option<KnotVector> {
    let (a0, b0) = (kv.a(), kv.b());
    let k = (b - a) / (b0 - a0);
    let interior: Vec<f64> = kv
        .breaks()
        .iter()
        .skip(1)
        .take(kv.spans().saturating_sub(1))
        .map(|&t| a + (t - a0) * k)
        .collect();
    let increasing = std::iter::once(a)
        .chain(interior.iter().copied())
        .chain(std::iter::once(b))
        .collect::<Vec<_>>()
        .windows(2)
        .all(|w| w[1] > w[0]);
    increasing.then(|| KnotVector::clamped(a, b, &interior))
}

/// Scales the profile uniformly in time so that its worst excess is just under 1 (see the
/// module doc). Returns false when there is nothing to scale by (a zero or infinite excess).
pub(crate) fn scale_to_limits(st: &mut State) -> bool {
    let worst = span_excess(st).into_iter().fold(0.0, f64::max);
    if !(worst > 0.0 && worst.is_finite()) {
        return false;
    }
    let g_factor = ((1.0 - 2.0 * st.chk.margin) / worst).powf(st.chk.m);
    let n = st.controls();
    for c in &mut st.c[1..n - 1] {
        *c *= g_factor;
    }
    st.retime();
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Chains cut where similarity breaks and at `CHAIN_MAX`, covering every section once.
    #[test]
    fn chain_ranges_cover_in_order() {
        // (links between consecutive sections, the runs as (start, end))
        type Case<'a> = (&'a [bool], &'a [(usize, usize)]);
        let cases: [Case; 4] = [
            (&[], &[(0, 1)]),
            (&[true, true], &[(0, 3)]),
            (&[true, false, true], &[(0, 2), (2, 4)]),
            (&[false, false], &[(0, 1), (1, 2), (2, 3)]),
        ];
        for (links, want) in cases {
            let n = links.len() + 1;
            let got: Vec<(usize, usize)> = chain_runs(n, |k| links[k - 1])
                .into_iter()
                .map(|r| (r.start, r.end))
                .collect();
            assert_eq!(got, want, "{links:?}");
        }
        let long = chain_runs(100, |_| true);
        assert_eq!(long, vec![0..64, 64..100]);
        assert!(chain_runs(0, |_| true).is_empty());
    }

    /// The closest length within the ratio among the last `SEED_POOL`, latest on ties.
    #[test]
    fn closest_length_in_the_pool() {
        // (lengths planned so far, the new length, the pick)
        type Case<'a> = (&'a [Option<f64>], f64, Option<usize>);
        let cases: [Case; 6] = [
            (&[], 1.0, None),
            (&[Some(1.0), Some(2.0)], 1.1, Some(0)),
            (&[Some(1.0), Some(2.0), None], 1.9, Some(1)),
            (&[Some(1.2), Some(1.2)], 1.2, Some(1)),
            (&[Some(1.0)], 1.6, None),
            (
                &[Some(1.0), None, None, None, None, None, None, None, None],
                1.0,
                None,
            ),
        ];
        for (planned, len, want) in cases {
            assert_eq!(closest(planned, len), want, "{planned:?} {len}");
        }
    }

    /// Stretching keeps the relative positions of the break points.
    #[test]
    fn stretched_knots_keep_their_relative_places() {
        let kv = KnotVector::clamped(1.0, 3.0, &[1.5, 2.0, 2.9]);
        let s = stretched(&kv, (10.0, 14.0)).expect("distinct break points");
        assert_eq!(s.spans(), 4);
        let want = [10.0, 11.0, 12.0, 13.8, 14.0];
        for (got, want) in s.breaks().iter().zip(want) {
            approx::assert_relative_eq!(*got, want, epsilon = 1e-12);
        }
    }
}
