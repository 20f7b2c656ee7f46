//! The reference feedrate as a [`Profile`]: x = u̇² piecewise linear in u between grid points,
//! so ü = (x_{i+1} − x_i)/(2h_i) is constant on each interval and u⃛ = u⁗ = u⁽⁵⁾ = 0 inside.
//!
//! Time, exactly for this profile: on [u_i, u_{i+1}], u̇ = √(x_i + (x_{i+1} − x_i)(u − u_i)/h),
//! so ∫du/u̇ = 2h/(√x_i + √x_{i+1}) (finite at a rest end where one of them is 0).

use crate::kinematics::UMotion;
use crate::trajectory::Profile;

/// The time-optimal reference over one section (rest to rest).
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceProfile {
    u: Vec<f64>,
    x: Vec<f64>,
    mvc: Vec<f64>,
    curve: Vec<(f64, f64)>,
    duration_s: f64,
}

impl ReferenceProfile {
    /// From grid points u_i and x_i = u̇_i² (and the MVC, for reports).
    pub(crate) fn new(u: Vec<f64>, x: Vec<f64>, mvc: Vec<f64>) -> Self {
        let curve = u.iter().zip(&x).map(|(&u, &x)| (u, x.sqrt())).collect();
        let duration_s = (0..u.len().saturating_sub(1))
            .map(|i| interval_time(u[i + 1] - u[i], x[i], x[i + 1]))
            .sum();
        ReferenceProfile {
            u,
            x,
            mvc,
            curve,
            duration_s,
        }
    }

    /// Traverse time Σ 2h/(√x_i + √x_{i+1}), exact for the piecewise-constant ü (∞ when the
    /// section is infeasible somewhere: u̇ = 0 on an interval).
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// The grid points (u, u̇).
    pub fn curve(&self) -> &[(f64, f64)] {
        &self.curve
    }

    /// The maximum-velocity curve (u, √x_max) on the same grid.
    pub fn max_velocity_curve(&self) -> Vec<(f64, f64)> {
        self.u
            .iter()
            .zip(&self.mvc)
            .map(|(&u, &x)| (u, x.sqrt()))
            .collect()
    }

    /// ü on interval i (between grid points i and i + 1).
    pub(crate) fn ddu_on(&self, i: usize) -> f64 {
        (self.x[i + 1] - self.x[i]) / (2.0 * (self.u[i + 1] - self.u[i]))
    }

    /// Time at every grid point from the section start (s).
    pub fn times_s(&self) -> Vec<f64> {
        let mut t = 0.0;
        let mut out = vec![0.0];
        for i in 0..self.u.len().saturating_sub(1) {
            t += interval_time(self.u[i + 1] - self.u[i], self.x[i], self.x[i + 1]);
            out.push(t);
        }
        out
    }

    /// Time from the section start to u (s), exact: on an interval with u̇² linear,
    /// t − t_i = (u̇(u) − u̇_i)/ü (constant acceleration), or (u − u_i)/u̇_i when ü = 0.
    pub fn time_at(&self, u: f64) -> f64 {
        if self.u.len() < 2 {
            return 0.0;
        }
        let i = self.interval(u);
        let t_i: f64 = (0..i)
            .map(|k| interval_time(self.u[k + 1] - self.u[k], self.x[k], self.x[k + 1]))
            .sum();
        let h = (u.clamp(self.u[i], self.u[i + 1]) - self.u[i]).max(0.0);
        // The weight first: at the interval's end it is exactly 1, so a rest there gives
        // x_u = x_i + (0 − x_i) = 0 exactly (the √ of a rounding residue would not be small).
        let w = h / (self.u[i + 1] - self.u[i]);
        let x_u = self.x[i] + (self.x[i + 1] - self.x[i]) * w;
        t_i + interval_time(h, self.x[i], x_u)
    }

    /// Position u and motion at time t from the section start (clamped to [0, duration]),
    /// exact: constant ü per interval, u = u_i + u̇_i·τ + ½ü·τ². O(log N) after the O(N) scan
    /// of `times`; pass `times_s()` computed once.
    pub fn at_time(&self, times: &[f64], t: f64) -> (f64, UMotion) {
        if self.u.len() < 2 || !t.is_finite() {
            return (self.u.first().copied().unwrap_or(0.0), UMotion::at_rest());
        }
        let i = times
            .partition_point(|&ti| ti <= t)
            .saturating_sub(1)
            .min(self.u.len() - 2);
        let ddu = self.ddu_on(i);
        let ud_i = self.x[i].max(0.0).sqrt();
        let ud_end = self.x[i + 1].max(0.0).sqrt();
        let tau = (t - times[i]).clamp(0.0, times[i + 1] - times[i]);
        if tau >= times[i + 1] - times[i] {
            // The interval's end exactly (the rest at the section's end is u̇ = 0, not the
            // rounding of u̇ᵢ + ü·τ).
            return (self.u[i + 1], UMotion([ud_end, ddu, 0.0, 0.0, 0.0]));
        }
        let ud = (ud_i + ddu * tau).clamp(ud_i.min(ud_end), ud_i.max(ud_end));
        let u = (self.u[i] + ud_i * tau + 0.5 * ddu * tau * tau).clamp(self.u[i], self.u[i + 1]);
        (u, UMotion([ud, ddu, 0.0, 0.0, 0.0]))
    }

    /// Index of the interval holding u (clamped).
    fn interval(&self, u: f64) -> usize {
        self.u
            .partition_point(|&g| g <= u)
            .saturating_sub(1)
            .min(self.u.len().saturating_sub(2))
    }
}

/// ∫du/u̇ over one interval of length h with u̇² linear from x0 to x1.
fn interval_time(h: f64, x0: f64, x1: f64) -> f64 {
    if h <= 0.0 {
        return 0.0;
    }
    let s = x0.max(0.0).sqrt() + x1.max(0.0).sqrt();
    if s > 0.0 { 2.0 * h / s } else { f64::INFINITY }
}

impl Profile for ReferenceProfile {
    fn u_range(&self) -> (f64, f64) {
        (
            self.u.first().copied().unwrap_or(0.0),
            self.u.last().copied().unwrap_or(0.0),
        )
    }

    /// `[u̇, ü, 0, 0, 0]`; at a grid point, ü of the interval that starts there (the last
    /// interval's at the end).
    fn motion(&self, u: f64) -> UMotion {
        if self.u.len() < 2 {
            return UMotion::at_rest();
        }
        let i = self.interval(u);
        let h = self.u[i + 1] - self.u[i];
        let w = ((u - self.u[i]) / h).clamp(0.0, 1.0);
        let x = self.x[i] + (self.x[i + 1] - self.x[i]) * w;
        UMotion([x.max(0.0).sqrt(), self.ddu_on(i), 0.0, 0.0, 0.0])
    }

    fn rest_exponent(&self) -> f64 {
        2.0
    }
}
