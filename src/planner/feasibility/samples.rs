//! Where the constraints are checked during the search.
//!
//! Per knot span: `PER_SPAN` uniform points (`PER_SPAN_LINE` on a span within one straight
//! piece; next to the end spans `PER_SPAN_NEAR_END`, `PER_SPAN_NEAR_END_LINE`),
//! `END_SPAN_SAMPLES` more in the end spans. Per toolpath segment inside the section: both
//! one-sided samples at every joint (P'' and P''' jump there), the zeros of each axis' P''
//! (extrema of the axis velocity factor |P'ᵢ|) and the local maxima of the curvature
//! κ = |P' × P''| / |P'|³ (found on a grid of `CURVATURE_GRID` points and refined by a
//! parabola through the grid maximum). Samples are sorted by u and grouped by knot span, each
//! with its basis values and derivatives precomputed, so a trial on control point i evaluates
//! exactly the samples of spans i−5 … i.

use crate::constraints::{LineRow, PhaseRow};
use crate::kinematics::PathSample;
use crate::path::Toolpath;
use crate::planner::spline::basis::{KnotVector, ORDER};

mod insert;

/// Uniform constraint samples per knot span.
pub(crate) const PER_SPAN: usize = 8;
/// Uniform samples per span inside one straight piece (P'' ≡ 0: a derivative limit reads the
/// profile alone, |u⁽ᵒ⁾|·wₒ, a piezo envelope a row fixed by the position, |a + b·u̇ + c·ü|; no
/// path curvature varies across the span). The dense check finds
/// what lies between them and adds it to the samples (`finish::relearn`); half of
/// [`PER_SPAN`] costs less and plans as fast (history: docs/planner.md, design log).
pub(crate) const PER_SPAN_LINE: usize = 4;
/// Extra samples in each end span, graded toward the rest point (u − a ∝ τ²): there u̇ ∝
/// (u − a)^(1/m) changes fastest and the limited order-k quantity varies most.
pub(crate) const END_SPAN_SAMPLES: usize = 16;
/// Uniform samples per span in the spans next to the end spans (the second and third from
/// each rest end), where the speed is still a small fraction of its peak, so the chain-rule
/// terms of the highest order vary fastest across a span: with 8 samples per span, the dense
/// check found crackle 4–9 % over the limit between them on short G1 moves.
pub(crate) const PER_SPAN_NEAR_END: usize = 32;
/// [`PER_SPAN_NEAR_END`] inside one straight piece (as [`PER_SPAN_LINE`] halves
/// [`PER_SPAN`]): a line's profile-only rows vary less between samples (history: docs/planner.md, design log).
pub(crate) const PER_SPAN_NEAR_END_LINE: usize = 16;
/// Spans at each end (after the end span) sampled at [`PER_SPAN_NEAR_END`].
pub(crate) const NEAR_END_SPANS: usize = 2;
/// Grid per segment for locating curvature maxima.
const CURVATURE_GRID: usize = 24;

/// Precomputed constraint samples of one section.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SampleSet {
    pub(crate) path: Vec<PathSample>,
    /// Per sample, its toolpath segment (at a joint the two one-sided samples differ here).
    seg: Vec<u32>,
    /// Basis derivatives, `nd` rows of 6 per sample.
    basis: Vec<f64>,
    nd: usize,
    span: Vec<u32>,
    /// Samples of span s: `span_start[s] .. span_start[s+1]`.
    span_start: Vec<usize>,
    /// Joint pairs (left sample, right sample) in u order; span of each in `joint_span`.
    pub(crate) joints: Vec<(usize, usize)>,
    joint_start: Vec<usize>,
    /// Per sample, the utilisation at rest where it is above [`REST_FLOOR_MIN`] (empty
    /// when no sample's is): a search trial may use up to it there (see `Checker::within`).
    rest_floor: Vec<f64>,
    /// Per sample, the index of its line form in `line_forms` (`NOT_ON_LINE`: none); empty
    /// when no sample is on a line. A form is the largest line weight per order of the
    /// constraints that have one and the range of its rows in `line_rows`
    /// (`Checker::line_form`).
    line_index: Vec<u32>,
    line_forms: Vec<LineForm>,
    line_rows: Vec<LineRow>,
    /// Per sample, the start of its second-order rows in `phase_rows` (one entry more than
    /// samples); empty unless the search raises knots in closed form
    /// ([`crate::planner::search::exact_raise`]).
    phase_start: Vec<u32>,
    phase_rows: Vec<PhaseRow>,
}

/// `SampleSet::line_index` of a sample that is not on a line.
const NOT_ON_LINE: u32 = u32::MAX;

