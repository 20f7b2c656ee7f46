//! Scaling a program into the stage (`--scale`, `--fit`): corpus programs are in millimetres,
//! far larger than a 100 µm stage.
//!
//! The map is Q = k·P + b (k > 0). On a cubic piece in arc length s ∈ [0, len],
//! Q(s') = k·P(s'/k) + b over s' ∈ [0, k·len] keeps the arc-length parametrisation:
//! c₀' = k·c₀ + b, c₁' = c₁, c₂' = c₂/k, c₃' = c₃/k². Parameters u of segment starts and rest
//! points scale by k. Programmed feed caps (F words) keep their value in stage units per
//! second, dwell times are unchanged.
//!
//! `--fit` picks k so that the path's bounding box fills `FIT_FILL` of the travel of every
//! present axis it extends along (unless `--scale` gives k), and b so that the box is centred
//! in the travel.

use crate::path::Toolpath;
use crate::stage::Stage;
use nalgebra::Vector3;

/// Share of the travel a fitted program's bounding box spans (margin for rounding and arcs'
/// cubic approximation).
pub(crate) const FIT_FILL: f64 = 0.9;

/// Applies Q = k·P + b to the toolpath (k > 0, finite).
pub(crate) fn transform(toolpath: &Toolpath, k: f64, b: Vector3<f64>) -> Toolpath {
    let mut out = toolpath.clone();
    out.origin = toolpath.origin * k + b;
    for seg in &mut out.segments {
        seg.curve = seg.curve.transformed(k, b);
        seg.u_start *= k;
    }
    for rest in &mut out.rest_points {
        rest.u *= k;
    }
    for event in &mut out.outputs {
        event.u *= k;
    }
    for d in &mut out.deviations {
        d.deviation *= k;
    }
    out
}

/// The (k, b) of `--fit`: `scale` if given, else the largest k that fits; b centres the box.
/// `None` when no present axis has room (zero travel) or the path is a single point and no
/// scale is given.
pub(crate) fn fit(
    toolpath: &Toolpath,
    stage: &Stage,
    scale: Option<f64>,
) -> Option<(f64, Vector3<f64>)> {
    let (lo, hi) = toolpath.bounding_box();
    let extent = hi - lo;
    let mut k = f64::INFINITY;
    for (axis, a) in stage.present_axes() {
        let span = a.travel[1] - a.travel[0];
        if extent[axis] > 0.0 {
            k = k.min(FIT_FILL * span / extent[axis]);
        }
    }
    let k = scale.unwrap_or(k);
    if !(k.is_finite() && k > 0.0) {
        return None;
    }
    let centre = (lo + hi) * 0.5;
    let mut b = Vector3::zeros();
    for axis in 0..3 {
        let target = stage.axes[axis]
            .as_ref()
            .map_or(centre[axis] * k, |a| 0.5 * (a.travel[0] + a.travel[1]));
        b[axis] = target - k * centre[axis];
    }
    Some((k, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::{BlendMode, MotionKind, SegmentMeta, ToolpathBuilder};
    use crate::units::LengthUnit;
    use approx::assert_relative_eq;

    #[test]
    fn fitted_bezier_keeps_shape_and_arc_length_parametrisation() {
        let meta = SegmentMeta {
            line: 3,
            kind: MotionKind::Bezier,
            feed_cap: 50.0,
            blend: BlendMode::ExactPath,
        };
        let p = |x, y| Vector3::new(x, y, 0.0);
        let ctrl = [
            p(0.0, 0.0),
            p(1000.0, 0.0),
            p(1000.0, 2000.0),
            p(3000.0, 2000.0),
        ];
        let mut b = ToolpathBuilder::new(LengthUnit::Um, p(0.0, 0.0));
        b.push_bezier(ctrl, meta);
        let tp = b.finish(3);
        let stage = Stage::builtin_default();
        let (k, off) = fit(&tp, &stage, None).unwrap();
        assert_relative_eq!(k, 0.9 * 100.0 / 3000.0, max_relative = 1e-12);
        let q = transform(&tp, k, off);
        let (lo, hi) = q.bounding_box();
        assert_relative_eq!(lo.x, 5.0, epsilon = 1e-9);
        assert_relative_eq!(hi.x, 95.0, epsilon = 1e-9);
        assert_relative_eq!((lo.y + hi.y) / 2.0, 50.0, epsilon = 1e-9);
        let len = q.length();
        assert_relative_eq!(len, k * tp.length(), max_relative = 1e-12);
        // Still unit speed (arc length) and the same shape at corresponding parameters.
        for i in 0..=10 {
            let u = len * i as f64 / 10.0;
            assert_relative_eq!(
                q.sample(u).d[1].norm(),
                tp.sample(u / k).d[1].norm(),
                epsilon = 1e-12
            );
            assert_relative_eq!(q.position(u), tp.position(u / k) * k + off, epsilon = 1e-9);
        }
        assert_eq!(q.rest_points.last().unwrap().u, len);
        assert_eq!(q.segments[0].meta.feed_cap, 50.0);
    }
}
