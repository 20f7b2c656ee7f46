//! Where the knot break points go: where the motion spends its time, or where the path bends.
//!
//! By time (mixed with curvature, `time_share`): break points at equal steps of t(u) = ∫du/u̇ of a profile (u, u̇) — the reference
//! optimum for the coarsest level, the coarser level's own profile after. A move spends its
//! time where it is slow: near its rest ends (a jerk…crackle-limited start covers only a few
//! per cent of a short move's length in half its time) and in the bends, so that is where a
//! knot buys the most (design log in docs/planner.md).
//!
//! By curvature (no profile known): density ρ(u) = 1 + min(κ(u)/κ̄, `MAX_DENSITY` − 1), κ the
//! curvature |P'×P''|/|P'|³ and κ̄ its mean over the section: straight lines and circles stay
//! uniform, a tight leading edge gets up to `MAX_DENSITY`× more knots.
//!
//! Break points are equal quantiles of the cumulative weight, tabulated on a grid graded toward
//! both ends (cosine spacing, so the steep time near a rest is resolved) and interpolated
//! linearly, so they are strictly increasing and vary smoothly.

use crate::path::Toolpath;
use crate::planner::spline::basis::KnotVector;
use crate::planner::spline::profile::SplineProfile;
use crate::planner::spline::rest_power::RestPower;

/// Highest knot density relative to the straight parts.
pub(crate) const MAX_DENSITY: f64 = 16.0;
/// Grid points per span for the cumulative weight.
const GRID_PER_SPAN: usize = 4;
/// Fewest grid points for the cumulative weight.
const MIN_GRID: usize = 64;

/// Share of the placement weight given to time when a profile is known, for stages limiting
/// jerk or higher; the rest is the curvature weight, which keeps knots at blends (history: docs/planner.md, design log)…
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
    let (us, cdf) = weight_cdf(toolpath, (a, b), spans, timing);
    let interior: Vec<f64> = (1..spans)
        .map(|q| invert(&us, &cdf, q as f64 / spans as f64, (a, b)))
        .collect();
    KnotVector::clamped(a, b, &interior)
}

/// The mixed weight's normalised cumulative value (see [`place`]) on a grid of
/// [`GRID_PER_SPAN`] points per span of `spans`, graded toward both ends: (grid, cdf).
fn weight_cdf(
    toolpath: &Toolpath,
    (a, b): (f64, f64),
    spans: usize,
    timing: Option<(&[(f64, f64)], f64)>,
) -> (Vec<f64>, Vec<f64>) {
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
    (us, cdf)
}

/// A split point never lies closer to a span's end than this fraction of the span: the halves
/// of a span whose weight sits at one end stay usable spans.
const MIN_SPLIT_FRACTION: f64 = 0.1;

/// A finer knot vector of `spans` spans (`coarse.spans()` < `spans` ≤ twice that) that keeps
/// every break of `coarse`: the heaviest spans by the mixed weight (see [`place`]) are split
/// where that weight is halved. Nested knots carry a coarser profile over exactly (knot
/// insertion), so a level starts where the coarser one ended.
pub(crate) fn split(
    toolpath: &Toolpath,
    coarse: &KnotVector,
    spans: usize,
    timing: Option<(&[(f64, f64)], f64)>,
) -> KnotVector {
    let (a, b) = (coarse.a(), coarse.b());
    let breaks = coarse.breaks();
    let n = breaks.len() - 1;
    debug_assert!(
        spans <= 2 * n,
        "one split per span at most: {spans} from {n}"
    );
    let (us, cdf) = weight_cdf(toolpath, (a, b), spans, timing);
    let at = |u: f64| interpolate(&us, &cdf, u);
    let weight: Vec<f64> = breaks.windows(2).map(|w| at(w[1]) - at(w[0])).collect();
    let extra = spans.saturating_sub(n).min(n);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| weight[j].total_cmp(&weight[i]));
    let mut chosen = vec![false; n];
    for &i in &order[..extra] {
        chosen[i] = true;
    }
    let mut interior = Vec::with_capacity(n + extra);
    for (i, w) in breaks.windows(2).enumerate() {
        if chosen[i] {
            let target = 0.5 * (at(w[0]) + at(w[1]));
            let u = invert(&us, &cdf, target, (w[0], w[1]));
            let h = w[1] - w[0];
            interior.push(u.clamp(w[0] + MIN_SPLIT_FRACTION * h, w[1] - MIN_SPLIT_FRACTION * h));
        }
        if i + 1 < n {
            interior.push(w[1]);
        }
    }
    KnotVector::clamped(a, b, &interior)
}

