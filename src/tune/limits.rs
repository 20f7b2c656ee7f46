//! Candidate limit sets: the stage's v and a with jerk, jounce and crackle chosen by the search.
//!
//! One time constant τ gives, per axis with acceleration limit a,
//! j = a/τ, s = j/τ = a/τ², c = s/τ = a/τ³ — a force profile whose every order ramps over the
//! same time τ. The jerk-only family keeps j = a/τ and no jounce or crackle limit. Limits are
//! rounded to [`SIGNIFICANT_DIGITS`] so that the stage file written is exactly the one
//! evaluated.

use crate::stage::Stage;
use serde::Serialize;

/// Significant digits of a chosen limit (the written value is the evaluated one).
pub const SIGNIFICANT_DIGITS: i32 = 3;

/// Jerk, jounce and crackle of one axis (stage units; `None`: not limited).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct OrderLimits {
    /// |j| (units/s³).
    pub jerk: Option<f64>,
    /// |s| (units/s⁴).
    pub jounce: Option<f64>,
    /// |c| (units/s⁵).
    pub crackle: Option<f64>,
}

impl OrderLimits {
    /// The limit of derivative `order` (3 = jerk, 4 = jounce, 5 = crackle).
    pub fn get(&self, order: usize) -> Option<f64> {
        match order {
            3 => self.jerk,
            4 => self.jounce,
            5 => self.crackle,
            _ => None,
        }
    }

    fn set(&mut self, order: usize, value: Option<f64>) {
        match order {
            3 => self.jerk = value,
            4 => self.jounce = value,
            _ => self.crackle = value,
        }
    }

    /// True when no order above acceleration is limited.
    pub fn is_empty(&self) -> bool {
        self.jerk.is_none() && self.jounce.is_none() && self.crackle.is_none()
    }
}

/// One candidate: the higher-order limits of every axis (`None` for an absent axis).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Limits {
    /// x, y, z.
    pub axes: [Option<OrderLimits>; 3],
}

impl Limits {
    /// Velocity and acceleration only.
    pub fn velocity_acceleration(stage: &Stage) -> Limits {
        Limits {
            axes: std::array::from_fn(|k| stage.axes[k].as_ref().map(|_| OrderLimits::default())),
        }
    }

    /// j = a/τ, s = j/τ, c = s/τ per axis (`orders` = 3: jerk only, 5: all three).
    pub fn time_constant(stage: &Stage, tau_s: f64, orders: usize) -> Limits {
        Limits {
            axes: std::array::from_fn(|k| {
                stage.axes[k].as_ref().map(|axis| {
                    let mut out = OrderLimits::default();
                    for order in 3..=orders {
                        let value = axis.acceleration / tau_s.powi(order as i32 - 2);
                        out.set(order, Some(round_significant(value)));
                    }
                    out
                })
            }),
        }
    }

    /// The same limits with `order` multiplied by `factor` on every axis that limits it.
    pub fn raised(&self, order: usize, factor: f64) -> Limits {
        let mut out = *self;
        for axis in out.axes.iter_mut().flatten() {
            if let Some(v) = axis.get(order) {
                axis.set(order, Some(round_significant(v * factor)));
            }
        }
        out
    }

    /// True when no axis limits jerk, jounce or crackle.
    pub fn is_velocity_acceleration(&self) -> bool {
        self.axes.iter().flatten().all(OrderLimits::is_empty)
    }

    /// `stage` with these limits (v, a, travel, piezo and control kept).
    pub fn apply(&self, stage: &Stage) -> Stage {
        let mut out = stage.clone();
        for (axis, limits) in out.axes.iter_mut().zip(&self.axes) {
            if let (Some(axis), Some(l)) = (axis.as_mut(), limits) {
                axis.jerk = l.jerk;
                axis.jounce = l.jounce;
                axis.crackle = l.crackle;
            }
        }
        out
    }

    /// The first present axis's limits, for one-line summaries.
    pub fn first_axis(&self) -> OrderLimits {
        self.axes
            .iter()
            .flatten()
            .next()
            .copied()
            .unwrap_or_default()
    }
}

/// `x` rounded to [`SIGNIFICANT_DIGITS`] significant digits (0 and non-finite values as they
/// are).
pub fn round_significant(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let text = format!("{:.*e}", (SIGNIFICANT_DIGITS - 1) as usize, x);
    text.parse().unwrap_or(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rounding_keeps_three_significant_digits() {
        for (x, want) in [
            (48_312_345.0, 4.83e7),
            (1.0, 1.0),
            (0.0012345, 0.00123),
            (9.996e9, 1.0e10),
        ] {
            assert_eq!(round_significant(x), want);
        }
    }

    #[test]
    fn one_time_constant_gives_a_over_tau_powers() {
        let stage = Stage::builtin_default();
        let a = stage.axes[0].as_ref().unwrap().acceleration;
        let l = Limits::time_constant(&stage, 1e-3, 5).first_axis();
        assert_relative_eq!(l.jerk.unwrap(), a / 1e-3, max_relative = 5e-3);
        assert_relative_eq!(l.jounce.unwrap(), a / 1e-6, max_relative = 5e-3);
        assert_relative_eq!(l.crackle.unwrap(), a / 1e-9, max_relative = 5e-3);
        let j = Limits::time_constant(&stage, 1e-3, 3).first_axis();
        assert_eq!((j.jounce, j.crackle), (None, None));
        let applied = Limits::velocity_acceleration(&stage).apply(&stage);
        assert_eq!(applied.highest_limited_order(), 2);
    }
}