/// A line sample's weights per order and the range of its rows in `SampleSet::line_rows`.
type LineForm = ([f64; 6], (u32, u32));

/// Rest utilisations below this are not recorded (far below any search cutoff).
const REST_FLOOR_MIN: f64 = 0.99;

impl SampleSet {
    /// Samples of section [a, b] for the knot vector, with `nd` basis rows (g … g^(nd−1)) and
    /// the first `path_derivatives` path derivatives P, P', … (the checker's
    /// `Checker::path_derivatives`; the rest zero, so a sample whose P'' … vanish up to that
    /// order counts as a line sample: exact for limits of those orders), plus the points `extra` (where a dense check found a peak between the others).
    /// `geometry` is [`section_geometry`] of the section (the same for every level).
    pub(crate) fn new(
        toolpath: &Toolpath,
        kv: &KnotVector,
        (nd, path_derivatives): (usize, usize),
        extra: &[f64],
        geometry: &[GeometryPoint],
    ) -> Self {
        let (a, b) = (kv.a(), kv.b());
        let spans = kv.spans();
        // (u, segment, is joint-right); sized for curved spans, the extras, the end spans'
        // grading and the geometry points (joints may add more)
        let mut pts: Vec<(f64, usize, bool)> = Vec::with_capacity(
            spans * PER_SPAN
                + 2 * NEAR_END_SPANS * PER_SPAN_NEAR_END
                + 2 * END_SPAN_SAMPLES
                + extra.len()
                + geometry.len()
                + 1,
        );
        let mut seg = toolpath.locate(a);
        for s in 0..spans {
            let (u0, u1) = kv.span_range(s);
            let near_end = (1..=NEAR_END_SPANS).contains(&s.min(spans - 1 - s));
            seg = toolpath.locate_from(seg, u0);
            let per_span = match (near_end, within_one_line(toolpath, seg, u1)) {
                (true, true) => PER_SPAN_NEAR_END_LINE,
                (true, false) => PER_SPAN_NEAR_END,
                (false, true) => PER_SPAN_LINE,
                (false, false) => PER_SPAN,
            };
            for k in 0..per_span {
                let u = u0 + (u1 - u0) * k as f64 / per_span as f64;
                seg = toolpath.locate_from(seg, u);
                pts.push((u, seg, false));
            }
        }
        pts.push((
            b,
            toolpath.locate(b).min(segment_before(toolpath, b)),
            false,
        ));
        let (_, first_end) = kv.span_range(0);
        let (last_start, _) = kv.span_range(kv.spans() - 1);
        for k in 1..END_SPAN_SAMPLES {
            let tau = k as f64 / END_SPAN_SAMPLES as f64;
            let u = a + (first_end - a) * tau * tau;
            pts.push((u, toolpath.locate(u), false));
            let u = b - (b - last_start) * tau * tau;
            pts.push((u, toolpath.locate(u), false));
        }
        for &u in extra.iter().filter(|&&u| u > a && u < b) {
            pts.push((u, toolpath.locate(u), false));
        }
        let first = toolpath.locate(a);
        let last = segment_before(toolpath, b);
        for seg in first + 1..=last {
            let u = toolpath.segments[seg].u_start;
            pts.push((u, seg - 1, false));
            pts.push((u, seg, true));
        }
        pts.extend(geometry.iter().map(|&(u, seg)| (u, seg, false)));
        // joint-right flags first among equal (u, segment), so dedup keeps the flag
        pts.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(y.2.cmp(&x.2)));
        pts.dedup_by(|x, y| x.0 == y.0 && x.1 == y.1);

