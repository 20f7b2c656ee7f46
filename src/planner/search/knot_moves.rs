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
//!
//! Where every limit is second-order and g = u̇² (velocity/acceleration stages), both searches
//! are answered in closed form instead ([`crate::planner::search::exact_raise`]: the largest accepted value,
//! one pass over the same samples, no tolerance); the window's bump is then a change of g,
//! 2·gⱼ·b(j)·δ, the first-order form of the searched one (closer to the optimum with fewer
//! trials; the measurement is in docs/planner.md's design log).
//!
//! Both run through [`crate::planner::search::scan_order`], which runs distant parts of a long section in parallel.

use crate::planner::search::scan_order::{SINGLE, Sweep, sweep};
use crate::planner::search::state::State;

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
pub(crate) struct ScanParams<'r> {
    pub(crate) retract: f64,
    /// g of the speed scale (for cold knots).
    pub(crate) g_scale: f64,
    pub(crate) forward: bool,
    /// Only searches centred on controls i with `region[i]` run (None: all).
    pub(crate) region: Option<&'r [bool]>,
}

impl ScanParams<'_> {
    /// The centres a scan visits, in its direction: `all` filtered by the region.
    fn centres(&self, all: impl Iterator<Item = usize>) -> Vec<usize> {
        let mut centres: Vec<usize> = all
            .filter(|&i| {
                self.region
                    .is_none_or(|r| r.get(i).copied().unwrap_or(false))
            })
            .collect();
        if !self.forward {
            centres.reverse();
        }
        centres
    }
}

/// First relative bump of a window move (most moves of a converging profile are small)…
const WINDOW_STEP0: f64 = 1e-3;
/// …and the largest first bump when it follows the last one found there.
const WINDOW_MAX_STEP0: f64 = 0.1;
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

/// Scans the interior knots once, each by the single-knot search (in chunks, see
/// [`crate::planner::search::scan_order`]). Returns the trials made.
pub(crate) fn scan(st: &mut State, p: &ScanParams) -> usize {
    let centres = p.centres(1..st.controls() - 1);
    sweep(st, &centres, |sw, i| single_knot(sw, p, i))
}

/// The single-knot search at control i (see the module doc).
fn single_knot(sw: &mut Sweep, p: &ScanParams, i: usize) {
    if sw.known_stuck(SINGLE, i, (i, i)) {
        return;
    }
    sw.begin(SINGLE, i);
    let x0 = sw.c[i];
    let xmax = match sw.exact_step(i, &[1.0]) {
        Some(t) => x0 + t,
        None => searched_max(sw, p, i, x0),
    };
    if xmax > x0 {
        let (u0, u1) = (sw.speed_of(x0), sw.speed_of(xmax));
        let x = sw.g_of(u0 + p.retract * (u1 - u0)).min(xmax);
        let raise = if x0 > 0.0 { (xmax - x0) / x0 } else { f64::NAN };
        sw.raise(SINGLE, i, i, &[x], raise);
    } else {
        sw.stuck(SINGLE, i);
    }
}

/// The largest feasible value of control i (now x0) by doubling, then bisection.
fn searched_max(sw: &mut Sweep, p: &ScanParams, i: usize, x0: f64) -> f64 {
    let step0 = if x0 > 0.0 {
        // Twice the knot's last raise: a converging knot's raises shrink scan by scan, and
        // starting at their scale saves the halvings from 5 % down (measured: 18 % fewer
        // trials, times equal or better on every programs/ file).
        let r = sw.last(SINGLE, i);
        if r.is_finite() {
            (2.0 * r).clamp(MIN_WARM_STEP_REL, WARM_STEP_REL) * x0
        } else {
            WARM_STEP_REL * x0
        }
    } else {
        COLD_STEP_REL * p.g_scale
    };
    let tol = (SEARCH_REL_TOL, step0 * SEARCH_REL_TOL);
    largest_feasible(x0, step0, tol, |x| sw.feasible_single(i, x))
}

/// Window moves of half-width `half` (search kind `kind`) centred on every `stride`-th knot.
/// Returns the trials made.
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
    let centres = p.centres((1..n - 1).step_by(stride.max(1)));
    sweep(st, &centres, |sw, i| window(sw, p, (kind, half), i))
}

/// The window move centred on control i (see the module doc).
fn window(sw: &mut Sweep, p: &ScanParams, (kind, half): (usize, usize), i: usize) {
    let n = sw.c.len();
    let lo = i.saturating_sub(half).max(1);
    let hi = (i + half).min(n - 2);
    if sw.known_stuck(kind, i, (lo, hi)) {
        return;
    }
    sw.begin(kind, i);
    let ud0: Vec<f64> = sw.c[lo..=hi].iter().map(|&g| sw.speed_of(g)).collect();
    if ud0.iter().any(|&u| u <= 0.0) {
        return;
    }
    let bump: Vec<f64> = (lo..=hi)
        .map(|j| {
            let x = (j as f64 - i as f64) / (half as f64 + 1.0);
            (0.5 * std::f64::consts::PI * x).cos().powi(2)
        })
        .collect();
    if let Some(dir) = exact_direction(sw, lo, &bump)
        && exact_window(sw, p, (kind, i, lo), &dir)
    {
        return;
    }
    let to_g = sw.g_power();
    let values = |d: f64, out: &mut Vec<f64>| {
        out.clear();
        out.extend(
            ud0.iter()
                .zip(&bump)
                .map(|(u, b)| to_g.of(u * (1.0 + d * b))),
        );
    };
    let mut trial = Vec::with_capacity(ud0.len());
    // Twice the last bump found here, as for single knots (measured: 18–25 % fewer trials).
    let last = sw.last(kind, i);
    let step0 = if last.is_finite() {
        (2.0 * last).clamp(4.0 * WINDOW_ABS_TOL, WINDOW_MAX_STEP0)
    } else {
        WINDOW_STEP0
    };
    let tol = (WINDOW_REL_TOL, WINDOW_ABS_TOL);
    let dmax = largest_feasible(0.0, step0, tol, |d| {
        values(d, &mut trial);
        sw.feasible_values(lo, &trial)
    });
    if dmax > 0.0 {
        values(p.retract * dmax, &mut trial);
        sw.raise(kind, i, lo, &trial, dmax);
    } else {
        sw.stuck(kind, i);
    }
}

/// Where windows are searched in closed form (g = u̇², [`crate::planner::search::exact_raise`]): the bump as a
/// change of g, δⱼ = 2·gⱼ·b(j) (g·(1 + t·b)² to first order in t, so t is the relative bump
/// of u̇, as in the searched move); None elsewhere.
fn exact_direction(sw: &Sweep, lo: usize, bump: &[f64]) -> Option<Vec<f64>> {
    sw.exact_available().then(|| {
        bump.iter()
            .enumerate()
            .map(|(k, b)| 2.0 * sw.c[lo + k] * b)
            .collect()
    })
}

/// The window move along `dir` (see [`exact_direction`]): the largest step t, retracted to ρ·t.
/// False when nothing bounds the step (the searched move then runs instead).
fn exact_window(
    sw: &mut Sweep,
    p: &ScanParams,
    (kind, i, lo): (usize, usize, usize),
    dir: &[f64],
) -> bool {
    match sw.exact_step(lo, dir) {
        Some(t) if t > 0.0 => {
            let values: Vec<f64> = dir
                .iter()
                .enumerate()
                .map(|(k, d)| sw.c[lo + k] + p.retract * t * d)
                .collect();
            sw.raise(kind, i, lo, &values, t);
        }
        Some(_) => sw.stuck(kind, i),
        None => return false,
    }
    true
}
