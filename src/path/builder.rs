//! Assembles a [`Toolpath`] from pieces in program order, placing rest points.

use super::blend::{self, MAX_BLEND_TURN_RAD};
use super::curve::Curve;
use super::exact_arc::ArcShape;
use super::outputs::{OutputChange, OutputEvent};
use super::smooth;
use super::toolpath::{
    BlendMode, BlockDeviation, MotionKind, RestKind, RestPoint, SAME_POINT_U, Segment, SegmentMeta,
    Toolpath,
};
use crate::units::LengthUnit;
use nalgebra::Vector3;

/// Tangent directions that differ by more than this are a corner (the motion must stop there:
/// a kink at speed needs an infinite acceleration).
pub const CORNER_ANGLE_RAD: f64 = 1e-6;

/// Builds a [`Toolpath`] piece by piece: smooth joints speed-matched, corners and rests recorded.
pub struct ToolpathBuilder {
    unit: LengthUnit,
    origin: Vector3<f64>,
    segments: Vec<Segment>,
    rest_points: Vec<RestPoint>,
    /// For each rest point, the index of the segment it precedes (so that u can be recomputed).
    rest_before_segment: Vec<usize>,
    /// Indices of the segments that start a smooth run (after a corner or at the start).
    run_starts: Vec<usize>,
    corner_angle_rad: f64,
    /// Tolerance for G64 without P (and for programs with no path-control mode); `None`:
    /// no blending at all (`--exact`).
    blend_default: Option<f64>,
    /// Which joints a blended build leaves alone or blends tighter (the variants the
    /// pipeline plans to choose corners by time, [`super::choose`]).
    variant: CornerVariant,
    deviations: Vec<BlockDeviation>,
    /// Output events with the segment they precede; `true`: at the middle of the blend piece
    /// before that segment (a switch programmed at a blended corner).
    outputs: Vec<(OutputEvent, usize, bool)>,
}

/// A variant of the blended toolpath: the same program with some corners stopped or blended
/// tighter. The pipeline plans several and keeps, section by section, the fastest
/// ([`super::choose`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CornerVariant {
    /// Every P and Q tolerance (and the default) is multiplied by this (0 < s ≤ 1).
    pub tolerance_scale: f64,
    /// Joints between a rapid (G0) and a feed move are never blended or smoothed: they stop.
    pub stop_rapid_joints: bool,
}

impl Default for CornerVariant {
    fn default() -> Self {
        CornerVariant {
            tolerance_scale: 1.0,
            stop_rapid_joints: false,
        }
    }
}

impl ToolpathBuilder {
    /// An empty path in `unit` starting at `origin`.
    pub fn new(unit: LengthUnit, origin: Vector3<f64>) -> Self {
        ToolpathBuilder {
            unit,
            origin,
            segments: Vec::new(),
            rest_points: Vec::new(),
            rest_before_segment: Vec::new(),
            run_starts: Vec::new(),
            corner_angle_rad: CORNER_ANGLE_RAD,
            blend_default: None,
            variant: CornerVariant::default(),
            deviations: Vec::new(),
            outputs: Vec::new(),
        }
    }

    /// Blends joints of G64 pieces (`path::blend`) on [`finish`](Self::finish), with
    /// `default_tolerance` where G64 gave no P. Without this call nothing is blended.
    pub fn with_blending(mut self, default_tolerance: f64) -> Self {
        self.blend_default = Some(default_tolerance);
        self
    }

    /// Builds `variant` of the blended path (no effect without [`with_blending`](Self::with_blending)).
    pub(crate) fn set_variant(&mut self, variant: CornerVariant) {
        self.variant = variant;
    }

    /// Current parameter value (end of the last piece).
    pub(crate) fn u(&self) -> f64 {
        self.segments.last().map_or(0.0, Segment::u_end)
    }

    /// Appends a piece; a zero-length piece is dropped. A tangent discontinuity with the previous
    /// piece becomes a `Corner` rest point. At a smooth joint the piece's parameter length is
    /// chosen so that the parametric speed |P'| is continuous: with u̇ continuous, the axis
    /// velocity P'u̇ then has no jump, and pieces of a C2 spline come out C2 in u again (their
    /// knot-interval ratios are recovered), leaving only the P''' jumps of a cubic chain.
    /// [`finish`](Self::finish) then scales each smooth run as a whole so that its parameter
    /// length equals its arc length.
    pub fn push<C: Into<Curve>>(&mut self, piece: Option<C>, meta: SegmentMeta) {
        let Some(mut piece) = piece.map(Into::into) else {
            return;
        };
        let mut matched = false;
        if let Some(prev) = self.segments.last() {
            let t0 = prev.curve.tangent(prev.curve.len);
            let t1 = piece.tangent(0.0);
            let angle = t0.dot(&t1).clamp(-1.0, 1.0).acos();
            if angle > self.corner_angle_rad {
                self.rest(
                    RestKind::Corner {
                        angle_deg: angle.to_degrees(),
                    },
                    meta.line,
                );
            } else if let Some(c) = speed_matched(piece, prev.curve.speed(prev.curve.len)) {
                piece = c;
                matched = true;
            }
        }
        if !matched {
            self.run_starts.push(self.segments.len());
        }
        let u_start = self.u();
        self.segments.push(Segment {
            u_start,
            curve: piece,
            meta,
        });
    }

