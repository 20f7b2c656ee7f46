//! Corner blending (G64 P): joints less smooth than C4 in u are replaced by a blend piece.
//!
//! Which joints. A joint between pieces A (incoming) and B is blended when A's path-control
//! mode is G64 (or the program gave none: LinuxCNC's default continuous mode), no rest point
//! other than a corner sits there (dwells, M0/M1, G61.1 exact stops and the ends stay rests),
//! the turn is below [`MAX_BLEND_TURN_RAD`] (a reversal needs a stop), and the joint is either a
//! corner or tangent with a jump in P'', P''' or P'''' (line → arc, arc → arc of another
//! radius, chained G5). Joints already C4 (a circle of quarter arcs, collinear lines) are
//! left alone.
//!
//! The blend. A is cut at parameter distance d_A before its end, B at d_B after its start
//! (d_A = d_B = d); the blend is the degree-9 polynomial on t ∈ [0, 1], parameter length
//! L = d_A + d_B, whose P, P', …, P'''' at both ends are those of A and B at the cuts (with
//! d/dt = L·d/du): two-point Hermite data ([`super::poly::hermite9`]). It joins A and B with
//! P … P'''' continuous in u, so the toolpath is C4 through it; at a corner between lines it is
//! the degree-9 Bézier with five collinear, evenly spaced control points on each line.
//!
//! Its size. The deviation is measured, not assumed, both ways (a Hausdorff distance): the
//! largest distance of [`DEVIATION_SAMPLES`] points of the blend from the removed parts of A
//! and B, and of as many points of those parts (and the joint itself, a corner's tip) from the
//! blend (nearest points by grid and Newton). d starts at half of the shorter of A and B (so blends never overlap and
//! never take more than half a piece) and shrinks until the deviation is within the tolerance.
//! The blend's measured deviation is recorded per block line.

use super::curve::Curve;
use super::nearest::Nearest;
use super::poly::hermite9;
use super::toolpath::Segment;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Degree of every blend polynomial (the only pieces of that degree: lines are 1, G5 and the
/// cubic spline 3, the quintic spline and smoothed runs 5), which is how a toolpath's blends
/// are found again, e.g. for the recording's blend markers.
pub const BLEND_DEGREE: usize = 9;
/// Turns sharper than this (about 179°) stay stops: the blend would fold back on itself.
pub(crate) const MAX_BLEND_TURN_RAD: f64 = 3.124;
/// Derivative jumps below this (relative to the larger side, or to 1/len^k) are rounding.
pub(crate) const SMOOTH_JUMP_REL: f64 = 1e-9;
/// Points of a blend at which its distance from the programmed pieces is measured.
pub(crate) const DEVIATION_SAMPLES: usize = 48;
/// A blend is accepted when its sampled deviation is within this share of the tolerance: the
/// distance between samples of a smooth blend exceeds the sampled maximum by far less (second
/// order in the sample spacing, ≈ 5e-4 relative at 48 samples).
pub(crate) const ACCEPT_SHARE: f64 = 0.99;
/// Shrink steps before a joint is left unblended.
const MAX_SHRINKS: usize = 80;
/// A blend shorter than this fraction of the shorter neighbour is not worth a piece.
const MIN_BLEND_REL: f64 = 1e-9;

/// A planned blend at one joint.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Blend {
    /// Parameter cut from the end of the incoming and the start of the outgoing piece.
    pub cut_in: f64,
    /// Parameter cut from the start of the outgoing piece.
    pub cut_out: f64,
    /// The blend piece that replaces the cut ends.
    pub curve: Curve,
    /// Measured largest distance from the programmed pieces.
    pub deviation: f64,
}

/// True when the joint between `a` and `b` (one parameter u) is below C4.
pub(crate) fn needs_blend(a: &Segment, b: &Segment) -> bool {
    let l = a.curve.derivatives(a.curve.len);
    let r = b.curve.derivatives(0.0);
    let len = a.curve.len.min(b.curve.len);
    (1..=4).any(|k| {
        let scale = l[k].norm().max(r[k].norm()).max(len.powi(1 - k as i32));
        (l[k] - r[k]).norm() > SMOOTH_JUMP_REL * scale
    })
}

/// Turning angle between the end tangent of `a` and the start tangent of `b`.
pub(crate) fn turn(a: &Segment, b: &Segment) -> f64 {
    let t0 = a.curve.tangent(a.curve.len);
    let t1 = b.curve.tangent(0.0);
    t0.dot(&t1).clamp(-1.0, 1.0).acos()
}

