//! The default controller gains, tuned from the sampled plant (every explicit gain of
//! `[axes.*.control]` replaces the tuned one; the margins are then computed for what runs).
//!
//! `pid` (default): the loop crosses over at f_c above the first resonance, where the flexure
//! looks like its moving mass, with the textbook lead-lag shape in series form
//!
//!   C(s) = K·(1 + ω_i/s)·(1 + s/ω_z)/(1 + s/ω_p),  ω_z = ω_c/4, ω_p = 4ω_c, ω_i = ω_c/10,
//!
//! (≈ 62° of lead at ω_c, 6° lost to the integral), K set so that |C·P|(e^{jω_cT}) = 1 on
//! the exact sampled plant. In parallel form kp = K(1 + ω_i/ω_z) − ki/ω_p, ki = K·ω_i,
//! kd = K/ω_z − kp/ω_p, derivative filter ω_f = ω_p. Default f_c = min(2.5·f₁, f_s/20,
//! f₂/3): above the resonance it is suppressed by the loop, f_s/20 keeps the sampling delay
//! ω_cT/2 under 9°, and a second mode must stay well above the crossover. On the built-in stage
//! (f₁ = 411 Hz, ζ = 0.019, 20 kHz) this gives f_c = 1000 Hz, a 48.4° phase margin and a
//! 16.9 dB gain margin (measured on the sampled loop by `loop_analysis`, reported by
//! `simulate`); with `programs/stage-servo.toml`'s 2.5 kHz second mode, f_c = 833 Hz, 50.2°,
//! 18.5 dB.
//!
//! `pi_notch`: the usual commercial piezo loop, crossover below the resonance: a notch at f₁
//! whose zeros cancel the plant's poles (ζ_z = ζ₁) and whose poles are damped to ζ_p = 0.5,
//! then ki/s + kp with the PI zero at 5ω_c (kp = ki/(5ω_c)), ki set so that |L| = 1 at ω_c.
//! Default f_c = min(f₁/5, f₂/10): 82 Hz on the built-in stage, 88.8° phase margin, 24.3 dB
//! gain margin.

use super::controller::{Controller, Gains, Notch};
use super::loop_analysis::{LoopMargins, OpenLoop, sum_of_modes};
use super::plant::Plant;
use super::zoh::DiscreteMode;
use crate::stage::{Control, ControlKind};
use std::f64::consts::TAU;

/// PID: lead zero at ω_c/LEAD_RATIO, lead pole at LEAD_RATIO·ω_c.
const LEAD_RATIO: f64 = 4.0;
/// PID: integral corner at ω_c/INTEGRAL_RATIO.
const INTEGRAL_RATIO: f64 = 10.0;
/// PID: default crossover at this multiple of the first resonance …
const PID_OVER_RESONANCE: f64 = 2.5;
/// … and at most this fraction of the servo rate …
const PID_FRACTION_OF_RATE: f64 = 1.0 / 20.0;
/// … and of a second mode.
const PID_FRACTION_OF_MODE2: f64 = 1.0 / 3.0;
/// PI + notch: default crossover at this fraction of the first resonance …
const PI_FRACTION_OF_RESONANCE: f64 = 1.0 / 5.0;
/// … and of a second mode.
const PI_FRACTION_OF_MODE2: f64 = 1.0 / 10.0;
/// PI + notch: the PI zero at this multiple of ω_c.
const PI_ZERO_RATIO: f64 = 5.0;
/// Damping ratio of the notch's poles without `notch_damping_ratio`.
const NOTCH_POLE_DAMPING: f64 = 0.5;
/// The derivative filter stays below this fraction of the servo rate.
const FILTER_FRACTION_OF_RATE: f64 = 0.4;

/// Gains and the margins of the loop they make.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Tuned {
    /// The gains.
    pub gains: Gains,
    /// The crossover the tuning aimed at (Hz).
    pub target_crossover_hz: f64,
    /// The margins of the sampled loop these gains make.
    pub margins: LoopMargins,
}

