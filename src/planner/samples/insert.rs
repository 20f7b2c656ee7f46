//! New points added to a sample set in place: the set [`SampleSet::new`] would build with
//! them among its extras, field for field, without recomputing the samples it has.
//!
//! `new` sorts every point by (u, segment), the joint's right-hand sample first among equal
//! keys, and keeps one point per key. An added point (u, segment of u) whose key a sample
//! already has is dropped; any other goes where its key sorts. A sample's span depends on its
//! u alone (the first span whose end lies above u), so the kept samples keep theirs, and only
//! the added points get path derivatives, basis rows, rest utilisations, line forms and
//! second-order rows. The dense check's peaks are added this way ([`super::super::relearn`]):
//! rebuilding a 100,000-span set each round cost its samples' derivatives again and held two
//! sets at once.

use super::{
    LineRow, NOT_ON_LINE, PathSample, PhaseRow, REST_FLOOR_MIN, SampleSet, push_line_form,
    push_phase_rows,
};
use crate::path::Toolpath;
use crate::planner::bspline::{KnotVector, ORDER};

/// A sample's line form, appending its rows ([`SampleSet::set_line_forms`]).
pub(crate) type LineFormFn<'f> = dyn Fn(&PathSample, &mut Vec<LineRow>) -> Option<[f64; 6]> + 'f;
/// A sample's second-order rows, appended ([`SampleSet::set_phase_rows`]).
pub(crate) type PhaseRowsFn<'f> = dyn Fn(&PathSample, &mut Vec<PhaseRow>) + 'f;

/// How a sample's data beyond its geometry is formed (the checker's, as a state sets them).
pub(crate) struct SampleForms<'f> {
    /// The utilisation at rest ([`SampleSet::set_rest_utilisation`]).
    pub(crate) rest: &'f (dyn Fn(&PathSample) -> f64 + 'f),
    /// The line form ([`SampleSet::set_line_forms`]).
    pub(crate) line: &'f LineFormFn<'f>,
    /// The second-order rows, where the set records them ([`SampleSet::set_phase_rows`]).
    pub(crate) phase: Option<&'f PhaseRowsFn<'f>>,
}

/// Where a sample of the merged set comes from.
#[derive(Clone, Copy)]
enum Source {
    Kept(usize),
    Added(f64, usize),
}

impl SampleSet {
    /// Adds the points `extra` (u values) as [`SampleSet::new`] on `kv` with the same
    /// `path_derivatives` would have them; `forms` as the set's were formed.
    pub(crate) fn insert_points(
        &mut self,
        toolpath: &Toolpath,
        (kv, path_derivatives): (&KnotVector, usize),
        extra: &[f64],
        forms: &SampleForms,
    ) {
        let order = self.merged_order(toolpath, kv, extra);
        if order.len() == self.len() {
            return;
        }
        let right: Vec<bool> = {
            let mut right = vec![false; self.len()];
            for &(_, r) in &self.joints {
                right[r] = true;
            }
            right
        };
        let old = std::mem::replace(self, self.emptied(order.len(), kv.spans()));
        let mut joint_spans = Vec::new();
        let mut span = 0;
        for (idx, &src) in order.iter().enumerate() {
            let (path, seg, is_right) = match src {
                Source::Kept(i) => {
                    span = old.span[i] as usize;
                    let width = old.nd * ORDER;
                    self.basis
                        .extend_from_slice(&old.basis[i * width..(i + 1) * width]);
                    (old.path[i], old.seg[i], right[i])
                }
                Source::Added(u, seg) => {
                    span = kv.span_from(span, u);
                    let ders = kv.basis_ders(span, u, self.nd);
                    for row in ders.iter().take(self.nd) {
                        self.basis.extend_from_slice(row);
                    }
                    let path = toolpath.sample_jet_in(seg, u, path_derivatives);
                    (path, seg as u32, false)
                }
            };
            self.path.push(path);
            self.seg.push(seg);
            self.span.push(span as u32);
            self.span_start[span + 1] += 1;
            if is_right && idx > 0 {
                self.joints.push((idx - 1, idx));
                joint_spans.push(span);
            }
        }
        for s in 0..kv.spans() {
            self.span_start[s + 1] += self.span_start[s];
        }
        for &s in &joint_spans {
            self.joint_start[s + 1] += 1;
        }
        for s in 0..kv.spans() {
            self.joint_start[s + 1] += self.joint_start[s];
        }
        self.merge_rest_floor(&old, &order, forms.rest);
        self.merge_line_forms(&old, &order, forms.line);
        if let Some(rows) = forms.phase.filter(|_| old.has_phase_rows()) {
            self.merge_phase_rows(&old, &order, rows);
        }
    }

