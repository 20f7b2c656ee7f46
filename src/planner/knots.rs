//! Where the knot break points go: where the motion spends its time, or where the path bends.
//!
//! By time (mixed with curvature, `time_share`): break points at equal steps of t(u) = ∫du/u̇ of a profile (u, u̇) — the reference
//! optimum for the coarsest level, the coarser level's own profile after. A move spends its
//! time where it is slow: near its rest ends (a jerk…crackle-limited start covers only a few
//! per cent of a short move's length in half its time) and in the bends, so that is where a
//! knot buys the most. Measured on a 6.2 µm G1 move, built-in stage: 32 spans by time plan
//! it 9 % faster than 64 uniform spans did, with a third of the trials.
//!
//! By curvature (no profile known): density ρ(u) = 1 + min(κ(u)/κ̄, `MAX_DENSITY` − 1), κ the
//! curvature |P'×P''|/|P'|³ and κ̄ its mean over the section: straight lines and circles stay
//! uniform, a tight leading edge gets up to `MAX_DENSITY`× more knots.
//!
//! Break points are equal quantiles of the cumulative weight, tabulated on a grid graded toward
//! both ends (cosine spacing, so the steep time near a rest is resolved) and interpolated
//! linearly, so they are strictly increasing and vary smoothly.

use super::bspline::KnotVector;
use crate::path::Toolpath;

/// Highest knot density relative to the straight parts.
pub(crate) const MAX_DENSITY: f64 = 16.0;
/// Grid points per span for the cumulative weight.
const GRID_PER_SPAN: usize = 4;
/// Fewest grid points for the cumulative weight.
const MIN_GRID: usize = 64;

/// Share of the placement weight given to time when a profile is known, for stages limiting
/// jerk or higher; the rest is the curvature weight, which keeps knots at blends (measured on
/// the `programs/` set: 0.9 is never slower than the old curvature placement, 1.0 was 1 %
/// slower on the G64 square with a jerk limit)…
pub(crate) const TIME_SHARE: f64 = 0.9;
/// …and for velocity/acceleration-only stages, whose rest ends are no slow ramps but whose
/// speed dips at blends are narrow: G64 square on stage-va 1.0150 × the optimum with 0.9,
/// 1.0085 with 0.7 (1.0081 before); an airfoil at 2048 knots 1.0019 with 0.9, 1.0026 with 0.7,
/// 1.0055 with 0 (curvature alone on non-nested levels), 1.0023 before.
pub(crate) const TIME_SHARE_VA: f64 = 0.7;

/// The time share for a stage whose highest limited order is `order_k`.
pub(crate) fn time_share(order_k: usize) -> f64 {
    if order_k <= 2 {
        TIME_SHARE_VA
    } else {
        TIME_SHARE
    }
}

/// A knot vector with `spans` spans on [a, b]: at equal steps of a mix of the time of `timing`
/// (a profile (u, u̇) over the section, and the share of time in the weight) and the
/// curvature weight, or by curvature alone.
pub(crate) fn place(
    toolpath: &Toolpath,
    a: f64,
    b: f64,
    spans: usize,
    timing: Option<(&[(f64, f64)], f64)>,
) -> KnotVector {
    if spans < 2 {
        return KnotVector::uniform(a, b, spans);
    }
    let grid = (spans * GRID_PER_SPAN).max(MIN_GRID);
    let us: Vec<f64> = (0..=grid)
        .map(|k| {
            let x = 0.5 * (1.0 - (std::f64::consts::PI * k as f64 / grid as f64).cos());
            a + (b - a) * x
        })
        .collect();
    let by_curvature = curvature_cdf(toolpath, &us);
    let cdf = match timing.and_then(|(curve, share)| Some((time_cdf(curve, &us)?, share))) {
        Some((by_time, share)) => by_time
            .iter()
            .zip(&by_curvature)
            .map(|(t, k)| share * t + (1.0 - share) * k)
            .collect(),
        None => by_curvature,
    };
    let mut interior = Vec::with_capacity(spans - 1);
    let mut k = 0;
    for q in 1..spans {
        let target = q as f64 / spans as f64;
        while k + 2 < us.len() && cdf[k + 1] < target {
            k += 1;
        }
        let w = cdf[k + 1] - cdf[k];
        let f = if w > 0.0 {
            ((target - cdf[k]) / w).clamp(0.0, 1.0)
        } else {
            0.5
        };
        interior.push(us[k] + (us[k + 1] - us[k]) * f);
    }
    KnotVector::clamped(a, b, &interior)
}

/// (u, u̇) of the profile g = `c` on `kv` (u̇ = g^(1/m)) at `points` + 1 points graded toward
/// both ends.
pub(crate) fn profile_curve(kv: &KnotVector, c: &[f64], m: f64, points: usize) -> Vec<(f64, f64)> {
    let (a, b) = (kv.a(), kv.b());
    (0..=points)
        .map(|k| {
            let x = 0.5 * (1.0 - (std::f64::consts::PI * k as f64 / points as f64).cos());
            let u = a + (b - a) * x;
            (u, kv.eval(c, u, 1)[0].max(0.0).powf(1.0 / m))
        })
        .collect()
}

