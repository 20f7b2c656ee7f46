//! The state of one section's search: knot vector, control points (values of g = u̇^m),
//! constraint samples, and per-span traverse times kept up to date incrementally.
//!
//! Changing control point i changes g on spans i−5 … i only, so a trial re-checks the samples
//! of those six spans and re-integrates their times: O(1) per trial, independent of the number
//! of knots. The total is re-summed from the span times after every scan (no drift).

use crate::constraints::{LineRow, PhaseRow};
use crate::kinematics::PathSample;
use crate::path::Toolpath;
use crate::planner::feasibility::checker::Checker;
use crate::planner::feasibility::samples::{
    GeometryPoint, PhaseRowsFn, SampleForms, SampleSet, section_geometry,
};
use crate::planner::search::exact_raise;
use crate::planner::search::slope_cache;
use crate::planner::spline::basis::KnotVector;
use crate::planner::spline::span_time::TimeQuadrature;
use std::sync::Arc;

pub(crate) struct State<'a> {
    pub(crate) kv: KnotVector,
    /// Control points (g values); c[0] = c[n−1] = 0 are the pinned rest knots.
    pub(crate) c: Vec<f64>,
    pub(crate) set: SampleSet,
    tq: TimeQuadrature,
    span_t: Vec<f64>,
    /// Spans whose time is out of date (their controls changed since it was computed): a scan
    /// raises most knots, each changing six spans, but its time is read once, at its end.
    stale: Vec<bool>,
    pub(crate) chk: &'a Checker<'a>,
    /// Edit clock: bumped by every change of `c`.
    clock: u64,
    /// Clock value of the last change of each control point.
    changed: Vec<u64>,
    /// Per search kind (single knot, each window width) and centre: the clock at which that
    /// search last found no raise (0: never). Its result depends only on the controls within
    /// [`crate::planner::spline::basis::DEGREE`] of the ones it moves, so while none of those changed, the
    /// same search would fail again and is skipped — an exact shortcut.
    failed: Vec<Vec<u64>>,
    /// Per search kind and centre, the relative raise its last search found (NaN: none yet;
    /// the first step of its next search).
    last_found: Vec<Vec<f64>>,
    /// Per search kind and centre, the sample that failed that search's last trial
    /// (`usize::MAX`: none). Only the order in which a trial checks its samples depends on it,
    /// never the answer: a search's failing trials mostly fail at the sample that failed its
    /// previous trials, scan after scan.
    culprits: Vec<Vec<usize>>,
    /// The section's geometry points ([`section_geometry`]), for the states that follow.
    pub(crate) geometry: Arc<[GeometryPoint]>,
}

/// Calls `f` with the checker's forms of a sample's rest utilisation, line form and
/// second-order rows (the latter where the checker has them): the one place that says which
/// rows a state's samples carry, for building a set and for adding to one.
fn with_forms<R>(chk: &Checker, f: impl FnOnce(&SampleForms) -> R) -> R {
    let rest = |p: &PathSample| chk.rest_utilisation(p);
    let line = |p: &PathSample, rows: &mut Vec<LineRow>| chk.line_form(p, rows);
    let phase = |p: &PathSample, rows: &mut Vec<PhaseRow>| chk.phase_rows(p, rows);
    let phase: &PhaseRowsFn<'_> = &phase;
    f(&SampleForms {
        rest: &rest,
        line: &line,
        phase: chk.phase_rowed.then_some(phase),
    })
}

/// Search kinds memoised in [`State`]: the single-knot search and one per window width.
pub(crate) const SEARCH_KINDS: usize = 3;

impl<'a> State<'a> {
    #[cfg(test)]
    pub(crate) fn new(
        toolpath: &Toolpath,
        kv: KnotVector,
        c: Vec<f64>,
        chk: &'a Checker<'a>,
    ) -> Self {
        Self::with_samples(toolpath, kv, c, chk, &[])
    }