/// The piecewise-linear function through (`xs`, `ys`) at x.
fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let i = xs.partition_point(|&p| p <= x).clamp(1, xs.len() - 1);
    let (x0, x1) = (xs[i - 1], xs[i]);
    let f = if x1 > x0 {
        ((x - x0) / (x1 - x0)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    ys[i - 1] + f * (ys[i] - ys[i - 1])
}

/// The x in [lo, hi] where the nondecreasing piecewise-linear (`xs`, `cdf`) reaches `target`
/// (the middle of [lo, hi] where it is flat).
fn invert(xs: &[f64], cdf: &[f64], target: f64, (lo, hi): (f64, f64)) -> f64 {
    let k = cdf.partition_point(|&c| c < target).clamp(1, xs.len() - 1);
    let w = cdf[k] - cdf[k - 1];
    if w > 0.0 {
        let x = xs[k - 1] + (xs[k] - xs[k - 1]) * ((target - cdf[k - 1]) / w).clamp(0.0, 1.0);
        x.clamp(lo, hi)
    } else {
        0.5 * (lo + hi)
    }
}

/// (u, u̇) of the profile g = `c` on `kv` (u̇ = g^(1/m)) at `points` + 1 points graded toward
/// both ends.
pub(crate) fn profile_curve(kv: &KnotVector, c: &[f64], m: f64, points: usize) -> Vec<(f64, f64)> {
    let (a, b) = (kv.a(), kv.b());
    let mut g = SpanReader::new(kv, c, m);
    (0..=points)
        .map(|k| {
            let x = 0.5 * (1.0 - (std::f64::consts::PI * k as f64 / points as f64).cos());
            let u = a + (b - a) * x;
            (u, g.speed(u))
        })
        .collect()
}

/// u̇ = g^(1/m) at increasing u, from the profile's per-span Taylor form ([`SplineProfile`],
/// five products a point where the B-spline's own evaluation runs a Cox–de Boor triangle with
/// fifteen divisions): the time tables read tens of points per span.
struct SpanReader<'a> {
    kv: &'a KnotVector,
    profile: SplineProfile,
    span: usize,
    speed: RestPower,
}

impl<'a> SpanReader<'a> {
    fn new(kv: &'a KnotVector, c: &[f64], m: f64) -> Self {
        SpanReader {
            kv,
            profile: SplineProfile::new(kv.clone(), c.to_vec(), m),
            span: 0,
            speed: RestPower::new(1.0 / m),
        }
    }

    /// u̇ at u, not before the last point read.
    fn speed(&mut self, u: f64) -> f64 {
        self.span = self.kv.span_from(self.span, u);
        let g = self.profile.g_ders_in(self.span, u, 1)[0];
        if g > 0.0 { self.speed.of(g) } else { 0.0 }
    }
}

/// (u, u̇) of the profile g = `c` on `kv` (u̇ = g^(1/m)) at `per_span` equal steps of every
/// span and at its end: cheaper than [`profile_curve`] on many spans (no span search per
/// point), and every span resolved alike, as [`split`] reads each span's time.
pub(crate) fn profile_curve_per_span(
    kv: &KnotVector,
    c: &[f64],
    m: f64,
    per_span: usize,
) -> Vec<(f64, f64)> {
    let mut g = SpanReader::new(kv, c, m);
    let mut out = Vec::with_capacity(kv.spans() * per_span + 1);
    for s in 0..kv.spans() {
        let (u0, u1) = kv.span_range(s);
        out.extend((0..per_span).map(|k| {
            let u = u0 + (u1 - u0) * k as f64 / per_span as f64;
            (u, g.speed(u))
        }));
    }
    out.push((kv.b(), g.speed(kv.b())));
    out
}

/// Normalised cumulative curvature weight ∫ρ du at `us` (increasing; see the module doc).
fn curvature_cdf(toolpath: &Toolpath, us: &[f64]) -> Vec<f64> {
    let mut seg = us.first().map_or(0, |&u| toolpath.locate(u));
    let kappa: Vec<f64> = us
        .iter()
        .map(|&u| {
            seg = toolpath.locate_from(seg, u);
            curvature(toolpath, seg, u)
        })
        .collect();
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
    let curve_u: Vec<f64> = curve.iter().map(|p| p.0).collect();
    Some(
        us.iter()
            .map(|&u| interpolate(&curve_u, &t, u) / total)
            .collect(),
    )
}