/// Tunes `control` on `plant` sampled at `period_s`.
pub fn tune(plant: &Plant, control: &Control, period_s: f64) -> Tuned {
    let modes: Vec<DiscreteMode> = plant
        .modes
        .iter()
        .map(|m| DiscreteMode::new(m, period_s))
        .collect();
    let plant_tf = sum_of_modes(
        &modes
            .iter()
            .map(|m| m.transfer_function())
            .collect::<Vec<_>>(),
    );
    let f1 = plant.modes[0].frequency_hz();
    let f2 = plant
        .modes
        .get(1)
        .map_or(f64::INFINITY, |m| m.frequency_hz());
    let rate_hz = 1.0 / period_s;
    let (fc, unit) = match control.kind {
        ControlKind::Pid => {
            let fc = control.bandwidth_hz.unwrap_or(
                (PID_OVER_RESONANCE * f1)
                    .min(PID_FRACTION_OF_RATE * rate_hz)
                    .min(PID_FRACTION_OF_MODE2 * f2),
            );
            (fc, pid_shape(fc, rate_hz))
        }
        ControlKind::PiNotch => {
            let fc = control
                .bandwidth_hz
                .unwrap_or((PI_FRACTION_OF_RESONANCE * f1).min(PI_FRACTION_OF_MODE2 * f2));
            let notch = Notch {
                hz: control.notch_hz.unwrap_or(f1),
                zero_damping_ratio: plant.modes[0].damping_ratio().min(1.0),
                pole_damping_ratio: control.notch_damping_ratio.unwrap_or(NOTCH_POLE_DAMPING),
            };
            let wc = TAU * fc;
            let unit = Gains {
                kp_n_per_m: 1.0 / (PI_ZERO_RATIO * wc),
                ki_n_per_m_s: 1.0,
                kd_n_s_per_m: 0.0,
                derivative_filter_hz: FILTER_FRACTION_OF_RATE * rate_hz,
                notch: Some(notch),
            };
            (fc, unit)
        }
    };
    // Gains are linear in K: scale the unit shape so that |L| = 1 at the target crossover.
    let unit_loop = OpenLoop::new(
        Controller::new(unit, period_s, 0.0).transfer_function(),
        plant_tf.clone(),
    );
    let k = 1.0 / unit_loop.at_hz(fc, period_s).norm();
    let gains = Gains {
        kp_n_per_m: control.kp_n_per_m.unwrap_or(k * unit.kp_n_per_m),
        ki_n_per_m_s: control.ki_n_per_m_s.unwrap_or(k * unit.ki_n_per_m_s),
        kd_n_s_per_m: control.kd_n_s_per_m.unwrap_or(k * unit.kd_n_s_per_m),
        derivative_filter_hz: control
            .derivative_filter_hz
            .unwrap_or(unit.derivative_filter_hz),
        notch: unit.notch,
    };
    let margins = OpenLoop::new(
        Controller::new(gains, period_s, 0.0).transfer_function(),
        plant_tf,
    )
    .margins(period_s);
    Tuned {
        gains,
        target_crossover_hz: fc,
        margins,
    }
}

/// The PID shape for K = 1 at crossover `fc` (parallel form of the series lead-lag PID).
fn pid_shape(fc: f64, rate_hz: f64) -> Gains {
    let wc = TAU * fc;
    let (wz, wp, wi) = (wc / LEAD_RATIO, wc * LEAD_RATIO, wc / INTEGRAL_RATIO);
    let wp = wp.min(TAU * FILTER_FRACTION_OF_RATE * rate_hz);
    let ki = wi;
    let kp = 1.0 + wi / wz - ki / wp;
    let kd = 1.0 / wz - kp / wp;
    Gains {
        kp_n_per_m: kp,
        ki_n_per_m_s: ki,
        kd_n_s_per_m: kd,
        derivative_filter_hz: wp / TAU,
        notch: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stage::Stage;

    /// The loop analysis ends on any bandwidth (the stage file refuses these; the analysis
    /// must not depend on that): a loop of 1e-300 Hz made non-finite gains whose closed-loop
    /// poles the uncapped eigenvalue iteration never found. It is reported not stable.
    #[test]
    fn a_degenerate_bandwidth_ends_and_is_not_stable() {
        let stage = Stage::builtin_default();
        let piezo = stage.axes[0].as_ref().unwrap().piezo.as_ref().unwrap();
        let plant = Plant::from_piezo(piezo);
        for bandwidth_hz in [1e-300, 1e-200, 1e-310, 1e300, f64::NAN] {
            let control = Control {
                bandwidth_hz: Some(bandwidth_hz),
                ..Control::default_for_plant()
            };
            let tuned = tune(&plant, &control, stage.period_s());
            assert!(!tuned.margins.stable, "{bandwidth_hz}: {tuned:?}");
        }
    }

    #[test]
    fn the_default_tuning_is_stable() {
        let stage = Stage::builtin_default();
        let piezo = stage.axes[0].as_ref().unwrap().piezo.as_ref().unwrap();
        let tuned = tune(
            &Plant::from_piezo(piezo),
            &Control::default(),
            stage.period_s(),
        );
        assert!(tuned.margins.stable, "{tuned:?}");
        assert!(tuned.margins.spectral_radius < 1.0);
    }
}
