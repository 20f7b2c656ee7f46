//! The stage description: length unit, servo rate, per-axis limits and piezo force envelopes.
//!
//! All limits are in stage units and seconds: velocity in units/s, acceleration units/s²,
//! jerk units/s³, jounce units/s⁴, crackle units/s⁵. A stage comes from a TOML file
//! ([`Stage::from_toml`], see `toml.rs` for the keys and checks) or is the built-in default
//! ([`Stage::builtin_default`], see `default.rs`). The piezo actuator model is in `piezo.rs`,
//! the servo controller `nanofeed simulate` models in `control.rs`.
//!
//! An axis absent from the stage (`axes[k] == None`) must not move: the travel check
//! (`constraints::travel::check_travel`) rejects a toolpath that moves along it; programs that
//! move along it are read with the stage's `extra_axes` rule (or `--extra-axes`).

mod control;
mod default;
mod homes;
pub(crate) mod piezo;
mod toml;
mod tool;

pub use self::toml::StageError;
pub use control::{Control, ControlKind};
pub use homes::Homes;
pub use piezo::{Piezo, SecondMode};

use crate::units::LengthUnit;
use serde::Serialize;

/// Axis names in index order.
pub const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// A positioning stage: its length unit, servo rate, optional tangential speed cap and up to
/// three axes (x, y, z).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stage {
    /// Length unit of every limit, travel and setpoint.
    pub units: LengthUnit,
    /// Servo (setpoint) rate in Hz.
    pub sample_rate_hz: f64,
    /// Optional cap on the tangential speed |v| (units/s), on top of programmed F words.
    pub feed: Option<f64>,
    /// Path tolerance for G64 without P and for programs with no path-control mode (stage
    /// units); `None`: [`crate::program::DEFAULT_BLEND_TOLERANCE_NM`].
    pub blend_tolerance: Option<f64>,
    /// x, y, z; an absent axis must not move.
    pub axes: [Option<Axis>; 3],
    /// `extra_axes`: what programs' axes this stage lacks do (`--extra-axes` overrides it).
    pub extra_axes: Option<crate::program::ExtraAxes>,
    /// `g28_position` / `g30_position`: where G28 and G30 go (default: the origin).
    pub homes: Homes,
    /// `[tool]`: what the program's tool events do (defaults without the table).
    #[serde(skip)]
    pub tool: crate::program::ToolOptions,
}

/// One axis: travel and limits on the time derivatives of its position.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axis {
    /// Reachable positions [min, max] (units), min < max.
    pub travel: [f64; 2],
    /// |v| limit (units/s).
    pub velocity: f64,
    /// |a| limit (units/s²).
    pub acceleration: f64,
    /// |j| limit (units/s³).
    pub jerk: Option<f64>,
    /// |s| limit, the 4th derivative (units/s⁴).
    pub jounce: Option<f64>,
    /// |c| limit, the 5th derivative (units/s⁵).
    pub crackle: Option<f64>,
    /// Position-dependent actuator force envelope.
    pub piezo: Option<Piezo>,
    /// Servo controller for `nanofeed simulate` (`[axes.*.control]`); `None` = default tuning.
    pub control: Option<Control>,
}

impl Axis {
    /// The highest derivative order this axis limits: 2 (acceleration) … 5 (crackle).
    pub(crate) fn highest_limited_order(&self) -> usize {
        if self.crackle.is_some() {
            5
        } else if self.jounce.is_some() {
            4
        } else if self.jerk.is_some() {
            3
        } else {
            2
        }
    }

    /// The limit on the k-th time derivative of position (1 = velocity … 5 = crackle).
    pub(crate) fn limit(&self, order: usize) -> Option<f64> {
        match order {
            1 => Some(self.velocity),
            2 => Some(self.acceleration),
            3 => self.jerk,
            4 => self.jounce,
            5 => self.crackle,
            _ => None,
        }
    }
}

impl Stage {
    /// The servo period 1 / sample_rate_hz in seconds.
    pub fn period_s(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }

    /// The highest limited derivative over all axes: 2 = acceleration only, 3 = jerk,
    /// 4 = jounce, 5 = crackle.
    pub fn highest_limited_order(&self) -> usize {
        self.present_axes()
            .map(|(_, a)| a.highest_limited_order())
            .max()
            .unwrap_or(2)
    }

    /// The present axes with their indices.
    pub fn present_axes(&self) -> impl Iterator<Item = (usize, &Axis)> {
        self.axes
            .iter()
            .enumerate()
            .filter_map(|(k, a)| a.as_ref().map(|a| (k, a)))
    }

    /// Metres per stage length unit (for the piezo model's SI parameters).
    pub fn metres_per_unit(&self) -> f64 {
        self.units.in_um() * 1e-6
    }
}
