//! Model feedforward of the planned motion, from the setpoints themselves.
//!
//! The force is held over [t_k, t_k + T), so the best single value is the mean of the force the
//! model needs over that period, F = g·(m·a + c·v) + k·δ + F_p, which its value at the midpoint
//! t_k + T/2 gives to O(T²). From the setpoints r_{k−1} … r_{k+2} (central differences around
//! the midpoint, exact for cubics in t):
//!
//!   a = (r_{k+2} − r_{k+1} − r_k + r_{k−1}) / 2T²,  v = (r_{k+1} − r_k) / T,
//!   δ = (r_k + r_{k+1})/2 − x_r
//!
//! (all in metres: stage units × metres per unit). g = `feedforward_gain` (1 = the exact
//! first-mode model; a second mode is not inverted). Only files' positions are used, so any
//! setpoint file works, and the look-ahead is two samples (a real controller reads its
//! trajectory buffer the same way).

/// The model the feedforward inverts (the first mode in SI, from `[axes.*.piezo]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeedforwardModel {
    /// Moving mass m (kg).
    pub mass_kg: f64,
    /// Damping c (N·s/m).
    pub damping_n_s_per_m: f64,
    /// Flexure stiffness k (N/m).
    pub stiffness_n_per_m: f64,
    /// Preload force F_p (N).
    pub preload_n: f64,
    /// Scale of the m·a + c·v part.
    pub gain: f64,
}

impl FeedforwardModel {
    /// The static part k·δ + F_p at extension δ (m).
    pub fn static_n(&self, extension_m: f64) -> f64 {
        self.stiffness_n_per_m * extension_m + self.preload_n
    }

    /// The force over the period from t_k; `window` = extensions δ (m) at k−1, k, k+1, k+2.
    pub fn force_n(&self, window: [f64; 4], period_s: f64) -> f64 {
        let [rm, r0, r1, r2] = window;
        let a = (r2 - r1 - r0 + rm) / (2.0 * period_s * period_s);
        let v = (r1 - r0) / period_s;
        let mid = 0.5 * (r0 + r1);
        self.gain * (self.mass_kg * a + self.damping_n_s_per_m * v) + self.static_n(mid)
    }
}