    /// A state whose search samples include the points `extra` (u values).
    pub(crate) fn with_samples(
        toolpath: &Toolpath,
        kv: KnotVector,
        c: Vec<f64>,
        chk: &'a Checker<'a>,
        extra: &[f64],
    ) -> Self {
        let (a, b) = (kv.a(), kv.b());
        let geometry = section_geometry(toolpath, (a, b)).into();
        Self::with_geometry(toolpath, kv, c, chk, (extra, geometry))
    }

    /// [`Self::with_samples`] with the section's geometry points already found
    /// ([`section_geometry`]; another state of the same section has them in `geometry`).
    pub(crate) fn with_geometry(
        toolpath: &Toolpath,
        kv: KnotVector,
        c: Vec<f64>,
        chk: &'a Checker<'a>,
        (extra, geometry): (&[f64], Arc<[GeometryPoint]>),
    ) -> Self {
        let mut set = SampleSet::new(
            toolpath,
            &kv,
            (chk.orders, chk.path_derivatives),
            extra,
            &geometry,
        );
        with_forms(chk, |forms| set.set_forms(forms));
        let tq = TimeQuadrature::new(&kv, chk.m);
        let span_t: Vec<f64> = (0..tq.spans()).map(|s| tq.span_time(s, &c)).collect();
        let n = c.len();
        State {
            kv,
            c,
            set,
            tq,
            stale: vec![false; span_t.len()],
            span_t,
            chk,
            clock: 1,
            changed: vec![1; n],
            failed: vec![vec![0; n]; SEARCH_KINDS],
            last_found: vec![vec![f64::NAN; n]; SEARCH_KINDS],
            culprits: vec![vec![usize::MAX; n]; SEARCH_KINDS],
            geometry,
        }
    }

    pub(crate) fn controls(&self) -> usize {
        self.c.len()
    }

    /// Exact traverse time of the current profile (∞ while some span has g = 0 inside).
    pub(crate) fn time(&mut self) -> f64 {
        for s in 0..self.span_t.len() {
            if self.stale[s] {
                self.span_t[s] = self.tq.span_time(s, &self.c);
                self.stale[s] = false;
            }
        }
        self.span_t.iter().sum()
    }

    /// Spans on which control points lo..=hi act.
    pub(crate) fn spans_of(&self, lo: usize, hi: usize) -> (usize, usize) {
        let a = *self.kv.spans_of_control(lo).start();
        let b = *self.kv.spans_of_control(hi).end();
        (a, b)
    }

    /// Is the excess over the spans touched by controls lo..=hi at most `cutoff`, with the
    /// control values `c` (a sweep's private copy)?
    /// `culprit`: see [`Checker::within`].
    pub(crate) fn within_c(
        &self,
        c: &[f64],
        (lo, hi): (usize, usize),
        cutoff: f64,
        culprit: &mut usize,
    ) -> bool {
        let span_range = self.spans_of(lo, hi);
        self.chk.within(&self.set, c, span_range, cutoff, culprit)
    }

    /// The largest step t ≥ 0 along `dir` (on controls first…) that a search trial accepts,
    /// in closed form where the limits allow ([`crate::planner::search::exact_raise`]; None elsewhere, or when
    /// nothing bounds it), with the controls `c`.
    #[cfg(test)]
    pub(crate) fn largest_step(&self, c: &[f64], (first, dir): (usize, &[f64])) -> Option<f64> {
        if !self.set.has_phase_rows() || dir.is_empty() {
            return None;
        }
        let spans = self.spans_of(first, first + dir.len() - 1);
        self.largest_step_with(
            &slope_cache::fresh_slopes(&self.set, c, spans),
            (first, dir),
            spans,
        )
    }

    /// [`Self::largest_step`] from the (g, g') of the samples of `spans` (the spans controls
    /// first… touch), in sample order.
    pub(crate) fn largest_step_with(
        &self,
        slopes: &[slope_cache::Slope],
        (first, dir): (usize, &[f64]),
        spans: (usize, usize),
    ) -> Option<f64> {
        let cutoff = self.chk.search_feasible();
        let t = exact_raise::largest_step(&self.set, slopes, (first, dir), spans, cutoff);
        t.is_finite().then_some(t)
    }