/// Normalised cumulative curvature weight ∫ρ du at `us` (see the module doc).
fn curvature_cdf(toolpath: &Toolpath, us: &[f64]) -> Vec<f64> {
    let kappa: Vec<f64> = us.iter().map(|&u| curvature(toolpath, u)).collect();
    let mean = kappa.iter().sum::<f64>() / kappa.len() as f64;
    let rho: Vec<f64> = if mean > 0.0 && mean.is_finite() {
        kappa
            .iter()
            .map(|k| 1.0 + (k / mean).min(MAX_DENSITY - 1.0))
            .collect()
    } else {
        vec![1.0; us.len()]
    };
    let mut cum = vec![0.0; us.len()];
    for k in 1..us.len() {
        cum[k] = cum[k - 1] + 0.5 * (rho[k - 1] + rho[k]) * (us[k] - us[k - 1]);
    }
    let total = cum[us.len() - 1];
    cum.iter().map(|c| c / total).collect()
}

/// Normalised cumulative time ∫du/u̇ of a reference curve at `us` (None if not finite).
fn time_cdf(curve: &[(f64, f64)], us: &[f64]) -> Option<Vec<f64>> {
    if curve.len() < 2 {
        return None;
    }
    let mut t = vec![0.0; curve.len()];
    for k in 1..curve.len() {
        let (u0, v0) = curve[k - 1];
        let (u1, v1) = curve[k];
        let v = v0 + v1;
        t[k] = t[k - 1] + if v > 0.0 { 2.0 * (u1 - u0) / v } else { 0.0 };
    }
    let total = *t.last()?;
    if !(total > 0.0 && total.is_finite()) {
        return None;
    }
    Some(
        us.iter()
            .map(|&u| {
                let i = curve
                    .partition_point(|p| p.0 <= u)
                    .clamp(1, curve.len() - 1);
                let (u0, u1) = (curve[i - 1].0, curve[i].0);
                let f = if u1 > u0 {
                    ((u - u0) / (u1 - u0)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                (t[i - 1] + f * (t[i] - t[i - 1])) / total
            })
            .collect(),
    )
}

fn curvature(toolpath: &Toolpath, u: f64) -> f64 {
    let d = toolpath.sample(u).d;
    let n = d[1].norm();
    if n > 0.0 {
        d[1].cross(&d[2]).norm() / (n * n * n)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::{BlendMode, MotionKind, SegmentMeta, ToolpathBuilder};
    use crate::units::LengthUnit;
    use approx::assert_relative_eq;
    use nalgebra::Vector3;

    fn line(len: f64) -> Toolpath {
        let meta = SegmentMeta {
            line: 1,
            kind: MotionKind::Linear,
            feed_cap: 1e9,
            blend: BlendMode::ExactPath,
        };
        let mut b = ToolpathBuilder::new(LengthUnit::Um, Vector3::zeros());
        b.push_line(Vector3::zeros(), Vector3::new(len, 0.0, 0.0), meta);
        b.finish(1)
    }

    /// A rest-to-rest ramp u̇ = √(2a·min(u, L − u)): time t(u) = √(2u/a) on the first half.
    /// Each break must sit where the mixed weight 0.9·t(u)/T + 0.1·u/L reaches q/spans.
    #[test]
    fn breaks_at_equal_steps_of_time_mixed_with_length() {
        let (len, a) = (10.0, 2.0);
        let tp = line(len);
        let n = 20_000;
        let curve: Vec<(f64, f64)> = (0..=n)
            .map(|k| {
                let u = len * k as f64 / n as f64;
                (u, (2.0 * a * u.min(len - u)).sqrt())
            })
            .collect();
        let t_of = |u: f64| {
            let half = (len / a).sqrt();
            if u <= 0.5 * len {
                (2.0 * u / a).sqrt()
            } else {
                2.0 * half - (2.0 * (len - u) / a).sqrt()
            }
        };
        let total = t_of(len);
        let spans = 16;
        let kv = place(&tp, 0.0, len, spans, Some((&curve, TIME_SHARE)));
        let br = kv.breaks();
        assert_eq!(br.len(), spans + 1);
        for (q, &u) in br.iter().enumerate().skip(1).take(spans - 1) {
            let w = TIME_SHARE * t_of(u) / total + (1.0 - TIME_SHARE) * u / len;
            assert_relative_eq!(w, q as f64 / spans as f64, epsilon = 2e-3);
        }
        // graded toward the rests: the end spans are far shorter than the middle ones
        assert!(br[1] - br[0] < 0.25 * (br[9] - br[8]));
        assert!(br[16] - br[15] < 0.25 * (br[9] - br[8]));
    }

    /// Without a profile a straight line (curvature 0 everywhere) gets uniform knots.
    #[test]
    fn no_profile_on_a_line_is_uniform() {
        let tp = line(7.0);
        let kv = place(&tp, 0.0, 7.0, 7, None);
        for (i, &u) in kv.breaks().iter().enumerate() {
            assert_relative_eq!(u, i as f64, epsilon = 1e-9);
        }
    }
}