    /// Appends the straight line p0 → p1 (a zero-length line adds nothing).
    pub fn push_line(&mut self, p0: Vector3<f64>, p1: Vector3<f64>, meta: SegmentMeta) {
        debug_assert_finite(&[p0, p1], meta.line);
        self.push(Curve::line(p0, p1), meta);
    }

    /// Appends the cubic Bézier with these control points, arc-length parametrised (a degenerate one adds nothing).
    pub fn push_bezier(&mut self, control: [Vector3<f64>; 4], meta: SegmentMeta) {
        debug_assert_finite(&control, meta.line);
        self.push(Curve::bezier(control), meta);
    }

    /// Appends the pieces of an interpolating spline as [`MotionKind::Spline`] pieces: piece i
    /// is `piece(i)` and carries source line `lines[i]` (the line of its start point; the last
    /// line past the end) and the tangential speed cap.
    pub(crate) fn push_spline<C: Into<Curve>>(
        &mut self,
        pieces: usize,
        lines: &[usize],
        feed_cap: f64,
        piece: impl Fn(usize) -> Option<C>,
    ) {
        for i in 0..pieces {
            let meta = SegmentMeta {
                line: lines.get(i).or(lines.last()).copied().unwrap_or(1),
                kind: MotionKind::Spline,
                feed_cap,
                blend: BlendMode::ExactPath,
            };
            self.push(piece(i), meta);
        }
    }

    /// An exact arc (one piece however many turns it sweeps).
    pub fn push_arc(&mut self, shape: ArcShape, meta: SegmentMeta) {
        debug_assert!(
            shape.length().is_finite(),
            "line {}: an arc of non-finite length",
            meta.line
        );
        self.push(Curve::arc(shape), meta);
    }

    /// A rest point at the current end of the path.
    pub fn rest(&mut self, kind: RestKind, line: usize) {
        let u = self.u();
        self.rest_points.push(RestPoint { u, kind, line });
        self.rest_before_segment.push(self.segments.len());
    }

    /// An output event at the current end of the path (no rest: the motion passes it; a
    /// corner blended there later carries it at the blend's middle, the point nearest the
    /// programmed corner).
    pub fn output(&mut self, change: OutputChange, line: usize) {
        let u = self.u();
        let event = OutputEvent { u, line, change };
        self.outputs.push((event, self.segments.len(), false));
    }

    /// Closes the path: `Start` at 0 and `End` at the length are added.
    pub fn finish(mut self, last_line: usize) -> Toolpath {
        if let Some(default) = self.blend_default {
            let scale = self.variant.tolerance_scale;
            self.smooth_runs(default, scale);
            self.rematch_speeds();
            self.blend_joints(default, scale);
        }
        self.normalise_runs();
        let end = self.u();
        self.rest_points.insert(
            0,
            RestPoint {
                u: 0.0,
                kind: RestKind::Start,
                line: self.segments.first().map_or(1, |s| s.meta.line),
            },
        );
        self.rest_points.push(RestPoint {
            u: end,
            kind: RestKind::End,
            line: last_line,
        });
        // Stable: rest points and events pushed in program order are already sorted by u.
        self.rest_points.sort_by(|a, b| a.u.total_cmp(&b.u));
        self.outputs.sort_by(|a, b| a.0.u.total_cmp(&b.0.u));
        Toolpath {
            unit: self.unit,
            segments: self.segments,
            rest_points: self.rest_points,
            origin: self.origin,
            deviations: self.deviations,
            outputs: self.outputs.into_iter().map(|o| o.0).collect(),
        }
    }
}

