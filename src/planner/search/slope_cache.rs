//! g and g' at a run of search samples, kept up to date while a sweep moves controls.
//!
//! A closed-form raise ([`crate::planner::search::exact_raise`]) reads at every sample of the six spans a
//! knot touches
//!
//!   g = Σⱼ Nⱼ·cⱼ,   g' = Σⱼ Nⱼ'·cⱼ   (j over the six controls acting on the sample's span),
//!
//! and a scan visits each sample once per knot over it: six times, where each control moves
//! at most once (in a window pass up to about five times). So the pairs are tabulated once per
//! sweep, span by span on first read, and a move of control i by Δ adds Δ·Nᵢ and Δ·Nᵢ' to the
//! samples of spans i − 5 … i that are tabulated. Sums of a few dozen moves at most differ from
//! a fresh evaluation by a few ulps, far inside the raise's rounding slack.
//!
//! The table covers the spans a chunk of a sweep can read ([`SlopeCache::covers`]); a raise
//! outside them evaluates afresh.

use crate::planner::feasibility::samples::SampleSet;
use crate::planner::spline::basis::ORDER;
use std::ops::{Range, RangeInclusive};

/// (g, g') at a sample.
pub(crate) type Slope = [f64; 2];

/// The (g, g') of the samples of a run of spans, for one sweep's controls.
#[derive(Debug)]
pub(crate) struct SlopeCache {
    spans: RangeInclusive<usize>,
    /// The first sample of the first span.
    first_sample: usize,
    /// Per span of `spans`: tabulated yet?
    filled: Vec<bool>,
    values: Vec<Slope>,
}

impl SlopeCache {
    /// An empty table for spans `lo..=hi` of the sample set.
    pub(crate) fn new(set: &SampleSet, (lo, hi): (usize, usize)) -> Self {
        let samples = set.range(lo, hi);
        SlopeCache {
            spans: lo..=hi,
            first_sample: samples.start,
            filled: vec![false; hi + 1 - lo],
            values: vec![[0.0; 2]; samples.len()],
        }
    }

    /// Does the table hold spans lo..=hi?
    pub(crate) fn covers(&self, (lo, hi): (usize, usize)) -> bool {
        self.spans.contains(&lo) && self.spans.contains(&hi)
    }

    /// (g, g') of the samples of spans lo..=hi (covered, see [`Self::covers`]) for the
    /// controls c, in sample order: tabulated from c where not yet.
    pub(crate) fn slopes(
        &mut self,
        set: &SampleSet,
        c: &[f64],
        (lo, hi): (usize, usize),
    ) -> &[Slope] {
        let first_span = *self.spans.start();
        for s in lo..=hi {
            if !std::mem::replace(&mut self.filled[s - first_span], true) {
                for i in set.range(s, s) {
                    self.values[i - self.first_sample] = fresh(set, c, i);
                }
            }
        }
        &self.values[self.local(set.range(lo, hi))]
    }

    /// Control i moved by `delta`: the tabulated samples it acts on follow.
    #[inline]
    pub(crate) fn moved(&mut self, set: &SampleSet, i: usize, delta: f64) {
        let first_span = *self.spans.start();
        let lo = i.saturating_sub(ORDER - 1).max(first_span);
        let hi = i.min(*self.spans.end());
        for s in lo..=hi {
            if !self.filled[s - first_span] {
                continue;
            }
            let local = self.local(set.range(s, s));
            for (v, (n, dn)) in self.values[local].iter_mut().zip(set.span_column(s, i - s)) {
                v[0] += delta * n;
                v[1] += delta * dn;
            }
        }
    }

    fn local(&self, samples: Range<usize>) -> Range<usize> {
        samples.start - self.first_sample..samples.end - self.first_sample
    }
}

/// (g, g') at sample i for the controls c, evaluated afresh.
pub(crate) fn fresh(set: &SampleSet, c: &[f64], i: usize) -> Slope {
    let gd = set.g_ders(i, c);
    [gd[0], gd[1]]
}

/// (g, g') of the samples of spans lo..=hi for the controls c, evaluated afresh.
pub(crate) fn fresh_slopes(set: &SampleSet, c: &[f64], (lo, hi): (usize, usize)) -> Vec<Slope> {
    set.range(lo, hi).map(|i| fresh(set, c, i)).collect()
}

#[cfg(test)]
mod tests {
    use super::{SlopeCache, fresh_slopes};
    use crate::planner::search::state::State;
    use crate::planner::test_support::{VaFixture, start};
    use approx::assert_relative_eq;

    /// After moves of single controls and of runs of them (some before the spans they touch
    /// are first read, some after), the table gives what a fresh evaluation gives, on the line,
    /// the curve and across their joint; a range outside it is not covered.
    #[test]
    fn the_table_follows_the_moves() {
        let fx = VaFixture::new();
        let chk = fx.checker();
        let kv = fx.knots(24);
        let mut c = start(&kv);
        let st = State::new(&fx.tp, kv.clone(), c.clone(), &chk);
        let (lo, hi) = (4, 19);
        let mut table = SlopeCache::new(&st.set, (lo, hi));
        assert!(table.covers((lo, hi)) && table.covers((7, 9)));
        assert!(!table.covers((lo - 1, 9)) && !table.covers((7, hi + 1)));
        // (control, factor) moves, read in between at (spans)
        let moves: [(usize, f64, (usize, usize)); 6] = [
            (9, 1.7, (4, 9)),
            (10, 0.4, (10, 19)),
            (3, 2.5, (4, 8)),
            (20, 1.3, (15, 19)),
            (12, 0.0, (7, 12)),
            (24, 3.0, (19, 19)),
        ];
        table.slopes(&st.set, &c, (6, 8));
        for (i, factor, read) in moves {
            let delta = c[i] * (factor - 1.0);
            table.moved(&st.set, i, delta);
            c[i] += delta;
            let want = fresh_slopes(&st.set, &c, read);
            let got = table.slopes(&st.set, &c, read);
            assert_eq!(got.len(), want.len());
            for k in 0..2 {
                // rounding relative to the largest of the read values
                let scale = want.iter().fold(0.0f64, |m, w| m.max(w[k].abs()));
                assert!(scale > 0.0);
                for (g, w) in got.iter().zip(&want) {
                    assert_relative_eq!(g[k], w[k], epsilon = 1e-12 * scale);
                }
            }
        }
        let all = table.slopes(&st.set, &c, (lo, hi)).to_vec();
        assert_eq!(all.len(), st.set.range(lo, hi).len());
    }
}
