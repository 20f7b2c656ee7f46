//! The plant of one axis: the flexure-guided carriage, optionally a second structural mode.
//!
//! State: the stack extension δ (m, from `retracted_at`) is the sum of modal coordinates,
//! δ = Σ qᵢ, each mode a damped oscillator driven by the net force F − F_p (N):
//!
//!   q̈ᵢ + 2ζᵢωᵢ q̇ᵢ + ωᵢ² qᵢ = bᵢ·(F − F_p)
//!
//! - first mode, from `[axes.*.piezo]`: m·δ̈ + c·δ̇ + k·δ = F − F_p, so ω₁² = k/m,
//!   2ζ₁ω₁ = c/m, b₁ = 1/m (the same Newton's law as the envelope constraint);
//! - optional second mode (`second_mode_*`): ω₂ = 2π·f₂, ζ₂, b₂ = g₂/m.
//!
//! Limits: linear (no hysteresis or creep of the stack), one input per axis (no cross-axis
//! coupling), and the position sensor reads δ exactly (plus optional noise).

use crate::stage::Piezo;

/// One modal oscillator q̈ = −ω²·q − 2ζω·q̇ + b·u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// ω² (rad²/s²); 0 for a free mass.
    pub omega_sq: f64,
    /// 2ζω (1/s).
    pub damping_rate_per_s: f64,
    /// b (m/(N·s²)) = participation / mass.
    pub input_gain: f64,
}

impl Mode {
    /// A mass–spring–damper m·q̈ + c·q̇ + k·q = u.
    pub fn mass_spring_damper(
        mass_kg: f64,
        stiffness_n_per_m: f64,
        damping_n_s_per_m: f64,
    ) -> Mode {
        Mode {
            omega_sq: stiffness_n_per_m / mass_kg,
            damping_rate_per_s: damping_n_s_per_m / mass_kg,
            input_gain: 1.0 / mass_kg,
        }
    }

    /// Natural frequency ω/2π (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.omega_sq.sqrt() / std::f64::consts::TAU
    }

    /// Damping ratio ζ = 2ζω / (2ω) (infinite for a free mass).
    pub fn damping_ratio(&self) -> f64 {
        self.damping_rate_per_s / (2.0 * self.omega_sq.sqrt())
    }
}

/// The linear plant: modes summed at the sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    /// The modes, summed at the sensor.
    pub modes: Vec<Mode>,
}

impl Plant {
    /// The plant of a piezo axis (first mode from m, k, c; second mode when configured).
    pub fn from_piezo(p: &Piezo) -> Plant {
        let mut modes = vec![Mode::mass_spring_damper(
            p.moving_mass_kg,
            p.flexure_stiffness_n_per_m,
            p.damping_n_s_per_m,
        )];
        if let Some(m2) = &p.second_mode {
            let omega = std::f64::consts::TAU * m2.frequency_hz;
            modes.push(Mode {
                omega_sq: omega * omega,
                damping_rate_per_s: 2.0 * m2.damping_ratio * omega,
                input_gain: m2.gain / p.moving_mass_kg,
            });
        }
        Plant { modes }
    }

    /// The net force that holds δ at rest and each mode's rest coordinate, or `None` when a
    /// mode is a free mass (any position is at rest with zero force: the first free mode
    /// carries δ).
    pub fn rest(&self, extension_m: f64) -> (f64, Vec<f64>) {
        if let Some(free) = self.modes.iter().position(|m| m.omega_sq == 0.0) {
            let mut q = vec![0.0; self.modes.len()];
            q[free] = extension_m;
            return (0.0, q);
        }
        let compliance: f64 = self.modes.iter().map(|m| m.input_gain / m.omega_sq).sum();
        let force = extension_m / compliance;
        let q = self
            .modes
            .iter()
            .map(|m| m.input_gain * force / m.omega_sq)
            .collect();
        (force, q)
    }
}