impl ToolpathBuilder {
    /// Per joint k (before segment k, 0 ..= n): true when only corner rests (or none) sit
    /// there. One pass over the rest points (asking per joint was quadratic: 50,000 G83 pecks
    /// took 10 s).
    /// A variant's stopped joints (rapid ↔ feed) count as non-corner rests here.
    fn only_corner_joints(&self) -> Vec<bool> {
        let mut only = vec![true; self.segments.len() + 1];
        for (&k, r) in self.rest_before_segment.iter().zip(&self.rest_points) {
            if !matches!(r.kind, RestKind::Corner { .. }) {
                only[k] = false;
            }
        }
        if self.variant.stop_rapid_joints {
            for (k, pair) in self.segments.windows(2).enumerate() {
                let rapid = |s: &Segment| s.meta.kind == MotionKind::Rapid;
                if rapid(&pair[0]) != rapid(&pair[1]) {
                    only[k + 1] = false;
                }
            }
        }
        only
    }

    /// G64 Q: runs of G1 moves sampling a smooth shape become C4 quintic pieces
    /// ([`super::smooth`]); the corners inside a run stop being rests.
    fn smooth_runs(&mut self, default: f64, scale: f64) {
        let only_corners = self.only_corner_joints();
        let runs = smooth::candidate_runs(&self.segments, default, |k| only_corners[k]);
        let mut interior = vec![false; self.segments.len() + 1];
        // Each run's pieces are put in place before the next run is smoothed (the runs are
        // disjoint and each reads only its own moves), so one run's pieces are held at a time,
        // not the program's.
        let mut done = Vec::new();
        for (start, end, q) in runs {
            smooth::smooth_run(&self.segments, start, end, q * scale, &mut done);
            for run in done.drain(..) {
                for (j, piece) in run.pieces.iter().enumerate() {
                    self.segments[run.first + j].curve = *piece;
                    if j > 0 {
                        interior[run.first + j] = true;
                    }
                }
                self.deviations.push(BlockDeviation {
                    line: self.segments[run.first].meta.line,
                    deviation: run.deviation,
                });
            }
        }
        let keep: Vec<bool> = self
            .rest_before_segment
            .iter()
            .zip(&self.rest_points)
            .map(|(&k, r)| !(interior[k] && matches!(r.kind, RestKind::Corner { .. })))
            .collect();
        let mut it = keep.iter();
        self.rest_points.retain(|_| *it.next().unwrap());
        let mut it = keep.iter();
        self.rest_before_segment.retain(|_| *it.next().unwrap());
        self.run_starts.retain(|&k| !interior[k]);
    }

    /// Restores |P'| continuity at every joint that is not a corner after pieces were
    /// replaced: each such piece is rescaled to start at the speed the previous one ends with
    /// (a factor of exactly 1 where it already does, so C4 chains stay C4).
    fn rematch_speeds(&mut self) {
        for k in 1..self.segments.len() {
            let (prev, cur) = (self.segments[k - 1].curve, self.segments[k].curve);
            if blend::turn(&self.segments[k - 1], &self.segments[k]) > self.corner_angle_rad {
                continue;
            }
            if let Some(c) = speed_matched(cur, prev.speed(prev.len)) {
                self.segments[k].curve = c;
            }
        }
    }

    /// The tolerance that applies at the joint before segment k, if it may be blended.
    fn joint_tolerance(&self, k: usize, default: f64, only_corners: &[bool]) -> Option<f64> {
        let (a, b) = (&self.segments[k - 1], &self.segments[k]);
        let BlendMode::Blend { p_tolerance, .. } = a.meta.blend else {
            return None;
        };
        let tol = p_tolerance.unwrap_or(default);
        (tol > 0.0
            && only_corners[k]
            && blend::turn(a, b) < MAX_BLEND_TURN_RAD
            && blend::needs_blend(a, b))
        .then_some(tol)
    }

