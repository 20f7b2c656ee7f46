//! The servo controller of one axis, as `nanofeed simulate` models it (`[axes.*.control]`).
//!
//! Every key is optional; an axis without the table gets the default controller tuned from its
//! plant (see `simulate::tuning`). Gains are in SI on the stack extension (N per metre of
//! position error), so a stage file in nm, µm or mm uses the same numbers.
//!
//! ```toml
//! [axes.x.control]
//! kind = "pid"                  # "pid" (default) | "pi_notch"
//! bandwidth_hz = 1000.0         # target loop crossover of the default tuning
//! kp_n_per_m = 2.0e6            # proportional gain, ≥ 0 (overrides the tuning)
//! ki_n_per_m_s = 1.0e9          # integral gain, ≥ 0
//! kd_n_s_per_m = 800.0          # derivative gain, ≥ 0
//! derivative_filter_hz = 4000.0 # first-order roll-off of the derivative, > 0
//! notch_hz = 411.0              # pi_notch: notch centre (default the plant's first mode)
//! notch_damping_ratio = 0.5     # pi_notch: damping ratio of the notch's poles, > 0
//! feedforward = true            # model feedforward m·a + c·v + k·δ + F_p (default false)
//! feedforward_gain = 1.0        # scale of the m·a + c·v part (model error), ≥ 0
//! noise_rms = 0.0               # position sensor noise, stage units RMS, ≥ 0 (default 0)
//! noise_seed = 1                # seed of the noise generator (integer ≥ 0)
//! ```

use serde::Serialize;

/// The structure of the feedback law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ControlKind {
    /// kp + ki/s + kd·s/(1 + s/ω_f): crossover above the first resonance (the "mass line").
    #[default]
    Pid,
    /// (kp + ki/s)·notch: crossover below the first resonance, the resonance notched out.
    PiNotch,
}

/// `[axes.*.control]`: what is set explicitly; `None` means "from the default tuning".
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Control {
    /// Controller structure.
    pub kind: ControlKind,
    /// Target open-loop crossover (Hz) for the tuned gains.
    pub bandwidth_hz: Option<f64>,
    /// Proportional gain (N/m).
    pub kp_n_per_m: Option<f64>,
    /// Integral gain (N/(m·s)).
    pub ki_n_per_m_s: Option<f64>,
    /// Derivative gain (N·s/m).
    pub kd_n_s_per_m: Option<f64>,
    /// Corner of the derivative's first-order low-pass (Hz).
    pub derivative_filter_hz: Option<f64>,
    /// Notch centre (Hz), `pi_notch` only.
    pub notch_hz: Option<f64>,
    /// Damping ratio of the notch's poles (its width), `pi_notch` only.
    pub notch_damping_ratio: Option<f64>,
    /// Model feedforward of the planned acceleration, velocity and position.
    pub feedforward: bool,
    /// Scale of the feedforward's m·a + c·v (1 = exact model).
    pub feedforward_gain: f64,
    /// Sensor noise, RMS in stage units (0 = off).
    pub noise_rms: f64,
    /// Seed of the sensor noise.
    pub noise_seed: u64,
}

impl Control {
    /// The default controller: PID, tuned from the plant, no feedforward, no noise.
    pub fn default_for_plant() -> Control {
        Control {
            kind: ControlKind::Pid,
            bandwidth_hz: None,
            kp_n_per_m: None,
            ki_n_per_m_s: None,
            kd_n_s_per_m: None,
            derivative_filter_hz: None,
            notch_hz: None,
            notch_damping_ratio: None,
            feedforward: false,
            feedforward_gain: 1.0,
            noise_rms: 0.0,
            noise_seed: 1,
        }
    }
}

/// The same as [`Control::default_for_plant`] (an exact feedforward gain of 1).
impl Default for Control {
    fn default() -> Control {
        Control::default_for_plant()
    }
}

/// `[axes.*.control]` as written.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawControl {
    kind: Option<toml::Spanned<String>>,
    bandwidth_hz: Option<toml::Spanned<f64>>,
    kp_n_per_m: Option<toml::Spanned<f64>>,
    ki_n_per_m_s: Option<toml::Spanned<f64>>,
    kd_n_s_per_m: Option<toml::Spanned<f64>>,
    derivative_filter_hz: Option<toml::Spanned<f64>>,
    notch_hz: Option<toml::Spanned<f64>>,
    notch_damping_ratio: Option<toml::Spanned<f64>>,
    feedforward: Option<bool>,
    feedforward_gain: Option<toml::Spanned<f64>>,
    noise_rms: Option<toml::Spanned<f64>>,
    noise_seed: Option<toml::Spanned<i64>>,
}

/// Validates `[axes.<axis>.control]`; every error names and locates its key.
pub(super) fn parse_control(
    ctx: &super::toml::Ctx,
    axis: &str,
    r: &RawControl,
) -> Result<Control, super::StageError> {
    let key = |k: &str| format!("axes.{axis}.control.{k}");
    let kind = match &r.kind {
        None => ControlKind::Pid,
        Some(k) => match k.get_ref().as_str() {
            "pid" => ControlKind::Pid,
            "pi_notch" => ControlKind::PiNotch,
            other => {
                return Err(ctx.error(
                    &key("kind"),
                    k.span(),
                    format!(
                        "{} must be \"pid\" or \"pi_notch\", got \"{other}\"",
                        key("kind")
                    ),
                    "unknown controller",
                ));
            }
        },
    };
    let gain = |k: &str, v: &Option<toml::Spanned<f64>>| {
        v.as_ref().map(|_| ctx.non_negative(&key(k), v)).transpose()
    };
    let noise_seed = match &r.noise_seed {
        None => 1,
        Some(s) => u64::try_from(*s.get_ref()).map_err(|_| {
            ctx.error(
                &key("noise_seed"),
                s.span(),
                format!("{} must be ≥ 0, got {}", key("noise_seed"), s.get_ref()),
                "expected an integer ≥ 0",
            )
        })?,
    };
    Ok(Control {
        kind,
        bandwidth_hz: ctx.optional_positive(&key("bandwidth_hz"), &r.bandwidth_hz)?,
        kp_n_per_m: gain("kp_n_per_m", &r.kp_n_per_m)?,
        ki_n_per_m_s: gain("ki_n_per_m_s", &r.ki_n_per_m_s)?,
        kd_n_s_per_m: gain("kd_n_s_per_m", &r.kd_n_s_per_m)?,
        derivative_filter_hz: ctx
            .optional_positive(&key("derivative_filter_hz"), &r.derivative_filter_hz)?,
        notch_hz: ctx.optional_positive(&key("notch_hz"), &r.notch_hz)?,
        notch_damping_ratio: ctx
            .optional_positive(&key("notch_damping_ratio"), &r.notch_damping_ratio)?,
        feedforward: r.feedforward.unwrap_or(false),
        feedforward_gain: match &r.feedforward_gain {
            None => 1.0,
            Some(_) => ctx.non_negative(&key("feedforward_gain"), &r.feedforward_gain)?,
        },
        noise_rms: ctx.non_negative(&key("noise_rms"), &r.noise_rms)?,
        noise_seed,
    })
}