    /// The relative raise search `kind` last found at `centre` (NaN: none yet).
    pub(crate) fn last_found(&self, kind: usize, centre: usize) -> f64 {
        self.last_found[kind][centre]
    }

    /// Remembers the raise search `kind` found at `centre` (a NaN keeps the old value).
    pub(crate) fn set_last_found(&mut self, kind: usize, centre: usize, found: f64) {
        if !found.is_nan() {
            self.last_found[kind][centre] = found;
        }
    }

    /// The last raise of search `kind` at every centre.
    pub(crate) fn last_found_all(&self, kind: usize) -> &[f64] {
        &self.last_found[kind]
    }

    /// Sets the last raise of search `kind` at every centre (from a similar section's plan;
    /// ignored when the control counts differ).
    pub(crate) fn set_last_found_all(&mut self, kind: usize, found: &[f64]) {
        if found.len() == self.last_found[kind].len() {
            self.last_found[kind].copy_from_slice(found);
        }
    }

    /// Sets controls lo.. to `values`; the affected span times are updated when the time is
    /// next read.
    pub(crate) fn assign(&mut self, lo: usize, values: &[f64]) {
        self.c[lo..lo + values.len()].copy_from_slice(values);
        self.clock += 1;
        self.changed[lo..lo + values.len()].fill(self.clock);
        let (a, b) = self.spans_of(lo, lo + values.len() - 1);
        self.stale[a..=b].fill(true);
    }

    /// Marks every span time out of date after edits of the controls for which `edited(i)`
    /// holds (only those count as changed for the memo).
    pub(crate) fn retime_edited(&mut self, edited: impl Fn(usize) -> bool) {
        self.clock += 1;
        for (i, t) in self.changed.iter_mut().enumerate() {
            if edited(i) {
                *t = self.clock;
            }
        }
        self.stale.fill(true);
    }

    /// Takes over the search memo of `other`, a state with the same knots and controls and a
    /// subset of these samples (more samples only make a trial stricter, so a search that
    /// failed there fails here).
    pub(crate) fn adopt_memo(&mut self, other: &State) {
        if other.c.len() != self.c.len() {
            return;
        }
        self.clock = other.clock;
        self.changed.clone_from(&other.changed);
        self.failed.clone_from(&other.failed);
        self.last_found.clone_from(&other.last_found);
    }

    /// Adds the points `extra` (u values) to the search samples, as a state built with them
    /// would have them ([`SampleSet::insert_points`]). The memo stays exact, as
    /// [`Self::adopt_memo`] keeps it: more samples only make a trial stricter. The culprit
    /// hints are dropped (they are sample indices, which move).
    pub(crate) fn add_samples(&mut self, toolpath: &Toolpath, extra: &[f64]) {
        let chk = self.chk;
        with_forms(chk, |forms| {
            self.set
                .insert_points(toolpath, (&self.kv, chk.path_derivatives), extra, forms)
        });
        for hints in &mut self.culprits {
            hints.fill(usize::MAX);
        }
    }

    /// Starts the search afresh from the controls `c` on these knots and samples, as a new
    /// state would (no search memo), and returns the controls it had: a level start that is
    /// tried from other values keeps its sample set, the largest part of a state.
    pub(crate) fn restart_with(&mut self, c: Vec<f64>) -> Vec<f64> {
        debug_assert_eq!(c.len(), self.c.len());
        let old = std::mem::replace(&mut self.c, c);
        self.retime();
        for kind in 0..SEARCH_KINDS {
            self.failed[kind].fill(0);
            self.last_found[kind].fill(f64::NAN);
            self.culprits[kind].fill(usize::MAX);
        }
        old
    }

    /// Marks every span time out of date (after bulk edits of `c`).
    pub(crate) fn retime(&mut self) {
        self.clock += 1;
        self.changed.fill(self.clock);
        self.stale.fill(true);
    }

