//! Corners chosen by time: of several variants of one program's toolpath (blended at P, with
//! its G0 ↔ feed joints stopped, exact), the fastest combination, section by section.
//!
//! Every variant's rest points are rest points of the exact path (blending and smoothing only
//! remove corner rests), and at a rest every variant sits on the same programmed point. So each
//! section of a variant covers a run of the exact path's sections: cut i of a variant ↦ cut
//! m(i) of the exact path ([`cut_map`]). The fastest toolpath is then a shortest path over the
//! exact path's cuts 0 … N, an edge m(i) → m(i+1) of cost tᵢ (the variant's planned section
//! time) for every section of every variant ([`fastest_cover`]; edges only go forward, so one
//! pass in cut order finds it). The chosen sections are copied, u shifted, into one toolpath
//! ([`stitch`]). An exact stop is inside every tolerance and the exact path is one of the
//! variants, so the combination is never slower than stopping at every corner (as planned).
//!
//! Ties go to the earlier variant (the caller lists the blended path first): the choice is
//! deterministic.

use super::outputs::OutputEvent;
use super::toolpath::{BlockDeviation, RestPoint, SAME_POINT_U, Segment, Toolpath};
use nalgebra::Vector3;

/// Two cuts are the same programmed point when closer than this, relative to the path's size
/// (rounding of blends' and smoothed runs' end points, ~1e-15 relative).
const SAME_POINT_REL: f64 = 1e-9;

/// One cut (a group of rest points at one u) of a toolpath.
struct Cut {
    u: f64,
    position: Vector3<f64>,
    lines: Vec<usize>,
}

/// The cuts of `toolpath`: its distinct rest parameters (as in [`Toolpath::sections`]).
fn cuts(toolpath: &Toolpath) -> Vec<Cut> {
    let mut out: Vec<Cut> = Vec::new();
    for r in &toolpath.rest_points {
        match out.last_mut() {
            Some(c) if (r.u - c.u).abs() <= SAME_POINT_U => c.lines.push(r.line),
            _ => out.push(Cut {
                u: r.u,
                position: toolpath.position(r.u),
                lines: vec![r.line],
            }),
        }
    }
    out
}

/// For every cut of `variant`, the index of the same cut (same point, a common source line,
/// in order) of `exact`; `None` when some cut has no match (the variant is not of this program).
pub(crate) fn cut_map(variant: &Toolpath, exact: &Toolpath) -> Option<Vec<usize>> {
    let (v, e) = (cuts(variant), cuts(exact));
    let (lo, hi) = exact.bounding_box();
    let eps = SAME_POINT_REL * (1.0 + (hi - lo).norm());
    let mut map = Vec::with_capacity(v.len());
    let mut next = 0;
    for c in &v {
        let j = (next..e.len()).find(|&j| {
            (e[j].position - c.position).norm() <= eps
                && e[j].lines.iter().any(|l| c.lines.contains(l))
        })?;
        map.push(j);
        next = j + 1;
    }
    (map.first() == Some(&0) && map.last() == Some(&(e.len().max(1) - 1))).then_some(map)
}

/// One variant as the choice sees it: its cut map into the exact path and its planned
/// section times (section i runs from cut i to cut i + 1).
pub(crate) struct Timed<'a> {
    /// [`cut_map`] of the variant.
    pub map: &'a [usize],
    /// Planned time of each section (s).
    pub section_s: &'a [f64],
}

/// The last edge of a shortest path: (from cut, variant, section).
type Step = (usize, usize, usize);

