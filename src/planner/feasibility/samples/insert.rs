//! New points added to a sample set in place: the set [`SampleSet::new`] would build with
//! them among its extras, field for field, without recomputing the samples it has.
//!
//! `new` sorts every point by (u, segment), the joint's right-hand sample first among equal
//! keys, and keeps one point per key. An added point (u, segment of u) whose key a sample
//! already has is dropped; any other goes where its key sorts. A sample's span depends on its
//! u alone (the first span whose end lies above u), so the kept samples keep theirs, and only
//! the added points get path derivatives, basis rows, rest utilisations, line forms and
//! second-order rows. The dense check's peaks are added this way ([`crate::planner::finish::relearn`]):
//! rebuilding a 100,000-span set each round cost its samples' derivatives again and held two
//! sets at once.

use super::{
    LineFormFn, NOT_ON_LINE, PathSample, PhaseRow, REST_FLOOR_MIN, SampleForms, SampleSet,
    push_line_form, push_phase_rows,
};
use crate::path::Toolpath;
use crate::planner::spline::basis::{KnotVector, ORDER};

/// Where a sample of the merged set comes from: a kept sample's index, or the index of an
/// added point.
#[derive(Clone, Copy)]
enum Source {
    Kept(usize),
    Added(usize),
}

/// An added point's sample, formed before the set's vectors are spread.
struct Added {
    path: PathSample,
    seg: u32,
    span: u32,
    basis: [[f64; ORDER]; ORDER],
}

impl SampleSet {
    /// Adds the points `extra` (u values) as [`SampleSet::new`] on `kv` with the same
    /// `path_derivatives` would have them; `forms` as the set's were formed. The vectors grow
    /// in place (at most one reallocation each), each kept sample moved toward the back once:
    /// no second set is held.
    pub(crate) fn insert_points(
        &mut self,
        toolpath: &Toolpath,
        (kv, path_derivatives): (&KnotVector, usize),
        extra: &[f64],
        forms: &SampleForms,
    ) {
        debug_assert_eq!(
            forms.phase.is_some(),
            self.has_phase_rows(),
            "the rows are formed as the set's were"
        );
        let (order, points) = self.merged_order(toolpath, kv, extra);
        if order.len() == self.len() {
            return;
        }
        let added = self.added_samples(kv, path_derivatives, toolpath, (&order, &points));
        let right = self.right_samples();
        let rest: Vec<f64> = added.iter().map(|a| (forms.rest)(&a.path)).collect();
        let phase: Option<Vec<Vec<PhaseRow>>> =
            forms.phase.filter(|_| self.has_phase_rows()).map(|rows| {
                let mut scratch = Vec::new();
                added
                    .iter()
                    .map(|a| {
                        let mut out = Vec::new();
                        push_phase_rows(&a.path, &rows, (&mut out, &mut scratch));
                        out
                    })
                    .collect()
            });
        let width = self.nd * ORDER;
        let filler = added[0].path;
        spread(&mut self.path, 1, &order, filler, |j, out| {
            out[0] = added[j].path
        });
        spread(&mut self.seg, 1, &order, 0, |j, out| out[0] = added[j].seg);
        spread(&mut self.span, 1, &order, 0, |j, out| {
            out[0] = added[j].span
        });
        let nd = self.nd;
        spread(&mut self.basis, width, &order, 0.0, |j, out| {
            for (k, row) in added[j].basis.iter().take(nd).enumerate() {
                out[k * ORDER..(k + 1) * ORDER].copy_from_slice(row);
            }
        });
        if !self.rest_floor.is_empty() {
            spread(&mut self.rest_floor, 1, &order, 0.0, |j, out| {
                out[0] = rest[j]
            });
        } else if rest.iter().any(|&r| r > REST_FLOOR_MIN) {
            self.set_rest_utilisation(forms.rest);
        }
        if let Some(rows) = phase {
            self.spread_phase_rows(&order, &rows);
        }
        self.merge_line_forms(&order, forms.line);
        self.index_spans_and_joints(kv.spans(), &order, &right);
    }

