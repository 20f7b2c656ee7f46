//! The simulation report (JSON version 1, documented in the module docs of `simulate`) and
//! the running statistics that fill it in one pass.

use super::controller::Notch;
use super::tuning::Tuned;
use crate::stage::ControlKind;
use serde::Serialize;

/// JSON format version of [`SimReport`].
pub const REPORT_VERSION: u32 = 1;

/// A running peak of a non-negative quantity and when it happened.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Peak {
    /// The peak value (units of the quantity).
    pub value: f64,
    /// Time of the peak (s).
    pub at_s: f64,
}

impl Peak {
    /// Takes `value` at `t_s` (s) if it is larger (or NaN, so a NaN is never hidden).
    pub(crate) fn add(&mut self, value: f64, t_s: f64) {
        if value > self.value || value.is_nan() {
            *self = Peak { value, at_s: t_s };
        }
    }
}

/// A running root mean square.
#[derive(Debug, Clone, Copy, Default)]
pub struct Rms {
    sum_sq: f64,
    count: u64,
}

impl Rms {
    /// Takes one value.
    pub(crate) fn add(&mut self, value: f64) {
        self.sum_sq += value * value;
        self.count += 1;
    }
    /// The RMS of the values so far (0 when none).
    pub(crate) fn value(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            (self.sum_sq / self.count as f64).sqrt()
        }
    }
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimReport {
    /// JSON format version ([`REPORT_VERSION`]).
    pub version: u32,
    /// Setpoint rows read.
    pub samples: u64,
    /// Servo period of the setpoints (s).
    pub period_s: f64,
    /// t_N − t₀ of the setpoints.
    pub duration_s: f64,
    /// Stage length unit symbol (e.g. `um`).
    pub units: String,
    /// Per-axis plant, controller and tracking results.
    pub axes: Vec<AxisReport>,
    /// Contour error over the setpoints.
    pub contour: ContourReport,
    /// Residual vibration after the last setpoint.
    pub residual: ResidualReport,
    /// `--max-contour-error`, when given.
    pub max_contour_error: Option<f64>,
    /// False when the peak contour error exceeds `max_contour_error` (exit code 1).
    pub ok: bool,
    /// Warnings for the user (e.g. a low phase margin).
    pub warnings: Vec<String>,
}

/// One axis: its plant, its controller and how it tracked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxisReport {
    /// Axis name (`x`, `y`, `z`).
    pub axis: String,
    /// The plant's modes.
    pub plant: PlantReport,
    /// The controller that ran and its loop margins.
    pub controller: ControllerReport,
    /// Largest |r_k − y_k| (stage units) and when.
    pub peak_following_error: Peak,
    /// RMS of r_k − y_k over the setpoints (stage units).
    pub rms_following_error: f64,
    /// Largest delivered force (N) and when.
    pub peak_force_n: Peak,
    /// Largest demand over the envelope: F/F_max, or 1 + |F|/F_max for a pull (> 1 means
    /// the force was clipped).
    pub peak_force_utilisation: Peak,
    /// Periods in which the demand was clipped by the envelope.
    pub saturated_samples: u64,
}

/// The plant's modes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlantReport {
    /// First (piezo) mode frequency (Hz).
    pub first_mode_hz: f64,
    /// Damping ratio ζ of the first mode.
    pub first_mode_damping_ratio: f64,
    /// Second mode frequency (Hz), when configured.
    pub second_mode_hz: Option<f64>,
    /// Damping ratio ζ of the second mode, when configured.
    pub second_mode_damping_ratio: Option<f64>,
}

