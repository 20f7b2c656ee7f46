//! Starting a section from its predecessor's plan: runs of similar moves (a G1 polyline with
//! exact stops, a grid of short strokes) are planned one from the other instead of each from
//! zero.
//!
//! Two sections are similar when each is a single straight piece and their lengths differ by at
//! most [`MAX_LENGTH_RATIO`]. On a line P(u) = A + (u − a)·d, |d| = 1, every axis quantity of
//! order o is dₓ·u⁽ᵒ⁾: the problem is one-dimensional, and a neighbouring line's optimum differs
//! only by its length and its direction's per-axis scale. So the predecessor's profile g(x),
//! x = (u − a)/(b − a), is stretched onto [a, b] (its knots with it) and scaled uniformly in
//! time: multiplying u̇ by λ multiplies every order-o quantity by λᵒ, so with E the worst excess
//! (max U^(1/o)) the factor λ = (1 − 2·margin)/E puts the start just under the limits — raised
//! when the predecessor was slower, lowered when faster. The finest level's scans then only
//! refine it (measured on 2,000 G1 moves: see the README's "Planner speed").
//!
//! Chains are at most [`CHAIN_MAX`] sections long and start cold, so runs stay parallel and the
//! result does not depend on the number of threads.

use super::bspline::KnotVector;
use super::repair::span_excess;
use super::state::{SEARCH_MARGIN, State};
use crate::path::Toolpath;
use std::ops::Range;

/// What a section hands to a similar successor: its knots, its control points and, per search
/// kind, the last raise each knot's search found (the first step of the successor's search: a
/// converged neighbour's raises are small, and starting there saves halvings from 5 %;
/// measured on 200 G1 moves: 9 % fewer trials).
#[derive(Debug, Clone)]
pub(crate) struct Seed {
    pub(crate) kv: KnotVector,
    pub(crate) c: Vec<f64>,
    pub(crate) last_raise: Vec<Vec<f64>>,
}

/// Largest ratio of the lengths of two sections one of which starts from the other.
pub(crate) const MAX_LENGTH_RATIO: f64 = 1.5;
/// Sections in one chain at most (its first is planned cold).
pub(crate) const CHAIN_MAX: usize = 64;

/// The length of [a, b] when it is a single straight piece of the toolpath.
fn single_line(toolpath: &Toolpath, (a, b): (f64, f64)) -> Option<f64> {
    let first = toolpath
        .locate(a)
        .min(toolpath.segments.len().checked_sub(1)?);
    let mut pieces = toolpath.segments[first..]
        .iter()
        .filter(|s| s.u_end() > a && s.u_start < b);
    let seg = pieces.next()?;
    if pieces.next().is_some() || seg.curve.degree() != Some(1) {
        return None;
    }
    let len = b - a;
    (len > 0.0 && len.is_finite()).then_some(len)
}

/// Can section `next` start from the plan of section `prev`?
pub(crate) fn similar(toolpath: &Toolpath, prev: (f64, f64), next: (f64, f64)) -> bool {
    match (single_line(toolpath, prev), single_line(toolpath, next)) {
        (Some(p), Some(n)) => p.max(n) <= MAX_LENGTH_RATIO * p.min(n),
        _ => false,
    }
}

/// Consecutive runs of sections, each (after its first) similar to its predecessor, at most
/// [`CHAIN_MAX`] long; together they cover `sections` in order.
pub(crate) fn chains(toolpath: &Toolpath, sections: &[(f64, f64)]) -> Vec<Range<usize>> {
    chain_runs(sections.len(), |k| {
        similar(toolpath, sections[k - 1], sections[k])
    })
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
    let g_factor = ((1.0 - 2.0 * SEARCH_MARGIN) / worst).powf(st.chk.m);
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