    /// Would search `kind` moving controls lo..=hi (centred on `centre`) fail again, as it did
    /// last time with every control it reads unchanged since?
    pub(crate) fn known_stuck(&self, kind: usize, centre: usize, (lo, hi): (usize, usize)) -> bool {
        let stamp = self.failed[kind][centre];
        if stamp == 0 {
            return false;
        }
        let reach = crate::planner::spline::basis::DEGREE;
        let a = lo.saturating_sub(reach);
        let b = (hi + reach).min(self.c.len() - 1);
        self.changed[a..=b].iter().all(|&t| t <= stamp)
    }

    /// The sample that failed the last trial of search `kind` at `centre` (a hint).
    pub(crate) fn culprit(&self, kind: usize, centre: usize) -> usize {
        self.culprits[kind][centre]
    }

    /// Remembers the sample that failed the last trial of search `kind` at `centre`.
    pub(crate) fn set_culprit(&mut self, kind: usize, centre: usize, sample: usize) {
        self.culprits[kind][centre] = sample;
    }

    /// Records that search `kind` at `centre` found no raise with the current controls.
    pub(crate) fn mark_stuck(&mut self, kind: usize, centre: usize) {
        self.failed[kind][centre] = self.clock;
    }

    /// Knot speeds u̇ = c^(1/m) of all control points.
    pub(crate) fn knot_ud(&self) -> Vec<f64> {
        self.c
            .iter()
            .map(|&g| g.max(0.0).powf(1.0 / self.chk.m))
            .collect()
    }

    /// (Greville abscissa, u̇) per control point.
    pub(crate) fn knots(&self) -> Vec<(f64, f64)> {
        let ud = self.knot_ud();
        (0..self.c.len())
            .map(|i| (self.kv.greville(i), ud[i]))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::test_support::{VaFixture, start};

    /// Span times brought up to date when the time is read equal those of a state built from
    /// the same controls, after single assignments, windows and a bulk edit.
    #[test]
    fn the_time_after_edits_is_that_of_a_fresh_state() {
        let fx = VaFixture::new();
        let chk = fx.checker();
        let kv = fx.knots(24);
        let mut st = State::new(&fx.tp, kv.clone(), start(&kv), &chk);
        let t0 = st.time();
        let edits: [(usize, &[f64]); 4] = [
            (5, &[2.0e4]),
            (10, &[3.0e4, 3.5e4, 3.0e4]),
            (1, &[10.0]),
            (20, &[5.0e3, 6.0e3]),
        ];
        for (lo, values) in edits {
            st.assign(lo, values);
            let mut fresh = State::new(&fx.tp, kv.clone(), st.c.clone(), &chk);
            assert_eq!(st.time(), fresh.time(), "after assigning at {lo}");
        }
        assert_ne!(st.time(), t0);
        st.c.iter_mut().for_each(|c| *c *= 0.5);
        st.retime();
        let mut fresh = State::new(&fx.tp, kv.clone(), st.c.clone(), &chk);
        assert_eq!(st.time(), fresh.time(), "after a bulk edit");
    }

    /// A restarted state is a fresh one: its time is that of a state built from the new
    /// controls, no search is remembered as stuck, and it hands back the controls it had.
    #[test]
    fn a_restart_forgets_the_search_and_returns_the_old_controls() {
        let fx = VaFixture::new();
        let chk = fx.checker();
        let kv = fx.knots(24);
        let c0 = start(&kv);
        let mut st = State::new(&fx.tp, kv.clone(), c0.clone(), &chk);
        st.assign(7, &[2.0e4]);
        st.mark_stuck(0, 12);
        assert!(
            st.known_stuck(0, 12, (12, 12)),
            "the memo holds before the restart"
        );
        let halved: Vec<f64> = c0.iter().map(|c| 0.5 * c).collect();
        let old = st.restart_with(halved.clone());
        let mut want = c0.clone();
        want[7] = 2.0e4;
        assert_eq!(old, want);
        assert!(!st.known_stuck(0, 12, (12, 12)));
        let mut fresh = State::new(&fx.tp, kv, halved, &chk);
        assert_eq!(st.time(), fresh.time());
    }
}