/// The controller that ran, and the margins of its sampled loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerReport {
    /// Controller structure.
    pub kind: ControlKind,
    /// Proportional gain (N/m).
    pub kp_n_per_m: f64,
    /// Integral gain (N/(m·s)).
    pub ki_n_per_m_s: f64,
    /// Derivative gain (N·s/m).
    pub kd_n_s_per_m: f64,
    /// Derivative filter corner ω_f/2π (Hz).
    pub derivative_filter_hz: f64,
    /// The notch, when the controller has one.
    pub notch: Option<Notch>,
    /// True when model feedforward was on.
    pub feedforward: bool,
    /// Scale of the feedforward m·a + c·v part.
    pub feedforward_gain: f64,
    /// Sensor noise, RMS (stage units; 0 = off).
    pub noise_rms: f64,
    /// The crossover the tuning aimed at (Hz).
    pub target_crossover_hz: f64,
    /// Highest open-loop crossover |L| = 1 (Hz); `None` when |L| never crosses 1.
    pub crossover_hz: Option<f64>,
    /// Least phase margin over the crossovers (degrees).
    pub phase_margin_deg: Option<f64>,
    /// Least gain margin over the phase crossings above the crossover (dB).
    pub gain_margin_db: Option<f64>,
    /// Largest |pole| of the closed loop (< 1: stable).
    pub spectral_radius: f64,
    /// True when the sampled closed loop is stable.
    pub stable: bool,
}

impl ControllerReport {
    /// The report row of a tuned controller and its feedforward/noise settings.
    pub(crate) fn new(
        kind: ControlKind,
        tuned: &Tuned,
        feedforward: bool,
        feedforward_gain: f64,
        noise_rms: f64,
    ) -> Self {
        let (g, m) = (&tuned.gains, &tuned.margins);
        ControllerReport {
            kind,
            kp_n_per_m: g.kp_n_per_m,
            ki_n_per_m_s: g.ki_n_per_m_s,
            kd_n_s_per_m: g.kd_n_s_per_m,
            derivative_filter_hz: g.derivative_filter_hz,
            notch: g.notch,
            feedforward,
            feedforward_gain,
            noise_rms,
            target_crossover_hz: tuned.target_crossover_hz,
            crossover_hz: m.crossover_hz,
            phase_margin_deg: m.phase_margin_deg,
            gain_margin_db: m.gain_margin_db,
            spectral_radius: m.spectral_radius,
            stable: m.stable,
        }
    }
}

/// Contour error over the setpoints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContourReport {
    /// "program" (distance from the programmed path) or "setpoints" (from their polyline).
    pub reference: String,
    /// Peak contour error (stage units).
    pub peak: f64,
    /// Time of the peak (s).
    pub peak_at_s: f64,
    /// The setpoint and the simulated position at the peak.
    pub peak_commanded: [f64; 3],
    /// Simulated position at the peak (stage units).
    pub peak_simulated: [f64; 3],
    /// RMS contour error over the setpoints (stage units).
    pub rms: f64,
    /// With `--near`: the peak contour error close to a point (a corner), settling included.
    pub near: Option<NearReport>,
}

/// The contour error where the setpoint or the simulated position is within `radius` of
/// `point` (samples after the last setpoint included).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NearReport {
    /// Centre of the region (stage units).
    pub point: [f64; 3],
    /// Radius of the region (stage units).
    pub radius: f64,
    /// Periods whose setpoint or simulated position is within the region (0: nothing near,
    /// `peak` and `peak_at_s` are then null).
    pub samples: u64,
    /// Peak contour error within the region (stage units).
    pub peak: Option<f64>,
    /// Time of that peak (s).
    pub peak_at_s: Option<f64>,
    /// Smallest distance of a setpoint or simulated position from `point` (stage units).
    pub closest: f64,
}

impl NearReport {
    /// The region around `point`, nothing seen yet.
    pub(crate) fn new(point: [f64; 3], radius: f64) -> NearReport {
        NearReport {
            point,
            radius,
            samples: 0,
            peak: None,
            peak_at_s: None,
            closest: f64::INFINITY,
        }
    }