        let mut set = SampleSet {
            path: Vec::with_capacity(pts.len()),
            seg: Vec::with_capacity(pts.len()),
            basis: Vec::with_capacity(pts.len() * nd * ORDER),
            nd,
            span: Vec::with_capacity(pts.len()),
            span_start: vec![0; kv.spans() + 1],
            joints: Vec::new(),
            joint_start: vec![0; kv.spans() + 1],
            rest_floor: Vec::new(),
            line_index: Vec::new(),
            line_forms: Vec::new(),
            line_rows: Vec::new(),
            phase_start: Vec::new(),
            phase_rows: Vec::new(),
        };
        let mut joint_spans = Vec::new();
        let mut s = 0;
        for (idx, &(u, seg, right)) in pts.iter().enumerate() {
            s = kv.span_from(s, u);
            set.path
                .push(toolpath.sample_jet_in(seg, u, path_derivatives));
            set.seg.push(seg as u32);
            let ders = kv.basis_ders(s, u, nd);
            for row in ders.iter().take(nd) {
                set.basis.extend_from_slice(row);
            }
            set.span.push(s as u32);
            set.span_start[s + 1] += 1;
            if right && idx > 0 {
                set.joints.push((idx - 1, idx));
                joint_spans.push(s);
            }
        }
        for s in 0..kv.spans() {
            set.span_start[s + 1] += set.span_start[s];
        }
        for &s in &joint_spans {
            set.joint_start[s + 1] += 1;
        }
        for s in 0..kv.spans() {
            set.joint_start[s + 1] += set.joint_start[s];
        }
        set
    }

    pub(crate) fn len(&self) -> usize {
        self.path.len()
    }

    /// Records each sample's rest utilisation, line form and second-order rows (where
    /// `forms` has them) as [`Self::set_rest_utilisation`], [`Self::set_line_forms`] and
    /// [`Self::set_phase_rows`] do.
    pub(crate) fn set_forms(&mut self, forms: &SampleForms) {
        self.set_rest_utilisation(forms.rest);
        self.set_line_forms(forms.line);
        if let Some(rows) = forms.phase {
            self.set_phase_rows(rows);
        }
    }

    /// Records each sample's utilisation at rest (`rest(path)`), kept only when some sample's
    /// is above [`REST_FLOOR_MIN`].
    pub(crate) fn set_rest_utilisation(&mut self, rest: impl Fn(&PathSample) -> f64) {
        let floor: Vec<f64> = self.path.iter().map(rest).collect();
        self.rest_floor = if floor.iter().any(|&u| u > REST_FLOOR_MIN) {
            floor
        } else {
            Vec::new()
        };
    }

    /// Records each sample's line form (see the field; `form` appends its rows and returns
    /// its weights); none when no sample has one.
    pub(crate) fn set_line_forms(
        &mut self,
        form: impl Fn(&PathSample, &mut Vec<LineRow>) -> Option<[f64; 6]>,
    ) {
        let (mut rows, mut forms) = (Vec::new(), Vec::new());
        let index: Vec<u32> = self
            .path
            .iter()
            .map(|p| push_line_form(p, &form, (&mut forms, &mut rows)))
            .collect();
        if !forms.is_empty() {
            self.line_index = index;
            self.line_forms = forms;
            self.line_rows = rows;
        }
    }

    /// Records each sample's second-order rows (`rows` appends them), the rows with β = 0
    /// (speed caps) merged into one with the largest α: |α·u̇²| is largest where α is.
    pub(crate) fn set_phase_rows(&mut self, rows: impl Fn(&PathSample, &mut Vec<PhaseRow>)) {
        // about one speed cap and two axis rows per sample (a planar path)
        let (mut start, mut all) = (
            Vec::with_capacity(self.len() + 1),
            Vec::with_capacity(3 * self.len()),
        );
        let mut scratch = Vec::new();
        for p in &self.path {
            start.push(all.len() as u32);
            push_phase_rows(p, &rows, (&mut all, &mut scratch));
        }
        start.push(all.len() as u32);
        self.phase_start = start;
        self.phase_rows = all;
    }

    /// The second-order rows of sample i (empty when not recorded).
    pub(crate) fn phase_rows(&self, i: usize) -> &[PhaseRow] {
        match (self.phase_start.get(i), self.phase_start.get(i + 1)) {
            (Some(&a), Some(&b)) => &self.phase_rows[a as usize..b as usize],
            _ => &[],
        }
    }

    /// Whether second-order rows are recorded.
    pub(crate) fn has_phase_rows(&self) -> bool {
        !self.phase_start.is_empty()
    }

    /// The span of sample i.
    pub(crate) fn span(&self, i: usize) -> usize {
        self.span[i] as usize
    }

    /// (Nⱼ, Nⱼ') at sample i of the j-th basis function nonzero on its span (j < 6; needs
    /// two basis rows).
    pub(crate) fn basis_value_slope(&self, i: usize, j: usize) -> (f64, f64) {
        let base = i * self.nd * ORDER;
        (self.basis[base + j], self.basis[base + ORDER + j])
    }

    /// (Nⱼ, Nⱼ') at the samples of span s, in sample order: the j-th of the six controls acting
    /// on the span (every sample of `range(s, s)` lies in span s).
    #[inline]
    pub(crate) fn span_column(&self, s: usize, j: usize) -> impl Iterator<Item = (f64, f64)> + '_ {
        let samples = self.range(s, s);
        let width = self.nd * ORDER;
        self.basis[samples.start * width..samples.end * width]
            .chunks_exact(width)
            .map(move |row| (row[j], row[ORDER + j]))
    }

    /// The line weights per order and rows of sample i, when it is on a line.
    pub(crate) fn line_form(&self, i: usize) -> Option<(&[f64; 6], &[LineRow])> {
        let k = *self.line_index.get(i)?;
        let (w, (from, to)) = self.line_forms.get(k as usize)?;
        Some((w, &self.line_rows[*from as usize..*to as usize]))
    }

    /// The utilisation at rest of sample i (0 when not recorded).
    pub(crate) fn rest_floor(&self, i: usize) -> f64 {
        self.rest_floor.get(i).copied().unwrap_or(0.0)
    }

    /// Sample indices of spans lo..=hi.
    pub(crate) fn range(&self, lo: usize, hi: usize) -> std::ops::Range<usize> {
        self.span_start[lo]..self.span_start[hi + 1]
    }

    /// Joint indices of spans lo..=hi.
    pub(crate) fn joint_range(&self, lo: usize, hi: usize) -> std::ops::Range<usize> {
        self.joint_start[lo]..self.joint_start[hi + 1]
    }

    /// `[g, g', …]` (first `nd` entries) at sample i for control points c.
    pub(crate) fn g_ders(&self, i: usize, c: &[f64]) -> [f64; ORDER] {
        let s = self.span[i] as usize;
        let cs = &c[s..s + ORDER];
        let base = i * self.nd * ORDER;
        let mut out = [0.0; ORDER];
        for (k, o) in out.iter_mut().enumerate().take(self.nd) {
            let row = &self.basis[base + k * ORDER..base + (k + 1) * ORDER];
            *o = row.iter().zip(cs).map(|(n, c)| n * c).sum();
        }
        out
    }
}