    /// The merged samples in `new`'s order: the kept ones and the added points whose key no
    /// sample has.
    fn merged_order(&self, toolpath: &Toolpath, kv: &KnotVector, extra: &[f64]) -> Vec<Source> {
        let (a, b) = (kv.a(), kv.b());
        let mut added: Vec<(f64, usize)> = extra
            .iter()
            .filter(|&&u| u > a && u < b)
            .map(|&u| (u, toolpath.locate(u)))
            .collect();
        added.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        added.dedup();
        let key = |i: usize| (self.path[i].u, self.seg[i] as usize);
        let before = |x: (f64, usize), y: (f64, usize)| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1));
        let mut order = Vec::with_capacity(self.len() + added.len());
        let mut i = 0;
        for p in added {
            while i < self.len() && before(key(i), p).is_lt() {
                order.push(Source::Kept(i));
                i += 1;
            }
            let taken = (i < self.len() && before(key(i), p).is_eq())
                || (i > 0 && before(key(i - 1), p).is_eq());
            if !taken {
                order.push(Source::Added(p.0, p.1));
            }
        }
        order.extend((i..self.len()).map(Source::Kept));
        order
    }

    /// A set with this one's layout and no samples, sized for `samples` on `spans` spans.
    fn emptied(&self, samples: usize, spans: usize) -> SampleSet {
        SampleSet {
            path: Vec::with_capacity(samples),
            seg: Vec::with_capacity(samples),
            basis: Vec::with_capacity(samples * self.nd * ORDER),
            nd: self.nd,
            span: Vec::with_capacity(samples),
            span_start: vec![0; spans + 1],
            joints: Vec::with_capacity(self.joints.len()),
            joint_start: vec![0; spans + 1],
            rest_floor: Vec::new(),
            line_index: Vec::new(),
            line_forms: Vec::new(),
            line_rows: Vec::new(),
            phase_start: Vec::new(),
            phase_rows: Vec::new(),
        }
    }

    /// Rest utilisations: the kept samples' values and the added ones'. An empty record (no
    /// value above [`REST_FLOOR_MIN`]) stays empty unless an added one is above it; then every
    /// value is formed again, as `set_rest_utilisation` would.
    fn merge_rest_floor(
        &mut self,
        old: &SampleSet,
        order: &[Source],
        rest: &dyn Fn(&PathSample) -> f64,
    ) {
        let added = |k: usize| rest(&self.path[k]);
        if old.rest_floor.is_empty() {
            let any_above = order
                .iter()
                .enumerate()
                .any(|(k, s)| matches!(s, Source::Added(..)) && added(k) > REST_FLOOR_MIN);
            if any_above {
                self.set_rest_utilisation(rest);
            }
            return;
        }
        self.rest_floor = order
            .iter()
            .enumerate()
            .map(|(k, s)| match *s {
                Source::Kept(i) => old.rest_floor[i],
                Source::Added(..) => added(k),
            })
            .collect();
    }

    /// Line forms: the kept samples' (their rows re-based) and the added ones'; none recorded
    /// while no sample has one.
    fn merge_line_forms(&mut self, old: &SampleSet, order: &[Source], form: &LineFormFn) {
        let (mut forms, mut rows) = (Vec::new(), Vec::new());
        let index: Vec<u32> = order
            .iter()
            .enumerate()
            .map(|(k, s)| match *s {
                Source::Kept(i) => match old.line_form(i) {
                    Some((w, r)) => {
                        let from = rows.len() as u32;
                        rows.extend_from_slice(r);
                        forms.push((*w, (from, rows.len() as u32)));
                        forms.len() as u32 - 1
                    }
                    None => NOT_ON_LINE,
                },
                Source::Added(..) => push_line_form(&self.path[k], &form, (&mut forms, &mut rows)),
            })
            .collect();
        if !forms.is_empty() {
            self.line_index = index;
            self.line_forms = forms;
            self.line_rows = rows;
        }
    }

    /// Second-order rows: the kept samples' and the added ones'.
    fn merge_phase_rows(&mut self, old: &SampleSet, order: &[Source], rows: &PhaseRowsFn) {
        let mut start = Vec::with_capacity(order.len() + 1);
        let mut all = Vec::with_capacity(old.phase_rows.len() + 3 * (order.len() - old.len()));
        let mut scratch = Vec::new();
        for (k, s) in order.iter().enumerate() {
            start.push(all.len() as u32);
            match *s {
                Source::Kept(i) => all.extend_from_slice(old.phase_rows(i)),
                Source::Added(..) => {
                    push_phase_rows(&self.path[k], &rows, (&mut all, &mut scratch))
                }
            }
        }
        start.push(all.len() as u32);
        self.phase_start = start;
        self.phase_rows = all;
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::test_support::VaFixture;
    use super::*;

    /// Points added to a set give the set built with them, field for field: new points
    /// inside spans, at a sample's u (dropped), at the joint, outside the section, repeated,
    /// and in two rounds.
    #[test]
    fn added_points_give_the_set_built_with_them() {
        let fx = VaFixture::new();
        let chk = fx.checker();
        let kv = fx.knots(24);
        let (a, b) = (kv.a(), kv.b());
        let geometry = super::super::section_geometry(&fx.tp, (a, b));
        let nd = (chk.orders, chk.path_derivatives);
        let build = |extra: &[f64]| {
            let mut set = SampleSet::new(&fx.tp, &kv, nd, extra, &geometry);
            set.set_rest_utilisation(|p| chk.rest_utilisation(p));
            set.set_line_forms(|p, rows| chk.line_form(p, rows));
            set.set_phase_rows(|p, rows| chk.phase_rows(p, rows));
            set
        };
        let rest = |p: &PathSample| chk.rest_utilisation(p);
        let line = |p: &PathSample, rows: &mut Vec<LineRow>| chk.line_form(p, rows);
        let phase = |p: &PathSample, rows: &mut Vec<PhaseRow>| chk.phase_rows(p, rows);
        let forms = SampleForms {
            rest: &rest,
            line: &line,
            phase: Some(&phase),
        };
        let base = build(&[]);
        let existing = base.path[37].u;
        let joint = fx.tp.segments[1].u_start;
        let first: Vec<f64> = vec![
            a + 0.013 * (b - a),
            existing,
            joint,
            a + 0.5 * (b - a) + 1e-7,
            b + 1.0,
            a,
            a + 0.013 * (b - a),
            b - 1e-9 * (b - a),
        ];
        let second = [a + 0.77 * (b - a), a + 0.2 * (b - a)];
        let mut grown = base.clone();
        grown.insert_points(&fx.tp, (&kv, chk.path_derivatives), &first, &forms);
        assert_eq!(grown, build(&first), "after one round");
        assert!(grown.len() > base.len() + 2, "the new points are in");
        grown.insert_points(&fx.tp, (&kv, chk.path_derivatives), &second, &forms);
        let all: Vec<f64> = first.iter().chain(&second).copied().collect();
        assert_eq!(grown, build(&all), "after two rounds");
    }
}