    /// The merged samples in `new`'s order (kept ones and added points whose key no sample
    /// has), and the added points (u, segment).
    fn merged_order(
        &self,
        toolpath: &Toolpath,
        kv: &KnotVector,
        extra: &[f64],
    ) -> (Vec<Source>, Vec<(f64, usize)>) {
        let (a, b) = (kv.a(), kv.b());
        let mut candidates: Vec<(f64, usize)> = extra
            .iter()
            .filter(|&&u| u > a && u < b)
            .map(|&u| (u, toolpath.locate(u)))
            .collect();
        candidates.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        candidates.dedup();
        let key = |i: usize| (self.path[i].u, self.seg[i] as usize);
        let cmp = |x: (f64, usize), y: (f64, usize)| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1));
        let mut order = Vec::with_capacity(self.len() + candidates.len());
        let mut points = Vec::new();
        let mut i = 0;
        for p in candidates {
            while i < self.len() && cmp(key(i), p).is_lt() {
                order.push(Source::Kept(i));
                i += 1;
            }
            let taken =
                (i < self.len() && cmp(key(i), p).is_eq()) || (i > 0 && cmp(key(i - 1), p).is_eq());
            if !taken {
                order.push(Source::Added(points.len()));
                points.push(p);
            }
        }
        order.extend((i..self.len()).map(Source::Kept));
        (order, points)
    }

    /// The added points' samples: a point's span is the first whose end lies above it, found
    /// walking forward from the sample before it, as `new` does.
    fn added_samples(
        &self,
        kv: &KnotVector,
        path_derivatives: usize,
        toolpath: &Toolpath,
        (order, points): (&[Source], &[(f64, usize)]),
    ) -> Vec<Added> {
        let mut span = 0;
        let mut out = Vec::with_capacity(points.len());
        for src in order {
            match *src {
                Source::Kept(i) => span = self.span[i] as usize,
                Source::Added(j) => {
                    let (u, seg) = points[j];
                    span = kv.span_from(span, u);
                    out.push(Added {
                        path: toolpath.sample_jet_in(seg, u, path_derivatives),
                        seg: seg as u32,
                        span: span as u32,
                        basis: kv.basis_ders(span, u, self.nd),
                    });
                }
            }
        }
        out
    }

    /// Per sample, whether it is the right-hand sample of a joint.
    fn right_samples(&self) -> Vec<bool> {
        let mut right = vec![false; self.len()];
        for &(_, r) in &self.joints {
            right[r] = true;
        }
        right
    }

    /// Second-order rows moved to their merged places, the added points' (`added`) filled in.
    fn spread_phase_rows(&mut self, order: &[Source], added: &[Vec<PhaseRow>]) {
        let old_start = std::mem::take(&mut self.phase_start);
        let mut start = Vec::with_capacity(order.len() + 1);
        start.push(0u32);
        for src in order {
            let len = match *src {
                Source::Kept(i) => old_start[i + 1] - old_start[i],
                Source::Added(j) => added[j].len() as u32,
            };
            start.push(start.last().copied().unwrap_or(0) + len);
        }
        let total = *start.last().unwrap_or(&0) as usize;
        self.phase_rows.resize(total, [0.0; 2]);
        // backward: a kept sample's rows only move toward the back, past rows already read
        for (k, src) in order.iter().enumerate().rev() {
            let to = start[k] as usize;
            match *src {
                Source::Kept(i) => {
                    let from = old_start[i] as usize..old_start[i + 1] as usize;
                    self.phase_rows.copy_within(from, to);
                }
                Source::Added(j) => {
                    self.phase_rows[to..to + added[j].len()].copy_from_slice(&added[j])
                }
            }
        }
        self.phase_start = start;
    }

    /// Line forms: the kept samples' (their rows re-based) and the added ones', in sample
    /// order; none recorded while no sample has one. Reads the merged path samples.
    fn merge_line_forms(&mut self, order: &[Source], form: &LineFormFn<'_>) {
        let old_index = std::mem::take(&mut self.line_index);
        let old_forms = std::mem::take(&mut self.line_forms);
        let old_rows = std::mem::take(&mut self.line_rows);
        let (mut forms, mut rows) = (Vec::new(), Vec::new());
        let index: Vec<u32> = order
            .iter()
            .enumerate()
            .map(|(k, s)| match *s {
                Source::Kept(i) => {
                    match old_index.get(i).and_then(|&f| old_forms.get(f as usize)) {
                        Some(&(w, (a, b))) => {
                            let from = rows.len() as u32;
                            rows.extend_from_slice(&old_rows[a as usize..b as usize]);
                            forms.push((w, (from, rows.len() as u32)));
                            forms.len() as u32 - 1
                        }
                        None => NOT_ON_LINE,
                    }
                }
                Source::Added(..) => push_line_form(&self.path[k], &form, (&mut forms, &mut rows)),
            })
            .collect();
        if !forms.is_empty() {
            self.line_index = index;
            self.line_forms = forms;
            self.line_rows = rows;
        }
    }

    /// Span and joint tables of the merged samples (`right`: the kept samples' joint flags).
    fn index_spans_and_joints(&mut self, spans: usize, order: &[Source], right: &[bool]) {
        self.span_start = vec![0; spans + 1];
        self.joint_start = vec![0; spans + 1];
        self.joints.clear();
        for (k, src) in order.iter().enumerate() {
            let span = self.span[k] as usize;
            self.span_start[span + 1] += 1;
            if matches!(*src, Source::Kept(i) if right[i]) && k > 0 {
                self.joints.push((k - 1, k));
                self.joint_start[span + 1] += 1;
            }
        }
        for s in 0..spans {
            self.span_start[s + 1] += self.span_start[s];
            self.joint_start[s + 1] += self.joint_start[s];
        }
    }
}