    /// Replaces every blendable joint by a blend piece; corners there stop being rests and the
    /// two runs they separated become one.
    fn blend_joints(&mut self, default: f64, scale: f64) {
        let n = self.segments.len();
        let only_corners = self.only_corner_joints();
        // Boxed: a blend is ~300 bytes and most joints of a smoothed program have none.
        let mut blends: Vec<Option<Box<blend::Blend>>> = vec![None; n + 1];
        for (k, slot) in blends.iter_mut().enumerate().take(n).skip(1) {
            let Some(tol) = self.joint_tolerance(k, default, &only_corners) else {
                continue;
            };
            let (a, b) = (&self.segments[k - 1].curve, &self.segments[k].curve);
            *slot = blend::plan_blend(a, b, 0.5 * a.len, 0.5 * b.len, tol * scale).map(Box::new);
        }
        if blends.iter().all(Option::is_none) {
            return;
        }
        let mut run_start = vec![false; n];
        for &i in self.run_starts.iter().filter(|&&i| i < n) {
            run_start[i] = true;
        }
        let mut segments = Vec::with_capacity(n * 2);
        let mut new_index = Vec::with_capacity(n + 1);
        let mut run_starts = Vec::new();
        for (i, seg) in self.segments.iter().enumerate() {
            if let Some(bl) = &blends[i] {
                let prev = &self.segments[i - 1];
                let meta = SegmentMeta {
                    feed_cap: prev.meta.feed_cap.min(seg.meta.feed_cap),
                    ..prev.meta
                };
                segments.push(Segment {
                    u_start: 0.0,
                    curve: bl.curve,
                    meta,
                });
                self.deviations.push(BlockDeviation {
                    line: prev.meta.line,
                    deviation: bl.deviation,
                });
            } else if run_start[i] {
                run_starts.push(segments.len());
            }
            new_index.push(segments.len());
            let s0 = blends[i].as_ref().map_or(0.0, |b| b.cut_out);
            let s1 = seg.curve.len - blends[i + 1].as_ref().map_or(0.0, |b| b.cut_in);
            if s1 - s0 <= SAME_POINT_U * seg.curve.len.max(1.0) {
                // Two blends took half each: nothing of the piece is left.
                continue;
            }
            let curve = if s0 > 0.0 || s1 < seg.curve.len {
                seg.curve.sub(s0, s1)
            } else {
                seg.curve
            };
            segments.push(Segment { curve, ..*seg });
        }
        new_index.push(segments.len());
        let mut rests = Vec::with_capacity(self.rest_points.len());
        let mut before = Vec::with_capacity(self.rest_points.len());
        for (r, &k) in self.rest_points.iter().zip(&self.rest_before_segment) {
            let blended = blends.get(k).is_some_and(Option::is_some);
            if blended && matches!(r.kind, RestKind::Corner { .. }) {
                continue;
            }
            rests.push(*r);
            before.push(new_index[k]);
        }
        for (_, k, mid) in &mut self.outputs {
            *mid = blends.get(*k).is_some_and(Option::is_some);
            *k = new_index[*k] - usize::from(*mid);
        }
        self.segments = segments;
        self.rest_points = rests;
        self.rest_before_segment = before;
        self.run_starts = run_starts;
    }
}

impl ToolpathBuilder {
    /// Scales every smooth run by one factor so that its parameter length is its arc length: a
    /// common factor keeps |P'| continuous inside the run, and u stays close to arc length even
    /// where speed matching alone would drift (centripetal splines, uneven point spacing).
    /// Segment starts and rest points are then laid out again.
    fn normalise_runs(&mut self) {
        let mut bounds = self.run_starts.clone();
        bounds.push(self.segments.len());
        for run in bounds.windows(2) {
            let pieces = &mut self.segments[run[0]..run[1]];
            let param: f64 = pieces.iter().map(|s| s.curve.len).sum();
            let arc: f64 = pieces.iter().map(|s| s.curve.arc_length()).sum();
            let factor = arc / param;
            if factor.is_finite() && factor > 0.0 {
                for s in pieces {
                    s.curve = s.curve.rescaled(s.curve.len * factor);
                }
            }
        }
        let mut u = 0.0;
        for s in &mut self.segments {
            s.u_start = u;
            u += s.curve.len;
        }
        for (r, &k) in self.rest_points.iter_mut().zip(&self.rest_before_segment) {
            r.u = self.segments.get(k).map_or(u, |s| s.u_start);
        }
        for (event, k, mid) in &mut self.outputs {
            event.u = match self.segments.get(*k) {
                Some(s) if *mid => s.u_start + 0.5 * s.curve.len,
                Some(s) => s.u_start,
                None => u,
            };
        }
    }
}

/// `piece` reparametrised so that its start speed equals `incoming_speed` (`None` where either
/// speed vanishes: a cusp, where no scaling can match).
/// The pieces' constructors return `None` for a non-finite piece as for a zero-length one, so
/// one reaching the builder would vanish, and with it every later piece that starts from its
/// end: a non-finite point is the caller's error to report, before it gets here.
fn debug_assert_finite(points: &[Vector3<f64>], line: usize) {
    debug_assert!(
        points.iter().all(|p| p.iter().all(|c| c.is_finite())),
        "line {line}: a non-finite point reached the toolpath builder: {points:?}"
    );
}