/// The largest blend within `tolerance` using at most `budget_in` of `a`'s end and `budget_out`
/// of `b`'s start; `None` when none is possible.
pub(crate) fn plan_blend(
    a: &Curve,
    b: &Curve,
    budget_in: f64,
    budget_out: f64,
    tolerance: f64,
) -> Option<Blend> {
    let max_d = budget_in.min(budget_out);
    let floor = MIN_BLEND_REL * a.len.min(b.len);
    let mut d = max_d;
    for _ in 0..MAX_SHRINKS {
        if d <= floor {
            return None;
        }
        let blend = blend_at(a, b, d, d);
        if blend.deviation <= ACCEPT_SHARE * tolerance {
            return Some(blend);
        }
        // Deviation grows like d (corners) to d² or d³ (tangent joints): shrink by the square
        // root of the excess, at least 10 %, at most 10×.
        let factor = (0.98 * (tolerance / blend.deviation).sqrt()).clamp(0.1, 0.9);
        d *= factor;
    }
    None
}

/// The blend cutting `cut_in` from the end of `a` and `cut_out` from the start of `b`.
pub(crate) fn blend_at(a: &Curve, b: &Curve, cut_in: f64, cut_out: f64) -> Blend {
    let s_a = a.len - cut_in;
    let l = cut_in + cut_out;
    let data = |c: &Curve, s: f64| {
        let d = c.derivatives(s);
        let mut out = [V3::zeros(); 5];
        let mut f = 1.0;
        for k in 0..5 {
            out[k] = d[k] * f;
            f *= l;
        }
        out
    };
    // Solved relative to the start point (small numbers: no cancellation of the absolute
    // position in the higher coefficients of a tiny blend), then moved back.
    let (mut start, mut end) = (data(a, s_a), data(b, cut_out));
    let origin = start[0];
    start[0] -= origin;
    end[0] -= origin;
    let mut poly = hermite9(&start, &end);
    poly.a[0] += origin;
    let curve = Curve {
        len: l,
        shape: super::curve::Shape::Poly(poly),
    };
    // Both ways (the Hausdorff distance): the blend from the removed parts, and the removed
    // parts (a corner's tip) from the blend.
    let (near_a, near_b) = (Nearest::new(a, s_a, a.len), Nearest::new(b, 0.0, cut_out));
    let near_blend = Nearest::new(&curve, 0.0, l);
    // The tip first: at a corner it is the largest distance, and a sample that cannot exceed
    // the running maximum is then answered from one grid point (`Nearest::distance_above`;
    // the maximum is the same bit for bit). Hints: the blend's first half runs along A.
    let mut deviation = near_blend.distance(a.end());
    for i in 1..DEVIATION_SAMPLES {
        let f = i as f64 / DEVIATION_SAMPLES as f64;
        let q = curve.position(l * f);
        let d = near_a
            .distance_above(q, deviation, 2.0 * f)
            .min(near_b.distance_above(q, deviation, 2.0 * f - 1.0));
        let back_a = near_blend.distance_above(a.position(s_a + cut_in * f), deviation, 0.5 * f);
        deviation = deviation.max(d).max(back_a);
        let back_b = near_blend.distance_above(b.position(cut_out * f), deviation, 0.5 + 0.5 * f);
        deviation = deviation.max(back_b);
    }
    Blend {
        cut_in,
        cut_out,
        curve,
        deviation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn line_corner_blend_is_the_collinear_bezier_and_within_tolerance() {
        let c = V3::new(10.0, 0.0, 0.0);
        let a = Curve::line(V3::zeros(), c).unwrap();
        let b = Curve::line(c, V3::new(10.0, 10.0, 0.0)).unwrap();
        let blend = plan_blend(&a, &b, 5.0, 5.0, 0.01).unwrap();
        assert!(blend.deviation <= 0.01);
        assert!(
            blend.deviation > 0.005,
            "not needlessly small: {}",
            blend.deviation
        );
        let d0 = blend.curve.derivatives(0.0);
        assert_relative_eq!(d0[1], V3::x(), epsilon = 1e-9);
        for (k, d) in d0.iter().enumerate().take(5).skip(2) {
            assert!(d.norm() < 1e-6, "order {k}: {}", d.norm());
        }
        assert_relative_eq!(
            blend.curve.end(),
            c + V3::y() * blend.cut_out,
            epsilon = 1e-12
        );
    }
}