/// Grows `v` (rows of `width` items, one per sample) to the merged samples in place: each
/// kept row moved to its place, walking backward (a kept sample only moves toward the back,
/// past rows already read), each added one filled by `fill` (its index among the added).
fn spread<T: Copy>(
    v: &mut Vec<T>,
    width: usize,
    order: &[Source],
    filler: T,
    mut fill: impl FnMut(usize, &mut [T]),
) {
    v.resize(order.len() * width, filler);
    for (k, src) in order.iter().enumerate().rev() {
        let to = k * width;
        match *src {
            Source::Kept(i) if i != k => v.copy_within(i * width..(i + 1) * width, to),
            Source::Kept(_) => {}
            Source::Added(j) => fill(j, &mut v[to..to + width]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::LineRow;
    use crate::planner::test_support::VaFixture;

    /// Points added to a set give the set built with them, field for field: new points
    /// inside spans, at a sample's u (dropped), at the joint, outside the section, repeated,
    /// and in two rounds; with no rest utilisation recorded, one recorded, and one that only
    /// an added point brings above the record's floor.
    #[test]
    fn added_points_give_the_set_built_with_them() {
        let fx = VaFixture::new();
        let chk = fx.checker();
        let kv = fx.knots(24);
        let (a, b) = (kv.a(), kv.b());
        let geometry = super::super::section_geometry(&fx.tp, (a, b));
        let nd = (chk.orders, chk.path_derivatives);
        let near = a + 0.013 * (b - a);
        let rests: [&dyn Fn(&PathSample) -> f64; 3] = [
            &|p: &PathSample| chk.rest_utilisation(p),
            &|p: &PathSample| if p.u < a + 0.1 * (b - a) { 0.995 } else { 0.5 },
            &|p: &PathSample| if p.u == near { 0.995 } else { 0.5 },
        ];
        for (case, rest) in rests.into_iter().enumerate() {
            let build = |extra: &[f64]| {
                let mut set = SampleSet::new(&fx.tp, &kv, nd, extra, &geometry);
                set.set_rest_utilisation(rest);
                set.set_line_forms(|p, rows| chk.line_form(p, rows));
                set.set_phase_rows(|p, rows| chk.phase_rows(p, rows));
                set
            };
            let line = |p: &PathSample, rows: &mut Vec<LineRow>| chk.line_form(p, rows);
            let phase = |p: &PathSample, rows: &mut Vec<PhaseRow>| chk.phase_rows(p, rows);
            let forms = SampleForms {
                rest,
                line: &line,
                phase: Some(&phase),
            };
            let base = build(&[]);
            let existing = base.path[37].u;
            let joint = fx.tp.segments[1].u_start;
            let first: Vec<f64> = vec![
                near,
                existing,
                joint,
                a + 0.5 * (b - a) + 1e-7,
                b + 1.0,
                a,
                near,
                b - 1e-9 * (b - a),
            ];
            let second = [a + 0.77 * (b - a), a + 0.2 * (b - a)];
            let mut grown = base.clone();
            grown.insert_points(&fx.tp, (&kv, chk.path_derivatives), &first, &forms);
            assert_eq!(grown, build(&first), "case {case}, after one round");
            assert!(grown.len() > base.len() + 2, "the new points are in");
            grown.insert_points(&fx.tp, (&kv, chk.path_derivatives), &second, &forms);
            let all: Vec<f64> = first.iter().chain(&second).copied().collect();
            assert_eq!(grown, build(&all), "case {case}, after two rounds");
            let recorded = [false, true, true][case];
            assert_eq!(!grown.rest_floor.is_empty(), recorded, "case {case}");
            assert_eq!(base.rest_floor.is_empty(), case != 1, "case {case}");
        }
    }
}
