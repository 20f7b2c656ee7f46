//! Exact zero-order-hold discretisation of a mode (the force is held over each servo period).
//!
//! For ẋ = A·x + B·u with u constant on [t_k, t_k + T):
//!
//!   x_{k+1} = Φ·x_k + Γ·u_k,   Φ = e^{AT},   Γ = ∫₀ᵀ e^{Aτ} dτ · B
//!
//! both read from one matrix exponential (Van Loan):
//!
//!   exp([[A, B], [0, 0]]·T) = [[Φ, Γ], [0, 1]]
//!
//! (nalgebra's Padé exponential with scaling and squaring). This is exact at the samples for
//! any T, unlike Euler's x_{k+1} = x_k + T·(A·x_k + B·u_k), which is unstable for an undamped
//! oscillator at every T. With A = [[0, 1], [−ω², −2ζω]], B = [0, b] the sampled transfer
//! function from u to q is P(z) = (Γ₁·z + Φ₁₂Γ₂ − Φ₂₂Γ₁) / (z² − tr Φ·z + det Φ).

use super::plant::Mode;
use nalgebra::{Matrix2, Matrix3, Vector2};

/// A mode sampled at period T: q_{k+1} = Φ·q_k + Γ·u_k, state (q, q̇).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteMode {
    /// State transition Φ = e^{AT}.
    pub phi: Matrix2<f64>,
    /// Held-input gain Γ = ∫₀ᵀ e^{Aτ} dτ · B.
    pub gamma: Vector2<f64>,
}

impl DiscreteMode {
    /// The exact ZOH discretisation of `mode` at period `period_s`.
    pub fn new(mode: &Mode, period_s: f64) -> DiscreteMode {
        #[rustfmt::skip]
        let m = Matrix3::new(
            0.0, 1.0, 0.0,
            -mode.omega_sq, -mode.damping_rate_per_s, mode.input_gain,
            0.0, 0.0, 0.0,
        ) * period_s;
        let e = m.exp();
        DiscreteMode {
            phi: e.fixed_view::<2, 2>(0, 0).into_owned(),
            gamma: e.fixed_view::<2, 1>(0, 2).into_owned(),
        }
    }

    /// One period with the input held at `u`.
    pub fn step(&self, state: Vector2<f64>, u: f64) -> Vector2<f64> {
        self.phi * state + self.gamma * u
    }

    /// P(z) as (numerator, denominator), coefficients in ascending powers of z.
    pub fn transfer_function(&self) -> (Vec<f64>, Vec<f64>) {
        let (p, g) = (&self.phi, &self.gamma);
        let num = vec![p[(0, 1)] * g[1] - p[(1, 1)] * g[0], g[0]];
        let den = vec![p.determinant(), -p.trace(), 1.0];
        (num, den)
    }
}
