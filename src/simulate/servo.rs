//! One axis in closed loop, one servo period at a time.
//!
//! Per period k (no computation delay: the force computed from the sample at t_k is applied
//! over [t_k, t_k + T)):
//! 1. the sensor reads y_k (+ noise) of the plant's true extension δ_k = Σ qᵢ;
//! 2. the controller turns e_k = r_k − y_k into a feedback force, the feedforward adds its
//!    model force (`feedforward`), the sum is the demand F_d;
//! 3. the actuator delivers F = clamp(F_d, 0, F_b·(1 − δ_k/δ_f)) (the piezo envelope at the
//!    true extension, push-only; without an envelope F = F_d);
//! 4. every mode advances by its exact ZOH step under the net force F − F_p.
//!
//! The loop starts at rest at r₀ in equilibrium: the plant holds δ₀ under its rest force and
//! the integral holds what the feedforward does not (bumpless).

use super::controller::{Controller, Gains};
use super::feedforward::FeedforwardModel;
use super::noise::Noise;
use super::plant::Plant;
use super::zoh::DiscreteMode;
use crate::stage::Piezo;
use nalgebra::Vector2;

/// What the simulation knows of an axis besides its gains.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisModel {
    /// The plant's modes.
    pub plant: Plant,
    /// The first-mode model (also what the feedforward inverts, scaled by its gain).
    pub model: FeedforwardModel,
    /// Axis position (stage units) where δ = 0.
    pub retracted_at: f64,
    /// Metres per stage unit.
    pub metres_per_unit: f64,
    /// (F_b in N, δ_f in m); `None`: the force is unlimited (and may pull).
    pub envelope: Option<(f64, f64)>,
}

impl AxisModel {
    /// The model of a piezo axis (feedforward gain 1).
    pub fn from_piezo(p: &Piezo, metres_per_unit: f64) -> AxisModel {
        AxisModel {
            plant: Plant::from_piezo(p),
            model: FeedforwardModel {
                mass_kg: p.moving_mass_kg,
                damping_n_s_per_m: p.damping_n_s_per_m,
                stiffness_n_per_m: p.flexure_stiffness_n_per_m,
                preload_n: p.preload_n,
                gain: 1.0,
            },
            retracted_at: p.retracted_at,
            metres_per_unit,
            envelope: Some((p.blocked_force_n, p.free_stroke_um * 1e-6)),
        }
    }

    /// Extension δ (m) at position x (stage units).
    pub fn extension_m(&self, x: f64) -> f64 {
        (x - self.retracted_at) * self.metres_per_unit
    }
}

/// The outcome of one period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisStep {
    /// True position at t_k (stage units), before the step.
    pub position: f64,
    /// Demanded force (N), before the envelope.
    pub demand_n: f64,
    /// Delivered force (N).
    pub force_n: f64,
    /// Upper end of the envelope at δ_k (N), infinite without one.
    pub force_limit_n: f64,
}

/// An axis in closed loop.
#[derive(Debug, Clone)]
pub struct AxisServo {
    axis: AxisModel,
    modes: Vec<DiscreteMode>,
    states: Vec<Vector2<f64>>,
    controller: Controller,
    feedforward: bool,
    noise: Option<Noise>,
    period_s: f64,
    saturated: i8,
}

impl AxisServo {
    /// At rest at `start` (stage units); `feedforward` adds the model force.
    pub fn new(
        axis: AxisModel,
        gains: Gains,
        feedforward: bool,
        noise: Option<Noise>,
        start: f64,
        period_s: f64,
    ) -> AxisServo {
        let delta0 = axis.extension_m(start);
        let (net_n, q) = axis.plant.rest(delta0);
        let rest_force = net_n + axis.model.preload_n;
        let ff0 = if feedforward {
            axis.model.static_n(delta0)
        } else {
            0.0
        };
        let modes = axis
            .plant
            .modes
            .iter()
            .map(|m| DiscreteMode::new(m, period_s))
            .collect();
        AxisServo {
            modes,
            states: q.into_iter().map(|q| Vector2::new(q, 0.0)).collect(),
            controller: Controller::new(gains, period_s, rest_force - ff0),
            feedforward,
            noise,
            period_s,
            saturated: 0,
            axis,
        }
    }

    /// True position (stage units).
    pub fn position(&self) -> f64 {
        let delta: f64 = self.states.iter().map(|s| s[0]).sum();
        self.axis.retracted_at + delta / self.axis.metres_per_unit
    }

    /// One period tracking `window` = setpoints r_{k−1}, r_k, r_{k+1}, r_{k+2} (stage units).
    pub fn step(&mut self, window: [f64; 4]) -> AxisStep {
        let position = self.position();
        let delta = self.axis.extension_m(position);
        let measured = delta
            + self
                .noise
                .as_mut()
                .map_or(0.0, |n| n.sample() * self.axis.metres_per_unit);
        let reference = window.map(|r| self.axis.extension_m(r));
        let feedback = self
            .controller
            .update(reference[1] - measured, self.saturated);
        let ff = if self.feedforward {
            self.axis.model.force_n(reference, self.period_s)
        } else {
            0.0
        };
        let demand_n = feedback + ff;
        let (force_n, force_limit_n) = match self.axis.envelope {
            Some((blocked, stroke)) => {
                let limit = blocked * (1.0 - delta / stroke);
                (demand_n.min(limit).max(0.0), limit)
            }
            None => (demand_n, f64::INFINITY),
        };
        self.saturated = if force_n < demand_n {
            1
        } else if force_n > demand_n {
            -1
        } else {
            0
        };
        let net = force_n - self.axis.model.preload_n;
        for (s, m) in self.states.iter_mut().zip(&self.modes) {
            *s = m.step(*s, net);
        }
        AxisStep {
            position,
            demand_n,
            force_n,
            force_limit_n,
        }
    }
}
