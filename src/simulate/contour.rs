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

/// The path the contour error is measured against.
pub(super) enum ContourReference<'a> {
    Program(PathDistance<'a>),
    /// The polyline through the setpoints of the window the caller passes.
    Setpoints,
}

impl ContourReference<'_> {
    /// "program" or "setpoints" (the report's `contour.reference`).
    pub(super) fn name(&self) -> &'static str {
        match self {
            ContourReference::Program(_) => "program",
            ContourReference::Setpoints => "setpoints",
        }
    }

    /// Distance of `p` from the path; `rows` = the setpoints of the window (in order).
    pub(super) fn distance<'r>(
        &mut self,
        p: Vector3<f64>,
        rows: impl IntoIterator<Item = &'r Vector3<f64>>,
    ) -> f64 {
        match self {
            ContourReference::Program(d) => d.distance(p),
            ContourReference::Setpoints => polyline_distance(p, rows),
        }
    }
}

/// Nearest distance from p to the polyline through `points`.
fn polyline_distance<'r>(
    p: Vector3<f64>,
    points: impl IntoIterator<Item = &'r Vector3<f64>>,
) -> f64 {
    let mut best = f64::INFINITY;
    let mut prev: Option<&Vector3<f64>> = None;
    for q in points {
        let d = match prev {
            Some(a) => segment_distance(p, *a, *q),
            None => (p - q).norm(),
        };
        best = best.min(d);
        prev = Some(q);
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
    use std::collections::VecDeque;

    #[test]
    fn distance_to_an_l_polyline() {
        let v = |x, y| Vector3::new(x, y, 0.0);
        let pts: VecDeque<_> = [v(0.0, 0.0), v(10.0, 0.0), v(10.0, 10.0)].into();
        assert_eq!(polyline_distance(v(5.0, 0.5), &pts), 0.5);
        assert_eq!(polyline_distance(v(10.5, 5.0), &pts), 0.5);
        assert_eq!(polyline_distance(v(13.0, 14.0), &pts), 5.0);
        assert_eq!(polyline_distance(v(-3.0, 4.0), &pts), 5.0);
    }
}