/// Curvature at u on segment `seg` (the one `Toolpath::locate` gives for u).
fn curvature(toolpath: &Toolpath, seg: usize, u: f64) -> f64 {
    let d = toolpath.sample_jet_in(seg, u, 3).d;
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

    /// The ramp of the test above: (curve, t(u)/T mixed with u/L as `place` weighs them).
    fn ramp(len: f64, a: f64) -> (Vec<(f64, f64)>, impl Fn(f64) -> f64) {
        let n = 20_000;
        let curve = (0..=n)
            .map(|k| {
                let u = len * k as f64 / n as f64;
                (u, (2.0 * a * u.min(len - u)).sqrt())
            })
            .collect();
        let half = (len / a).sqrt();
        let t_of = move |u: f64| {
            if u <= 0.5 * len {
                (2.0 * u / a).sqrt()
            } else {
                2.0 * half - (2.0 * (len - u) / a).sqrt()
            }
        };
        let total = t_of(len);
        let weight = move |u: f64| TIME_SHARE * t_of(u) / total + (1.0 - TIME_SHARE) * u / len;
        (curve, weight)
    }

    /// Splitting keeps every coarse break, adds one inside each chosen span where the mixed
    /// weight is halved, and with one split fewer than spans leaves the lightest span whole;
    /// the coarse profile then carries over exactly (knot insertion succeeds).
    #[test]
    fn split_halves_the_weight_of_each_span_and_nests() {
        let (len, a) = (10.0, 2.0);
        let tp = line(len);
        let (curve, weight) = ramp(len, a);
        // uniform spans: their weights differ (the rest ends are slow), so the lightest is clear
        let coarse = KnotVector::uniform(0.0, len, 16);
        let cb = coarse.breaks().to_vec();
        for spans in [32, 31] {
            let fine = split(&tp, &coarse, spans, Some((&curve, TIME_SHARE)));
            let fb = fine.breaks();
            assert_eq!(fb.len(), spans + 1);
            let mut unsplit = Vec::new();
            for (s, w) in cb.windows(2).enumerate() {
                let k = fb
                    .iter()
                    .position(|&u| u == w[0])
                    .expect("coarse break kept");
                if fb[k + 1] == w[1] {
                    unsplit.push(s);
                    continue;
                }
                assert_eq!(fb[k + 2], w[1], "one break inserted in span {s}");
                let mid = 0.5 * (weight(w[0]) + weight(w[1]));
                assert_relative_eq!(weight(fb[k + 1]), mid, epsilon = 2e-3);
            }
            assert_eq!(unsplit.len(), 32 - spans);
            if let Some(&s) = unsplit.first() {
                let w = |s: usize| weight(cb[s + 1]) - weight(cb[s]);
                assert!(
                    (0..16).all(|o| w(s) <= w(o) + 2e-3),
                    "the lightest span {s}"
                );
            }
            let c: Vec<f64> = (0..coarse.controls()).map(|i| (i as f64).sin()).collect();
            let carried = coarse.refine(&c, &fine).expect("nested");
            for k in 0..=200 {
                let u = len * k as f64 / 200.0;
                let (g0, g1) = (coarse.eval(&c, u, 1)[0], fine.eval(&carried, u, 1)[0]);
                assert_relative_eq!(g0, g1, epsilon = 1e-12);
            }
        }
    }

    /// The per-span table: `per_span` equal steps of every span and the end, u̇ = g^(1/m).
    #[test]
    fn per_span_profile_curve_steps_through_every_span() {
        let kv = KnotVector::clamped(0.0, 4.0, &[1.0, 3.0]);
        let c: Vec<f64> = (0..kv.controls()).map(|i| 1.0 + i as f64).collect();
        let curve = profile_curve_per_span(&kv, &c, 2.0, 4);
        assert_eq!(curve.len(), 3 * 4 + 1);
        let expected = [
            0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 3.25, 3.5, 3.75, 4.0,
        ];
        for (&(u, ud), &e) in curve.iter().zip(&expected) {
            assert_relative_eq!(u, e, epsilon = 1e-12);
            assert_relative_eq!(ud, kv.eval(&c, u, 1)[0].sqrt(), epsilon = 1e-12);
        }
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