/// Appends the line form of sample `p` (`form` appends its rows) to `forms` and `rows`;
/// returns its index there, or [`NOT_ON_LINE`].
fn push_line_form(
    p: &PathSample,
    form: &impl Fn(&PathSample, &mut Vec<LineRow>) -> Option<[f64; 6]>,
    (forms, rows): (&mut Vec<LineForm>, &mut Vec<LineRow>),
) -> u32 {
    let from = rows.len() as u32;
    match form(p, rows) {
        Some(w) => {
            forms.push((w, (from, rows.len() as u32)));
            forms.len() as u32 - 1
        }
        None => NOT_ON_LINE,
    }
}

/// Appends the second-order rows of sample `p` to `all`: the speed caps (β = 0) merged into
/// one row with the largest |α|, first, then the others.
fn push_phase_rows(
    p: &PathSample,
    rows: &impl Fn(&PathSample, &mut Vec<PhaseRow>),
    (all, scratch): (&mut Vec<PhaseRow>, &mut Vec<PhaseRow>),
) {
    scratch.clear();
    rows(p, scratch);
    let cap = scratch
        .iter()
        .filter(|r| r[1] == 0.0)
        .fold(0.0f64, |a, r| a.max(r[0].abs()));
    all.push([cap, 0.0]);
    all.extend(scratch.iter().filter(|r| r[1] != 0.0));
}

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

/// A geometry sample point: (u, segment).
pub(crate) type GeometryPoint = (f64, usize);

/// The axis-velocity extrema and curvature maxima (u, segment) strictly inside section
/// [a, b]: properties of the path alone, found once per section (every level's samples
/// include them).
pub(crate) fn section_geometry(toolpath: &Toolpath, (a, b): (f64, f64)) -> Vec<GeometryPoint> {
    let first = toolpath.locate(a);
    let last = segment_before(toolpath, b);
    let mut out = Vec::new();
    for seg in first..=last {
        let sg = &toolpath.segments[seg];
        for s in geometry_points(&sg.curve) {
            let u = sg.u_start + s;
            if u > a && u < b {
                out.push((u, seg));
            }
        }
    }
    out
}

/// Does the span from inside segment `seg` to `u1` lie within that one segment, a straight
/// one? (A span reaching the next segment's start is not: a corner or a blend may begin
/// there.)
fn within_one_line(toolpath: &Toolpath, seg: usize, u1: f64) -> bool {
    toolpath.segments[seg].curve.is_line() && toolpath.locate_from(seg, u1) == seg
}

/// The segment that ends at or contains b from the left (for the one-sided end sample).
pub(crate) fn segment_before(toolpath: &Toolpath, b: f64) -> usize {
    let i = toolpath.locate(b);
    if i > 0 && toolpath.segments[i].u_start >= b {
        i - 1
    } else {
        i
    }
}