/// The fastest cover of the exact path's `cuts` cuts by variants' sections: (variant,
/// section) in path order; `None` when the variants leave a gap (cannot happen when the exact
/// path is one of them).
pub(crate) fn fastest_cover(cuts: usize, variants: &[Timed<'_>]) -> Option<Vec<(usize, usize)>> {
    let mut edges: Vec<Vec<(usize, f64, usize, usize)>> = vec![Vec::new(); cuts];
    for (v, t) in variants.iter().enumerate() {
        for (s, w) in t.map.windows(2).enumerate() {
            edges[w[0]].push((w[1], t.section_s[s], v, s));
        }
    }
    let mut best: Vec<(f64, Option<Step>)> = vec![(f64::INFINITY, None); cuts];
    best[0].0 = 0.0;
    for j in 0..cuts {
        let here = best[j].0;
        if !here.is_finite() {
            continue;
        }
        for &(to, cost, v, s) in &edges[j] {
            let t = here + cost;
            if t < best[to].0 {
                best[to] = (t, Some((j, v, s)));
            }
        }
    }
    let mut choice = Vec::new();
    let mut j = cuts - 1;
    while j > 0 {
        let (from, v, s) = best[j].1?;
        choice.push((v, s));
        j = from;
    }
    choice.reverse();
    Some(choice)
}

/// The toolpath made of the chosen `(variant, section)`s in order, u shifted so that it runs
/// on from 0; each section's rests, segments and the deviations of its blocks come along.
pub(crate) fn stitch(variants: &[&Toolpath], choice: &[(usize, usize)]) -> Toolpath {
    let first = variants[choice.first().map_or(0, |c| c.0)];
    let mut out = Toolpath {
        unit: first.unit,
        segments: Vec::new(),
        rest_points: Vec::new(),
        origin: first.origin,
        deviations: Vec::new(),
        outputs: Vec::new(),
    };
    let sections: Vec<Vec<(f64, f64)>> = variants.iter().map(|t| t.sections()).collect();
    let deviations: Vec<Vec<BlockDeviation>> = variants
        .iter()
        .map(|t| {
            let mut d = t.deviations.clone();
            d.sort_by_key(|d| d.line);
            d
        })
        .collect();
    let mut offset = 0.0;
    for (i, &(v, s)) in choice.iter().enumerate() {
        let tp = variants[v];
        let (u0, u1) = sections[v][s];
        let last = i + 1 == choice.len();
        let starts = |u: f64| {
            tp.segments
                .partition_point(|g| g.u_start + SAME_POINT_U < u)
        };
        let segs = &tp.segments[starts(u0)..starts(u1)];
        let end = offset + segs.iter().map(|g| g.curve.len).sum::<f64>();
        // Every rest is at a cut: those of this section sit at its start (and, after the
        // last section, at its end).
        let rests = tp
            .rest_points
            .iter()
            .filter(|r| r.u + SAME_POINT_U >= u0 && (last || r.u + SAME_POINT_U < u1));
        out.rest_points.extend(rests.map(|r| RestPoint {
            u: if r.u + SAME_POINT_U >= u1 {
                end
            } else {
                offset
            },
            ..*r
        }));
        // Output switches (tool, beam, I/O) keep their distance from the section's start.
        let events = tp
            .outputs
            .iter()
            .filter(|e| e.u + SAME_POINT_U >= u0 && (last || e.u + SAME_POINT_U < u1));
        out.outputs.extend(events.map(|e| OutputEvent {
            u: (offset + (e.u - u0)).clamp(offset, end),
            ..*e
        }));
        let mut lines: Vec<usize> = segs.iter().map(|g| g.meta.line).collect();
        lines.dedup();
        for line in lines {
            let all = &deviations[v];
            let from = all.partition_point(|d| d.line < line);
            out.deviations
                .extend(all[from..].iter().take_while(|d| d.line == line));
        }
        for g in segs {
            out.segments.push(Segment {
                u_start: offset,
                ..*g
            });
            offset += g.curve.len;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::{BlendMode, MotionKind, SegmentMeta, ToolpathBuilder};
    use crate::units::LengthUnit;
    use approx::assert_relative_eq;

    type Choice = (usize, usize);

    /// The cover of cuts 0 … `cuts` − 1 by variants given as (map, section times).
    fn cover(cuts: usize, variants: &[(&[usize], &[f64])]) -> Option<Vec<Choice>> {
        let timed: Vec<Timed<'_>> = variants
            .iter()
            .map(|&(map, section_s)| Timed { map, section_s })
            .collect();
        fastest_cover(cuts, &timed)
    }

    #[test]
    fn cover_takes_the_cheapest_edges_and_prefers_the_first_variant_on_ties() {
        // Exact path: cuts 0 … 4 (four sections of 1 s). Blended: sections 0→2 and 2→4.
        let (blended, exact): (&[usize], &[usize]) = (&[0, 2, 4], &[0, 1, 2, 3, 4]);
        let ones: &[f64] = &[1.0; 4];
        let table: [(&[f64], Vec<Choice>); 2] = [
            // 0→2 costs 3 s blended, 2 s stopped: exact, exact, then blended 2→4.
            (&[3.0, 1.0], vec![(1, 0), (1, 1), (0, 1)]),
            // A tie (2 s either way over 0→2) goes to the first variant.
            (&[2.0, 1.0], vec![(0, 0), (0, 1)]),
        ];
        for (blended_s, expected) in table {
            let got = cover(5, &[(blended, blended_s), (exact, ones)]);
            assert_eq!(got, Some(expected), "{blended_s:?}");
        }
        // A gap (no variant reaches cut 4) is no cover.
        assert_eq!(cover(5, &[(&[0, 3], &[1.0])]), None);
    }

    fn square(blended: bool) -> Toolpath {
        let p = |x, y| Vector3::new(x, y, 0.0);
        let meta = |line| SegmentMeta {
            line,
            kind: MotionKind::Linear,
            feed_cap: 100.0,
            blend: BlendMode::Blend {
                p_tolerance: Some(0.1),
                q_tolerance: None,
            },
        };
        let mut b = ToolpathBuilder::new(LengthUnit::Um, p(0.0, 0.0));
        if blended {
            b = b.with_blending(0.1);
        }
        let corners = [p(0.0, 0.0), p(10.0, 0.0), p(10.0, 10.0), p(0.0, 10.0)];
        for i in 0..4 {
            b.push_line(corners[i], corners[(i + 1) % 4], meta(i + 1));
        }
        b.finish(4)
    }

    #[test]
    fn cuts_map_into_the_exact_path_and_stitching_keeps_each_sections_geometry() {
        let (blended, exact) = (square(true), square(false));
        assert_eq!(blended.sections().len(), 1);
        assert_eq!(exact.sections().len(), 4);
        assert_eq!(cut_map(&blended, &exact), Some(vec![0, 4]));
        assert_eq!(cut_map(&exact, &exact), Some(vec![0, 1, 2, 3, 4]));
        // All exact: the exact path again.
        let all: Vec<(usize, usize)> = (0..4).map(|s| (1, s)).collect();
        let st = stitch(&[&blended, &exact], &all);
        assert_eq!(st.rest_points, exact.rest_points);
        assert_eq!(st.segments, exact.segments);
        // The blended path whole: itself.
        let st = stitch(&[&blended, &exact], &[(0, 0)]);
        assert_eq!(st.segments, blended.segments);
        assert_eq!(st.rest_points, blended.rest_points);
        assert_eq!(st.deviations, blended.deviations);
        // Exact's second section, stitched first, starts at u = 0 at the corner (10, 0).
        let st = stitch(&[&exact], &[(0, 1), (0, 2)]);
        assert_relative_eq!(st.length(), 20.0, epsilon = 1e-12);
        assert_relative_eq!(st.position(0.0), Vector3::new(10.0, 0.0, 0.0));
        assert_eq!(st.sections(), vec![(0.0, 10.0), (10.0, 20.0)]);
    }

    #[test]
    fn a_path_of_another_program_does_not_map() {
        let mut other = square(false);
        other.segments.pop();
        other.rest_points.pop();
        let end = other.length();
        other.rest_points.last_mut().unwrap().u = end;
        assert_eq!(cut_map(&square(false), &other), None);
    }
}
