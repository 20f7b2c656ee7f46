//! Where the knot break points go: uniform, or denser where the path bends.
//!
//! Density ρ(u) = 1 + min(κ(u)/κ̄, `MAX_DENSITY` − 1), κ the curvature |P'×P''|/|P'|³ and κ̄ its
//! mean over the section: straight lines and circles (κ constant) stay uniform, a tight leading
//! edge or a small-radius blend gets up to `MAX_DENSITY`× more knots, where the speed limit
//! curve √(a/κ) and its derivatives change fastest. Break points are equal quantiles of the
//! cumulative density ∫ρ du (trapezoid on a fine grid of the *density*, which is only a
//! placement weight, not a time), so they are strictly increasing and vary smoothly.

use super::bspline::KnotVector;
use crate::path::Toolpath;

/// Highest knot density relative to the straight parts.
pub(crate) const MAX_DENSITY: f64 = 16.0;
/// Grid points per span of the finest level for the cumulative density.
const GRID_PER_SPAN: usize = 4;

/// The knot vectors of the coarse-to-fine levels, coarsest first: the finest is placed, each
/// coarser one keeps every other break point of the next, so refinement is exact knot
/// insertion.
pub(crate) fn levels(finest: &KnotVector, coarsest_spans: usize) -> Vec<KnotVector> {
    let mut out = vec![finest.clone()];
    let mut step = 1;
    while finest.spans() / (2 * step) >= coarsest_spans {
        step *= 2;
        out.push(finest.coarsened(step));
    }
    out.reverse();
    out
}

/// A knot vector with `spans` spans on [a, b], uniform or curvature-weighted.
pub(crate) fn place(
    toolpath: &Toolpath,
    a: f64,
    b: f64,
    spans: usize,
    by_curvature: bool,
) -> KnotVector {
    if !by_curvature || spans < 2 {
        return KnotVector::uniform(a, b, spans);
    }
    let grid = (spans * GRID_PER_SPAN).max(64);
    let h = (b - a) / grid as f64;
    let kappa: Vec<f64> = (0..=grid)
        .map(|k| curvature(toolpath, a + h * k as f64))
        .collect();
    let mean = kappa.iter().sum::<f64>() / kappa.len() as f64;
    if !(mean > 0.0 && mean.is_finite()) {
        return KnotVector::uniform(a, b, spans);
    }
    let rho: Vec<f64> = kappa
        .iter()
        .map(|k| 1.0 + (k / mean).min(MAX_DENSITY - 1.0))
        .collect();
    let mut cum = vec![0.0; grid + 1];
    for k in 1..=grid {
        cum[k] = cum[k - 1] + 0.5 * (rho[k - 1] + rho[k]) * h;
    }
    let total = cum[grid];
    let mut interior = Vec::with_capacity(spans - 1);
    let mut k = 0;
    for q in 1..spans {
        let target = total * q as f64 / spans as f64;
        while cum[k + 1] < target {
            k += 1;
        }
        let f = (target - cum[k]) / (cum[k + 1] - cum[k]);
        interior.push(a + h * (k as f64 + f));
    }
    KnotVector::clamped(a, b, &interior)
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