/// Local parameters of axis-velocity extrema (P''ᵢ = 0) and curvature maxima on one piece.
fn geometry_points(c: &crate::path::Curve) -> Vec<f64> {
    let mut out = c.axis_acceleration_zeros();
    let kappa = |s: f64| {
        let d = c.derivatives(s);
        let n = d[1].norm();
        if n > 0.0 {
            d[1].cross(&d[2]).norm() / (n * n * n)
        } else {
            0.0
        }
    };
    let h = c.len / CURVATURE_GRID as f64;
    let k: Vec<f64> = (0..=CURVATURE_GRID).map(|i| kappa(i as f64 * h)).collect();
    for i in 1..CURVATURE_GRID {
        if k[i] > k[i - 1] && k[i] >= k[i + 1] {
            // vertex of the parabola through the three grid values
            let den = k[i - 1] - 2.0 * k[i] + k[i + 1];
            let off = if den < 0.0 {
                0.5 * (k[i - 1] - k[i + 1]) / den
            } else {
                0.0
            };
            out.push((i as f64 + off.clamp(-0.5, 0.5)) * h);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::test_support::VaFixture;

    /// Spans inside the fixture's straight piece carry `PER_SPAN_LINE` samples, spans on its
    /// curve or across the joint at least `PER_SPAN`; next to the end spans
    /// `PER_SPAN_NEAR_END_LINE` on the line, at least `PER_SPAN_NEAR_END` on the curve.
    #[test]
    fn spans_on_a_line_carry_fewer_samples() {
        let in_span =
            |set: &SampleSet, s: usize| (0..set.len()).filter(|&i| set.span(i) == s).count();
        let fx = VaFixture::new();
        let kv = fx.knots(40);
        let (a, b) = (kv.a(), kv.b());
        let geometry = section_geometry(&fx.tp, (a, b));
        let set = SampleSet::new(&fx.tp, &kv, (2, 3), &[], &geometry);
        let joint = fx.tp.segments[1].u_start;
        let inner = NEAR_END_SPANS + 1..kv.spans() - NEAR_END_SPANS - 1;
        let (mut on_line, mut on_curve) = (0, 0);
        for s in inner {
            let count = in_span(&set, s);
            let (u0, u1) = kv.span_range(s);
            if u1 < joint {
                assert_eq!(count, PER_SPAN_LINE, "span {s} [{u0}, {u1}] on the line");
                on_line += 1;
            } else {
                assert!(count >= PER_SPAN, "span {s} [{u0}, {u1}]: {count} samples");
                on_curve += 1;
            }
        }
        assert!(
            on_line >= 5 && on_curve >= 5,
            "{on_line} line, {on_curve} curve spans"
        );
        // The other order, a curve into a line: the spans after the joint are on the line.
        let meta = crate::path::SegmentMeta {
            line: 1,
            kind: crate::path::MotionKind::Linear,
            feed_cap: 2500.0,
            blend: crate::path::BlendMode::ExactPath,
        };
        let v = |x: f64, y: f64| nalgebra::Vector3::new(x, y, 0.0);
        let mut builder =
            crate::path::ToolpathBuilder::new(crate::units::LengthUnit::Um, v(0.0, 0.0));
        builder.push_bezier(
            [v(0.0, 0.0), v(10.0, 0.0), v(20.0, 10.0), v(30.0, 10.0)],
            meta,
        );
        builder.push_line(v(30.0, 10.0), v(60.0, 10.0), meta);
        let tp = builder.finish(1);
        let (a2, b2) = tp.sections()[0];
        let kv2 = KnotVector::uniform(a2, b2, 40);
        let set2 = SampleSet::new(&tp, &kv2, (2, 3), &[], &section_geometry(&tp, (a2, b2)));
        let joint2 = tp.segments[1].u_start;
        let after: Vec<usize> = (NEAR_END_SPANS + 1..kv2.spans() - NEAR_END_SPANS - 1)
            .filter(|&s| kv2.span_range(s).0 > joint2)
            .collect();
        assert!(after.len() >= 5);
        for s in after {
            assert_eq!(in_span(&set2, s), PER_SPAN_LINE, "span {s} after the joint");
        }
        // Next to the end spans: the start is on the line, the end on the curve.
        let spans = kv.spans();
        for d in 1..=NEAR_END_SPANS {
            assert!(kv.span_range(d).1 < joint);
            assert_eq!(in_span(&set, d), PER_SPAN_NEAR_END_LINE, "span {d}");
            assert!(
                in_span(&set, spans - 1 - d) >= PER_SPAN_NEAR_END,
                "span {}",
                spans - 1 - d
            );
        }
    }
}
