//! The two passes on the grid, in x = u̇² with ü = (x_{i+1} − x_i)/(2h_i) constant per interval
//! (TOPP-RA's discretisation; Dong's bi-directional scan in reachability form):
//!
//! 1. MVC: x_max,i = the largest x with a non-empty ü interval at point i.
//! 2. Backward (controllable sets, from rest at the end): c_N = 0 and
//!    c_i = max { x ≤ x_max,i : x + 2h_i·ü_lo,i(x) ≤ c_{i+1}, x + 2h_i·ü_hi,i(x) ≥ 0 }: the
//!    speeds from which maximal braking still reaches a speed that can stop in time, and from
//!    which maximal acceleration does not stall before the next point (near a cusp of the
//!    parametrisation, P' → 0 with P'' ≠ 0, the centripetal term forces ü < −x/(2h)). Where the MVC itself is not
//!    traversable (the interval of ü is empty just above it) this keeps c_i below it, which is
//!    what the classic integrate-and-switch scan gets wrong at velocity-limit curves.
//! 3. Forward (greedy, from rest at the start): x_0 = 0 and
//!    ü_i = min(ü_hi,i(x_i), (c_{i+1} − x_i)/(2h_i)), x_{i+1} = x_i + 2h_i·ü_i: maximal
//!    acceleration, clipped to stay controllable (this is the min with the backward pass).
//!
//! The last interval's ü is also required admissible at the final point (u̇ = 0), so that every
//! grid point, the rest ends included, holds the limits with the ü the profile reports there.
//!
//! For constraints linear in (x, ü), checked at grid points, the result is the exact optimum
//! of the discretised problem: the sets are intervals and each step is an exact 1-D LP.

use super::bounds::{Bounds, largest_root};
use super::grid::Grid;

/// The forward-pass x_i and the MVC x_max,i at every grid point.
pub(crate) struct ScanResult {
    pub(crate) x: Vec<f64>,
    pub(crate) mvc: Vec<f64>,
}

pub(crate) fn scan(grid: &Grid, bounds: &Bounds) -> ScanResult {
    let n = grid.len();
    let mut mvc = vec![0.0; n];
    let mut guess = 1.0;
    for (i, m) in mvc.iter_mut().enumerate() {
        *m = bounds.mvc(grid, i, guess);
        if *m > 0.0 {
            guess = *m;
        }
    }
    let controllable = backward(grid, bounds, &mvc);
    let x = forward(grid, bounds, &controllable);
    ScanResult { x, mvc }
}

fn backward(grid: &Grid, bounds: &Bounds, mvc: &[f64]) -> Vec<f64> {
    let n = grid.len();
    let mut c = vec![0.0; n];
    if n < 2 {
        return c;
    }
    // The last interval's braking ü = −x/(2h) also acts at the final point (at rest there):
    // it must be admissible at u̇ = 0, which caps the speed at the second-to-last point.
    let h_last = grid.u[n - 1] - grid.u[n - 2];
    let end_cap = -2.0 * h_last * bounds.ddu(grid, n - 1, 0.0).0;
    for i in (0..n - 1).rev() {
        let h = grid.u[i + 1] - grid.u[i];
        let target = c[i + 1];
        let cap = if i == n - 2 { end_cap } else { f64::INFINITY };
        if let Some(x) = bounds.controllable(i, h, target, mvc[i].min(cap)) {
            c[i] = x;
            continue;
        }
        // ≥ 0 iff x is controllable: some admissible ü brakes into [0, c_{i+1}] without
        // stalling. Concave for constraints linear in (x, ü).
        let f = |x: f64| {
            let (lo, hi) = bounds.ddu(grid, i, x);
            (hi - lo)
                .min(target - x - 2.0 * h * lo)
                .min(x + 2.0 * h * hi)
                .min(cap - x)
        };
        c[i] = if f(mvc[i]) >= 0.0 {
            mvc[i]
        } else {
            largest_root(f, 0.0, mvc[i])
        };
    }
    c
}

fn forward(grid: &Grid, bounds: &Bounds, c: &[f64]) -> Vec<f64> {
    let n = grid.len();
    let mut x = vec![0.0; n];
    for i in 0..n.saturating_sub(1) {
        let h = grid.u[i + 1] - grid.u[i];
        let (_, hi) = bounds.ddu(grid, i, x[i]);
        let ddu = hi.min((c[i + 1] - x[i]) / (2.0 * h));
        x[i + 1] = (x[i] + 2.0 * h * ddu).clamp(0.0, c[i + 1]);
    }
    x
}
