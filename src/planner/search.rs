//! One scan of the paper's heuristic, made sound, plus window moves.
//!
//! Single knot i (the paper's step 2–3): from its feasible value x₀ (in g = u̇^m), grow by a
//! step that doubles after every feasible trial until the first infeasible one, then bisect
//! (halve the step, keep a feasible trial) until the step is below `SEARCH_REL_TOL`·x: x_max is
//! the largest feasible value found. Only the samples of the six spans knot i touches are
//! checked; the first step is twice the knot's last raise (5 % on a level's first scan). Then
//! retract in u̇: u̇ ← u̇₀ + ρ·(u̇_max − u̇₀), ρ = 0.63 by default — on the
//! increment, not "0.63·u̇_max", which would settle 37 % below the limits.
//!
//! Window move (beyond the paper, for jerk and higher limits where a single knot pinned by its
//! neighbours cannot rise): multiply u̇ of the W knots around i by 1 + δ·b(j), b a cos² bump,
//! and search δ the same way (doubling, then bisection, then retraction). A smooth bump keeps
//! the derivatives of the profile small where one lone knot would need a sharp one.

use super::state::{SEARCH_FEASIBLE, State};

/// Bisection stops when the step falls below this fraction of the value.
pub(crate) const SEARCH_REL_TOL: f64 = 2e-3;
/// First step of a warm knot, relative to its value, at most (the first search of a level)…
const WARM_STEP_REL: f64 = 0.05;
/// …and at least (a knot that last could not move).
const MIN_WARM_STEP_REL: f64 = 4.0 * SEARCH_REL_TOL;
/// First step of a cold (zero) knot, relative to the speed scale's g.
const COLD_STEP_REL: f64 = 0.01;
/// Hard cap on trials of one search (a doubling from 1e-? reaches any scale well before).
const MAX_TRIALS: usize = 80;

/// Tuning of one scan.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ScanParams {
    pub(crate) retract: f64,
    /// g of the speed scale (for cold knots).
    pub(crate) g_scale: f64,
    pub(crate) forward: bool,
}

/// First relative bump of a window move (most moves of a converging profile are small).
const WINDOW_STEP0: f64 = 1e-3;
/// A window search stops when its step is below this fraction of the bump found…
const WINDOW_REL_TOL: f64 = 0.05;
/// …or below this absolute relative bump.
const WINDOW_ABS_TOL: f64 = 1e-5;

/// Doubling-then-bisection search of the largest feasible t ≥ t₀ for `feasible(t)`,
/// assuming `feasible(t₀)`; stops when the step is below rel_tol·|t| and abs_tol.
fn largest_feasible(
    t0: f64,
    step0: f64,
    (rel_tol, abs_tol): (f64, f64),
    mut feasible: impl FnMut(f64) -> bool,
) -> f64 {
    let mut best = t0;
    let mut step = step0;
    let mut growing = true;
    for _ in 0..MAX_TRIALS {
        let trial = best + step;
        if feasible(trial) {
            best = trial;
            if growing {
                step *= 2.0;
            } else {
                step *= 0.5;
            }
        } else {
            growing = false;
            step *= 0.5;
        }
        if !growing && step <= (rel_tol * best.abs()).max(abs_tol) {
            break;
        }
    }
    best
}

/// Scans the interior knots once, each by the single-knot search. Returns the trials made.
pub(crate) fn scan(st: &mut State, p: &ScanParams) -> usize {
    let n = st.controls();
    let mut trials = 0;
    let order: Vec<usize> = if p.forward {
        (1..n - 1).collect()
    } else {
        (1..n - 1).rev().collect()
    };
    let inv_m = 1.0 / st.chk.m;
    for i in order {
        if st.known_stuck(0, i, (i, i)) {
            continue;
        }
        let x0 = st.c[i];
        let step0 = if x0 > 0.0 {
            // Twice the knot's last raise: a converging knot's raises shrink scan by scan, and
            // starting at their scale saves the halvings from 5 % down (measured: 18 % fewer
            // trials, times equal or better on every programs/ file).
            let r = st.raise_rel[i];
            if r.is_finite() {
                (2.0 * r).clamp(MIN_WARM_STEP_REL, WARM_STEP_REL) * x0
            } else {
                WARM_STEP_REL * x0
            }
        } else {
            COLD_STEP_REL * p.g_scale
        };
        let xmax = largest_feasible(x0, step0, (SEARCH_REL_TOL, step0 * SEARCH_REL_TOL), |x| {
            trials += 1;
            st.feasible_single(i, x)
        });
        if xmax > x0 {
            let (u0, u1) = (x0.powf(inv_m), xmax.powf(inv_m));
            let x = (u0 + p.retract * (u1 - u0)).powf(st.chk.m).min(xmax);
            if x0 > 0.0 {
                st.raise_rel[i] = (xmax - x0) / x0;
            }
            st.assign(i, &[x]);
        } else {
            st.raise_rel[i] = 0.0;
            st.mark_stuck(0, i);
        }
    }
    trials
}

/// Window moves of half-width `half` centred on every `stride`-th knot. Returns trials made.
pub(crate) fn window_scan(
    st: &mut State,
    p: &ScanParams,
    (kind, half): (usize, usize),
    stride: usize,
) -> usize {
    let n = st.controls();
    if n < 3 || half == 0 {
        return 0;
    }
    let mut trials = 0;
    let mut centres: Vec<usize> = (1..n - 1).step_by(stride.max(1)).collect();
    if !p.forward {
        centres.reverse();
    }
    let m = st.chk.m;
    for i in centres {
        let lo = i.saturating_sub(half).max(1);
        let hi = (i + half).min(n - 2);
        if st.known_stuck(kind, i, (lo, hi)) {
            continue;
        }
        let ud0: Vec<f64> = st.c[lo..=hi].iter().map(|g| g.powf(1.0 / m)).collect();
        if ud0.iter().any(|&u| u <= 0.0) {
            continue;
        }
        let bump: Vec<f64> = (lo..=hi)
            .map(|j| {
                let x = (j as f64 - i as f64) / (half as f64 + 1.0);
                (0.5 * std::f64::consts::PI * x).cos().powi(2)
            })
            .collect();
        let values = |d: f64| -> Vec<f64> {
            ud0.iter()
                .zip(&bump)
                .map(|(u, b)| (u * (1.0 + d * b)).powf(m))
                .collect()
        };
        let saved: Vec<f64> = st.c[lo..=hi].to_vec();
        let tol = (WINDOW_REL_TOL, WINDOW_ABS_TOL);
        let dmax = largest_feasible(0.0, WINDOW_STEP0, tol, |d| {
            trials += 1;
            st.c[lo..=hi].copy_from_slice(&values(d));
            let ok = st.within(lo, hi, SEARCH_FEASIBLE);
            st.c[lo..=hi].copy_from_slice(&saved);
            ok
        });
        if dmax > 0.0 {
            st.assign(lo, &values(p.retract * dmax));
        } else {
            st.mark_stuck(kind, i);
        }
    }
    trials
}
