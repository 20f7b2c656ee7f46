//! `nanofeed simulate`: predict how the stage tracks a setpoint file — following error per
//! axis, contour error, residual vibration after the last setpoint and actuator force — by
//! simulating, at the servo rate, each axis's closed loop on a model of its flexure.
//!
//! Steps, one file each:
//! - `plant`: per axis, δ = Σ qᵢ with q̈ᵢ + 2ζᵢωᵢq̇ᵢ + ωᵢ²qᵢ = bᵢ·(F − F_p); the first mode from
//!   `[axes.*.piezo]` (m·δ̈ + c·δ̇ + k·δ = F − F_p), an optional second mode (`second_mode_*`);
//! - `zoh`: exact zero-order-hold discretisation, exp([[A, B], [0, 0]]·T) = [[Φ, Γ], [0, 1]];
//! - `controller`: notch (optional) then PID, Tustin-discretised, anti-windup;
//! - `tuning`: default gains from the sampled plant (PID crossover 2.5·f₁ capped at f_s/20;
//!   PI + notch at f₁/5), `loop_analysis`: closed-loop poles, crossover, phase and gain
//!   margins of the sampled loop (reported for what runs);
//! - `feedforward`: g·(m·a + c·v) + k·δ + F_p at the period's midpoint from the setpoints;
//! - `noise`: seeded Gaussian sensor noise (off by default);
//! - `servo`: one axis, one period: sense, control, clip at the piezo envelope
//!   0 ≤ F ≤ F_b·(1 − δ/δ_f) at the true extension, advance the plant;
//! - `contour`: distance from the programmed path (`--program`) or the setpoint polyline;
//! - `run`: the streaming loop and the settling phase; `report`: the JSON report.
//!
//! Preconditions: every present axis has `[axes.*.piezo]` (the plant's mass, stiffness and
//! damping); the file's samples are at the stage's servo period (as `nanofeed check` demands).
//! Limits: linear plant without hysteresis, creep or cross-coupling; no computation delay;
//! errors are read at the samples (not between them).
//!
//! # Report (`--report FILE.json`, version 1, stable: keys are only ever added)
//!
//! ```text
//! version                      1
//! samples, period_s, duration_s, units
//! axes[]: axis                 "x" | "y" | "z"
//!   plant: first_mode_hz, first_mode_damping_ratio, second_mode_hz|null,
//!          second_mode_damping_ratio|null
//!   controller: kind ("pid" | "pi_notch"), kp_n_per_m, ki_n_per_m_s, kd_n_s_per_m,
//!          derivative_filter_hz, notch (null | {hz, zero_damping_ratio, pole_damping_ratio}),
//!          feedforward, feedforward_gain, noise_rms, target_crossover_hz,
//!          crossover_hz|null, phase_margin_deg|null, gain_margin_db|null,
//!          spectral_radius, stable
//!   peak_following_error {value, at_s}, rms_following_error     (stage units)
//!   peak_force_n {value, at_s}, peak_force_utilisation {value, at_s}, saturated_samples
//! contour: reference ("program" | "setpoints"), peak, peak_at_s, peak_commanded [x, y, z],
//!          peak_simulated [x, y, z], rms                          (stage units)
//!          near: null | {point [x, y, z], radius, samples, peak|null, peak_at_s|null,
//!                 closest}  (`--near`; samples 0 = nothing within the radius)
//! residual: window_s, band, peak, settle_time_s|null
//! max_contour_error|null, ok, warnings[]
//! ```

mod contour;
pub mod controller;
pub mod feedforward;
pub mod loop_analysis;
pub mod noise;
pub mod plant;
pub mod report;
mod run;
pub mod servo;
pub mod tuning;
pub mod zoh;

pub use report::SimReport;
pub use run::{SampleRecord, simulate};

use crate::check::CheckError;

/// How long and against what the simulation runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Simulated time after the last setpoint, the last setpoint held (s).
    pub settle_s: f64,
    /// Settling band on the residual |r_N − y| (stage units).
    pub settle_band: f64,
    /// Peak contour error above which the report is not ok (stage units).
    pub max_contour_error: Option<f64>,
    /// `(point, radius)`: also report the peak contour error near this point (stage units).
    pub near: Option<([f64; 3], f64)>,
}

/// Why a simulation could not run (exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The setpoints could not be read (the `check` reader's errors).
    #[error(transparent)]
    Input(#[from] CheckError),
    #[error("{0}: no samples")]
    /// The setpoint file has no rows (its name).
    Empty(String),
    #[error("{0}")]
    /// The file's period or a sample's time does not match the stage's servo period (message).
    Period(String),
    #[error(
        "axis {0} has no [axes.{0}.piezo] table: simulate needs its moving mass, flexure \
         stiffness and damping"
    )]
    /// An axis without a `[axes.*.piezo]` table (its name).
    NoPlant(String),
    #[error("{0}")]
    /// An option outside its range (message).
    Options(String),
    #[error("writing the samples failed: {0}")]
    /// Writing the per-sample trace failed.
    Io(#[from] std::io::Error),
}
