//! The piezo actuator force envelope of one axis.
//!
//! Model (one preloaded piezo stack per axis pushing the carriage against its flexure guide,
//! the usual construction of flexure nanopositioners; Bharathi & Dong 2014 derive the
//! trajectory constraint from it):
//!
//! - Extension of the stack: δ = (x − x_r)·s ≥ 0, with x the axis position (stage units),
//!   x_r = `retracted_at` the position where the stack is fully retracted (defaults to the
//!   travel minimum) and s metres per stage unit.
//! - Force the stack must deliver (Newton's law on the carriage):
//!   F = m·a + c·v + k·δ + F_p
//!   with m the moving mass, c the damping, k the flexure stiffness, F_p the preload (the
//!   flexure's force on the stack at δ = 0), a and v in SI (m/s², m/s).
//! - What the stack can deliver at extension δ: a stack is a stiff spring with a
//!   voltage-controlled free length, so at full voltage its force falls linearly from the
//!   blocked force F_b at δ = 0 to zero at the free stroke δ_f (the load line of every piezo
//!   stack datasheet, e.g. PI's "blocked force / nominal displacement" curves):
//!   F_max(δ) = F_b·(1 − δ/δ_f).
//! - Push-only: a stack must stay in compression (tension delaminates it) and zero voltage gives
//!   zero extra force, so the lower bound is 0. Retraction is driven by the flexure and the
//!   preload alone. The envelope is therefore 0 ≤ F ≤ F_b·(1 − δ/δ_f).
//!
//! An optional second structural mode ([`SecondMode`]) only matters to `nanofeed simulate`.
//!
//! A push-pull pair of stacks would give a symmetric envelope |F| ≤ …; it is not modelled:
//! single preloaded stacks are what 100 µm flexure stages use.

use serde::Serialize;

/// Piezo stack and flexure parameters of one axis (SI units in the key names).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Piezo {
    /// Moving mass m (kg): carriage, payload and the stack's effective share.
    pub moving_mass_kg: f64,
    /// Flexure (return spring) stiffness k (N/m).
    pub flexure_stiffness_n_per_m: f64,
    /// Viscous damping c (N·s/m).
    pub damping_n_s_per_m: f64,
    /// Blocked force F_b of the stack at full voltage (N).
    pub blocked_force_n: f64,
    /// Free stroke δ_f of the stack at full voltage (µm).
    pub free_stroke_um: f64,
    /// Flexure preload F_p on the stack at zero extension (N).
    pub preload_n: f64,
    /// Axis position (stage units) where the stack is fully retracted (δ = 0).
    pub retracted_at: f64,
    /// Optional second, higher structural mode (for `nanofeed simulate`).
    pub second_mode: Option<SecondMode>,
}

/// A second structural mode seen by the position sensor, added to the flexure mode:
/// q̈ + 2ζ₂ω₂q̇ + ω₂²q = g₂·F/m, sensed position δ + q (keys `second_mode_hz`,
/// `second_mode_damping_ratio`, `second_mode_gain` of `[axes.*.piezo]`). The gain g₂ is the
/// mode's share of the high-frequency compliance relative to the moving mass (negative when
/// the mode moves against the carriage, as for a sensor on a non-collocated point).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SecondMode {
    /// Natural frequency ω₂/2π (Hz).
    pub frequency_hz: f64,
    /// Modal damping ratio ζ₂ (default 0.01).
    pub damping_ratio: f64,
    /// Participation g₂ (dimensionless, non-zero).
    pub gain: f64,
}

/// Metres per micrometre.
const M_PER_UM: f64 = 1e-6;

impl Piezo {
    /// Stack extension δ (m) at axis position `x` (stage units).
    pub(crate) fn extension_m(&self, x: f64, metres_per_unit: f64) -> f64 {
        (x - self.retracted_at) * metres_per_unit
    }

    /// Largest push F_b·(1 − δ/δ_f) (N) at extension δ (m); negative beyond the free stroke.
    pub(crate) fn max_push_n(&self, extension_m: f64) -> f64 {
        self.blocked_force_n * (1.0 - extension_m / (self.free_stroke_um * M_PER_UM))
    }

    /// The force the motion needs, F = m·a + c·v + k·δ + F_p (N), with position, velocity and
    /// acceleration in stage units.
    pub fn required_force_n(&self, x: f64, v: f64, a: f64, metres_per_unit: f64) -> f64 {
        self.static_force_n(x, metres_per_unit)
            + (self.moving_mass_kg * a + self.damping_n_s_per_m * v) * metres_per_unit
    }

    /// Force to hold position x at rest: k·δ + F_p (N).
    pub(crate) fn static_force_n(&self, x: f64, metres_per_unit: f64) -> f64 {
        self.flexure_stiffness_n_per_m * self.extension_m(x, metres_per_unit) + self.preload_n
    }

    /// The admissible force interval [0, F_max(δ)] at position x (empty when F_max < 0).
    pub fn envelope_n(&self, x: f64, metres_per_unit: f64) -> (f64, f64) {
        (0.0, self.max_push_n(self.extension_m(x, metres_per_unit)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn stack() -> Piezo {
        Piezo {
            moving_mass_kg: 0.2,
            flexure_stiffness_n_per_m: 1.0e6,
            damping_n_s_per_m: 20.0,
            blocked_force_n: 1000.0,
            free_stroke_um: 120.0,
            preload_n: 10.0,
            retracted_at: 0.0,
            second_mode: None,
        }
    }

    #[test]
    fn load_line_falls_linearly_to_zero_at_free_stroke() {
        let p = stack();
        let um = 1e-6;
        let table = [(0.0, 1000.0), (60.0, 500.0), (120.0, 0.0), (30.0, 750.0)];
        for (x_um, want) in table {
            assert_relative_eq!(p.envelope_n(x_um, um).1, want, epsilon = 1e-9);
        }
    }

    #[test]
    fn required_force_is_newton_plus_spring_plus_preload() {
        let p = stack();
        let um = 1e-6;
        // x = 50 µm, v = 2000 µm/s, a = 1e6 µm/s² = 1 m/s².
        let f = p.required_force_n(50.0, 2000.0, 1.0e6, um);
        // 0.2·1 + 20·0.002 + 1e6·50e-6 + 10 = 0.2 + 0.04 + 50 + 10.
        assert_relative_eq!(f, 60.24, max_relative = 1e-12);
        // The same motion in millimetres.
        let f_mm = p.required_force_n(0.05, 2.0, 1.0e3, 1e-3);
        assert_relative_eq!(f_mm, 60.24, max_relative = 1e-12);
    }
}
