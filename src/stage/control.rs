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

/// Lowest frequency of a control key (Hz): the lowest frequency the loop analysis grids (a
/// loop slower than this takes longer than seconds to settle on a nanopositioner).
pub(crate) const MIN_CONTROL_HZ: f64 = 0.1;
/// Largest proportional gain (N/m): 1 kN, a large stack's blocked force, per nanometre of
/// error (10⁴ times the stiffest flexure).
pub(crate) const MAX_KP_N_PER_M: f64 = 1e12;
/// Largest integral gain (N/(m·s)): 1 kN per nanometre of error after a microsecond.
pub(crate) const MAX_KI_N_PER_M_S: f64 = 1e18;
/// Largest derivative gain (N·s/m): 1 kN per 10 µm/s of velocity error.
pub(crate) const MAX_KD_N_S_PER_M: f64 = 1e8;
/// Range of the notch's pole damping ratio.
pub(crate) const NOTCH_DAMPING_RANGE: std::ops::RangeInclusive<f64> = 1e-4..=10.0;
/// Largest feedforward gain (a model ten times off is not a model).
pub(crate) const MAX_FEEDFORWARD_GAIN: f64 = 10.0;

/// What the control section is checked against: the servo rate (frequencies below Nyquist)
/// and the axis's travel span (the sensor noise below it).
pub(super) struct ControlBounds {
    /// The stage's servo rate (Hz).
    pub(super) sample_rate_hz: f64,
    /// The axis's travel span (stage units).
    pub(super) travel_span: f64,
}

/// Validates `[axes.<axis>.control]`; every error names and locates its key. Every value must
/// lie in a physical range: a loop whose numbers overflow or underflow the loop analysis
/// (`bandwidth_hz = 1e-300`) is refused here, not simulated.
pub(super) fn parse_control(
    ctx: &super::toml::Ctx,
    axis: &str,
    r: &RawControl,
    bounds: &ControlBounds,
) -> Result<Control, super::StageError> {
    let key = |k: &str| format!("axes.{axis}.control.{k}");
    let kind = parse_kind(ctx, &key("kind"), r.kind.as_ref())?;
    let nyquist_hz = bounds.sample_rate_hz / 2.0;
    let hz = |k: &str, v: &Option<toml::Spanned<f64>>| {
        ctx.optional_in_range(
            &key(k),
            v,
            MIN_CONTROL_HZ..nyquist_hz,
            "below the Nyquist frequency",
        )
    };
    let gain = |k: &str, v: &Option<toml::Spanned<f64>>, max: f64| {
        ctx.optional_in_range(&key(k), v, 0.0..max, "")
    };
    if kind == ControlKind::Pid {
        refuse_notch_keys(ctx, &key, r)?;
    }
    let notch_damping_ratio = match &r.notch_damping_ratio {
        None => None,
        Some(v) => Some(ctx.in_range(&key("notch_damping_ratio"), v, NOTCH_DAMPING_RANGE, "")?),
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
        bandwidth_hz: hz("bandwidth_hz", &r.bandwidth_hz)?,
        kp_n_per_m: gain("kp_n_per_m", &r.kp_n_per_m, MAX_KP_N_PER_M)?,
        ki_n_per_m_s: gain("ki_n_per_m_s", &r.ki_n_per_m_s, MAX_KI_N_PER_M_S)?,
        kd_n_s_per_m: gain("kd_n_s_per_m", &r.kd_n_s_per_m, MAX_KD_N_S_PER_M)?,
        derivative_filter_hz: hz("derivative_filter_hz", &r.derivative_filter_hz)?,
        notch_hz: hz("notch_hz", &r.notch_hz)?,
        notch_damping_ratio,
        feedforward: r.feedforward.unwrap_or(false),
        feedforward_gain: gain(
            "feedforward_gain",
            &r.feedforward_gain,
            MAX_FEEDFORWARD_GAIN,
        )?
        .unwrap_or(1.0),
        noise_rms: gain("noise_rms", &r.noise_rms, bounds.travel_span)?.unwrap_or(0.0),
        noise_seed,
    })
}

fn parse_kind(
    ctx: &super::toml::Ctx,
    key: &str,
    kind: Option<&toml::Spanned<String>>,
) -> Result<ControlKind, super::StageError> {
    let Some(k) = kind else {
        return Ok(ControlKind::Pid);
    };
    match k.get_ref().as_str() {
        "pid" => Ok(ControlKind::Pid),
        "pi_notch" => Ok(ControlKind::PiNotch),
        other => Err(ctx.error(
            key,
            k.span(),
            format!("{key} must be \"pid\" or \"pi_notch\", got \"{other}\""),
            "unknown controller",
        )),
    }
}

/// A PID has no notch: a notch key there would be silently ignored, and the simulation would
/// not be the loop the user described, so it is refused.
fn refuse_notch_keys(
    ctx: &super::toml::Ctx,
    key: &dyn Fn(&str) -> String,
    r: &RawControl,
) -> Result<(), super::StageError> {
    for (name, v) in [
        ("notch_hz", &r.notch_hz),
        ("notch_damping_ratio", &r.notch_damping_ratio),
    ] {
        if let Some(v) = v {
            return Err(ctx.error(
                &key(name),
                v.span(),
                format!(
                    "{} applies to kind = \"pi_notch\" only; this axis's controller is \"pid\"{}, \
                     which has no notch: set {} = \"pi_notch\" or remove {name}",
                    key(name),
                    if r.kind.is_none() {
                        " (the default)"
                    } else {
                        ""
                    },
                    key("kind")
                ),
                "a notch key on a PID controller",
            ));
        }
    }
    Ok(())
}