fn speed_matched(piece: Curve, incoming_speed: f64) -> Option<Curve> {
    let start_speed = piece.speed(0.0);
    (incoming_speed > 0.0 && start_speed > 0.0)
        .then(|| piece.rescaled(piece.len * start_speed / incoming_speed))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::{BlendMode, MotionKind};
    use approx::assert_relative_eq;

    fn meta(line: usize) -> SegmentMeta {
        SegmentMeta {
            line,
            kind: MotionKind::Linear,
            feed_cap: 100.0,
            blend: BlendMode::ExactPath,
        }
    }

    #[test]
    fn square_corners_become_rest_points() {
        let p = |x, y| Vector3::new(x, y, 0.0);
        let mut b = ToolpathBuilder::new(LengthUnit::Um, p(0.0, 0.0));
        b.push_line(p(0.0, 0.0), p(10.0, 0.0), meta(1));
        b.push_line(p(10.0, 0.0), p(10.0, 10.0), meta(2));
        b.push_line(p(10.0, 10.0), p(20.0, 10.0), meta(3));
        b.push_line(p(20.0, 10.0), p(30.0, 10.0), meta(4));
        let tp = b.finish(4);
        let us: Vec<f64> = tp.rest_points.iter().map(|r| r.u).collect();
        assert_eq!(us, vec![0.0, 10.0, 20.0, 40.0]);
        assert_eq!(tp.sections(), vec![(0.0, 10.0), (10.0, 20.0), (20.0, 40.0)]);
        assert_relative_eq!(tp.length(), 40.0);
        assert_eq!(tp.locate(10.0), 1);
        assert_eq!(tp.locate(40.0), 3);
        assert_relative_eq!(tp.position(25.0), p(15.0, 10.0), epsilon = 1e-12);
        let starts: Vec<f64> = tp.segments.iter().map(|s| s.u_start).collect();
        assert_eq!(starts, vec![0.0, 10.0, 20.0, 30.0]);
    }

    /// A line to (10, 0), then a tangent Bézier to (20, 10) whose arc-length speed at its
    /// start is not 1.
    fn line_then_tangent_bezier() -> ToolpathBuilder {
        let p = |x, y| Vector3::new(x, y, 0.0);
        let mut b = ToolpathBuilder::new(LengthUnit::Um, p(0.0, 0.0));
        b.push_line(p(0.0, 0.0), p(10.0, 0.0), meta(1));
        b.push_bezier(
            [p(10.0, 0.0), p(14.0, 0.0), p(20.0, 6.0), p(20.0, 10.0)],
            meta(2),
        );
        b
    }

    #[test]
    fn smooth_joints_have_continuous_parametric_speed() {
        let p = |x, y| Vector3::new(x, y, 0.0);
        let b = line_then_tangent_bezier();
        let tp = b.finish(2);
        assert_eq!(tp.rest_points.len(), 2, "a tangent joint is no corner");
        let before = tp.sample_in(0, 10.0).d[1];
        let after = tp.sample_in(1, 10.0).d[1];
        assert_relative_eq!(before, after, epsilon = 1e-12);
        assert_relative_eq!(tp.position(tp.length()), p(20.0, 10.0), epsilon = 1e-12);
    }

    #[test]
    fn each_smooth_run_has_its_arc_length_as_parameter_length() {
        let p = |x, y| Vector3::new(x, y, 0.0);
        // Run 1: a line and a tangent Bézier; then a corner; run 2: one line.
        let mut b = line_then_tangent_bezier();
        b.rest(RestKind::Dwell { seconds: 1.0 }, 3);
        b.push_line(p(20.0, 10.0), p(0.0, 10.0), meta(4));
        let tp = b.finish(4);
        let run1: f64 = tp.segments[..2].iter().map(|s| s.curve.arc_length()).sum();
        assert_relative_eq!(tp.segments[2].u_start, run1, max_relative = 1e-12);
        assert_relative_eq!(tp.length(), tp.arc_length(), max_relative = 1e-12);
        // The dwell and the corner after it sit at the end of run 1, laid out again.
        let dwell = tp.rest_points.iter().find(|r| r.line == 3).unwrap();
        assert_relative_eq!(dwell.u, run1, max_relative = 1e-12);
        let before = tp.sample_in(0, tp.segments[1].u_start).d[1];
        let after = tp.sample_in(1, tp.segments[1].u_start).d[1];
        assert_relative_eq!(before, after, epsilon = 1e-12);
    }

    #[test]
    fn zero_length_moves_are_dropped() {
        let p = Vector3::new(1.0, 2.0, 3.0);
        let mut b = ToolpathBuilder::new(LengthUnit::Um, p);
        b.push_line(p, p, meta(1));
        let tp = b.finish(1);
        assert!(tp.segments.is_empty());
        assert_eq!(tp.length(), 0.0);
        assert!(tp.sections().is_empty());
        assert_eq!(tp.position(0.0), p);
    }
}