    /// Takes one period's contour error (stage units) at `t_s` (s) if a position is near `point`.
    pub(crate) fn add(&mut self, commanded: [f64; 3], simulated: [f64; 3], contour: f64, t_s: f64) {
        let p = nalgebra::Vector3::from(self.point);
        let distance = |x: [f64; 3]| (nalgebra::Vector3::from(x) - p).norm();
        let closest = distance(commanded).min(distance(simulated));
        self.closest = self.closest.min(closest);
        if closest > self.radius {
            return;
        }
        self.samples += 1;
        if self.peak.is_none_or(|peak| contour > peak) {
            self.peak = Some(contour);
            self.peak_at_s = Some(t_s);
        }
    }

    /// The summary line.
    fn line(&self, u: &str) -> String {
        let [x, y, z] = self.point;
        match (self.peak, self.peak_at_s) {
            (Some(peak), Some(at)) => format!(
                "contour error within {} {u} of ({x}, {y}, {z}): peak {peak:.6} {u} at {at:.6} \
                 s over {} periods\n",
                self.radius, self.samples
            ),
            _ => format!(
                "contour error within {} {u} of ({x}, {y}, {z}): no sample is near (the \
                 closest setpoint or simulated position is {:.6} {u} away)\n",
                self.radius, self.closest
            ),
        }
    }
}

/// Residual vibration after the last setpoint, the last setpoint held.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResidualReport {
    /// Simulated time after the last setpoint (s).
    pub window_s: f64,
    /// Settling band on |r_N − y| (stage units).
    pub band: f64,
    /// Largest |r_N − y| after the last setpoint.
    pub peak: f64,
    /// Time after the last setpoint from which |r_N − y| stays within the band; `None` when
    /// it is still outside at the end of the window.
    pub settle_time_s: Option<f64>,
}

impl SimReport {
    /// The human-readable summary (stderr of `nanofeed simulate`).
    pub fn table(&self) -> String {
        let u = &self.units;
        let mut s = format!(
            "{} samples, {:.6} s at {} Hz\n",
            self.samples,
            self.duration_s,
            1.0 / self.period_s
        );
        for a in &self.axes {
            let c = &a.controller;
            s += &format!(
                "axis {}: plant {:.1} Hz ζ {:.4}; {:?} crossover {} Hz, PM {}°, GM {} dB{}{}\n",
                a.axis,
                a.plant.first_mode_hz,
                a.plant.first_mode_damping_ratio,
                c.kind,
                opt(c.crossover_hz, 0),
                opt(c.phase_margin_deg, 1),
                opt(c.gain_margin_db, 1),
                if c.feedforward { ", feedforward" } else { "" },
                if c.stable { "" } else { ", UNSTABLE" },
            );
            s += &format!(
                "  following error peak {:.6} {u} at {:.6} s, rms {:.6} {u}; \
                 force peak {:.3} N, utilisation {:.4}, {} saturated periods\n",
                a.peak_following_error.value,
                a.peak_following_error.at_s,
                a.rms_following_error,
                a.peak_force_n.value,
                a.peak_force_utilisation.value,
                a.saturated_samples,
            );
        }
        let c = &self.contour;
        s += &format!(
            "contour error (from the {}) peak {:.6} {u} at {:.6} s near ({:.4}, {:.4}, {:.4}), \
             rms {:.6} {u}\n",
            c.reference,
            c.peak,
            c.peak_at_s,
            c.peak_commanded[0],
            c.peak_commanded[1],
            c.peak_commanded[2],
            c.rms
        );
        if let Some(n) = &c.near {
            s += &n.line(u);
        }
        let r = &self.residual;
        s += &format!(
            "residual after the last setpoint: peak {:.6} {u}, {}\n",
            r.peak,
            match r.settle_time_s {
                Some(t) => format!("within {} {u} after {:.6} s", r.band, t),
                None => format!("not within {} {u} after {} s", r.band, r.window_s),
            }
        );
        if let Some(max) = self.max_contour_error {
            s += &format!(
                "max contour error {max} {u}: {} (peak {:.6} {u} at {:.6} s)\n",
                if self.ok { "ok" } else { "EXCEEDED" },
                c.peak,
                c.peak_at_s
            );
        }
        s
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}
