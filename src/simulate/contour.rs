//! Contour error: the distance of the simulated position from the path, not from the
//! setpoint of the same instant (a lag along the path is following error, not contour error).
//!
//! - With a program: the nearest point of the programmed toolpath
//!   ([`crate::check::deviation::PathDistance`], exact on the cubic pieces).
//! - Without: the nearest point of the polyline through the setpoints r_{k−W} … r_{k+W}
//!   around the current sample (W from `run`): the contour error
//!   is local, so a path that crosses itself elsewhere does not hide it, and memory stays
//!   bounded. W covers several time constants of the slowest loop, its lag.

use crate::check::deviation::PathDistance;
use nalgebra::Vector3;
use std::collections::VecDeque;

/// Segments searched on each side of the previous nearest one before falling back to the
/// whole window.
const LOCAL_SEGMENTS: usize = 8;

/// The path the contour error is measured against.
pub(super) enum ContourReference<'a> {
    Program(PathDistance<'a>),
    /// The polyline through the setpoints of the window the caller passes; `hint` is the
    /// setpoint index where the previous nearest segment starts.
    Setpoints {
        hint: usize,
    },
}

/// The setpoints `points[lo..hi]` of a window whose first point is setpoint `start`.
pub(super) struct Polyline<'w> {
    pub points: &'w VecDeque<Vector3<f64>>,
    pub start: usize,
    pub lo: usize,
    pub hi: usize,
}

impl ContourReference<'_> {
    /// "program" or "setpoints" (the report's `contour.reference`).
    pub(super) fn name(&self) -> &'static str {
        match self {
            ContourReference::Program(_) => "program",
            ContourReference::Setpoints { .. } => "setpoints",
        }
    }

    /// Distance of `p` from the path (`polyline`: the setpoints of the window).
    pub(super) fn distance(&mut self, p: Vector3<f64>, polyline: &Polyline) -> f64 {
        match self {
            ContourReference::Program(d) => d.distance(p),
            ContourReference::Setpoints { hint } => polyline_distance(p, polyline, hint),
        }
    }
}

/// Nearest distance from p to the polyline: the segments within [`LOCAL_SEGMENTS`] of the
/// previous nearest one, or the whole window when the nearest found is at the edge of that
/// range (the stage moved on, or a dwell's equal distances; ties go to the later segment).
fn polyline_distance(p: Vector3<f64>, poly: &Polyline, hint: &mut usize) -> f64 {
    if poly.hi <= poly.lo {
        return f64::INFINITY;
    }
    let last = poly.hi - 1;
    let h = hint.saturating_sub(poly.start).clamp(poly.lo, last);
    let (a, b) = (
        h.saturating_sub(LOCAL_SEGMENTS).max(poly.lo),
        (h + LOCAL_SEGMENTS).min(last),
    );
    let (mut d, mut j) = nearest_segment(p, poly.points, a, b);
    let at_edge = (j == a && a > poly.lo) || (j + 1 >= b && b < last);
    if at_edge {
        (d, j) = nearest_segment(p, poly.points, poly.lo, last);
    }
    *hint = poly.start + j;
    d
}

/// (distance, first vertex) of the nearest segment among vertices a..=b (a point if a = b).
fn nearest_segment(
    p: Vector3<f64>,
    points: &VecDeque<Vector3<f64>>,
    a: usize,
    b: usize,
) -> (f64, usize) {
    if a == b {
        return ((p - points[a]).norm(), a);
    }
    let mut best = (f64::INFINITY, a);
    for j in a..b {
        let d = segment_distance(p, points[j], points[j + 1]);
        if d <= best.0 {
            best = (d, j);
        }
    }
    best
}

/// Distance from p to the segment [a, b] (a point when a = b).
fn segment_distance(p: Vector3<f64>, a: Vector3<f64>, b: Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 == 0.0 {
        return (p - a).norm();
    }
    let s = ((p - a).dot(&ab) / len2).clamp(0.0, 1.0);
    (p - (a + ab * s)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn distance(points: &VecDeque<Vector3<f64>>, p: Vector3<f64>, hint: &mut usize) -> f64 {
        let poly = Polyline {
            points,
            start: 0,
            lo: 0,
            hi: points.len(),
        };
        polyline_distance(p, &poly, hint)
    }

    #[test]
    fn distance_to_an_l_polyline() {
        let v = |x, y| Vector3::new(x, y, 0.0);
        let pts: VecDeque<_> = [v(0.0, 0.0), v(10.0, 0.0), v(10.0, 10.0)].into();
        let mut hint = 0;
        assert_eq!(distance(&pts, v(5.0, 0.5), &mut hint), 0.5);
        assert_eq!(distance(&pts, v(10.5, 5.0), &mut hint), 0.5);
        assert_eq!(hint, 1);
        assert_eq!(distance(&pts, v(13.0, 14.0), &mut hint), 5.0);
        assert_eq!(distance(&pts, v(-3.0, 4.0), &mut hint), 5.0);
    }

    /// A long densely sampled line with a dwell: the local search finds what the whole-window
    /// scan finds, wherever the hint starts.
    #[test]
    fn local_search_agrees_with_the_whole_window() {
        let mut pts = VecDeque::new();
        for k in 0..400 {
            // 0 → 10, a dwell of 100 samples at 10, then on to 29.9.
            let x = match k {
                0..100 => 0.1 * k as f64,
                100..200 => 10.0,
                _ => 10.0 + 0.1 * (k - 200) as f64,
            };
            pts.push_back(Vector3::new(x, (x * 0.3).sin(), 0.0));
        }
        let mut hint = 0;
        for i in 0..300 {
            let x = 0.1 * i as f64;
            let p = Vector3::new(x, (x * 0.3).sin() + 0.05, 0.0);
            let got = distance(&pts, p, &mut hint);
            let (want, _) = nearest_segment(p, &pts, 0, pts.len() - 1);
            assert_eq!(got, want, "x = {x}");
        }
    }
}
