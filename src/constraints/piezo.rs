//! The piezo force envelope (model and units: `stage::piezo`), on every axis with a piezo:
//! 0 ≤ F_k ≤ F_b·(1 − δ_k/δ_f) with F_k = m·a_k + c·v_k + k·δ_k + F_p, δ_k = (P_k − x_r)·s,
//! v = P'u̇, a = P''u̇² + P'ü, s metres per stage unit.
//!
//! At fixed u̇ the force is linear in ü: F = m·s·P'_k·ü + rest with
//! rest = m·s·P''_k·u̇² + c·s·P'_k·u̇ + k·δ_k + F_p, so its ü interval is exact. The damping term
//! is linear in u̇, not in x = u̇² (see `reference` for how the reference handles it).
//!
//! Utilisation: |F − F_max/2| / (F_max/2), which is ≤ 1 exactly on the envelope [0, F_max]
//! (1 at both edges, 0 in its middle); ∞ beyond the free stroke (F_max ≤ 0).

use super::linear_ddu_interval;
use super::{Constraint, LineRow, UNBOUNDED, axis_acceleration, axis_velocity, intersect};
use crate::kinematics::{PathSample, UMotion};
use crate::stage::{Piezo, Stage};

pub(crate) struct PiezoForce {
    piezos: [Option<Piezo>; 3],
    metres_per_unit: f64,
}

impl PiezoForce {
    /// `None` when no axis has a piezo model.
    pub(crate) fn new(stage: &Stage) -> Option<Self> {
        let piezos: [Option<Piezo>; 3] =
            std::array::from_fn(|k| stage.axes[k].as_ref().and_then(|a| a.piezo.clone()));
        piezos.iter().any(Option::is_some).then_some(PiezoForce {
            piezos,
            metres_per_unit: stage.metres_per_unit(),
        })
    }
}

impl Constraint for PiezoForce {
    fn name(&self) -> &'static str {
        "piezo"
    }
    fn order(&self) -> usize {
        2
    }
    fn utilisation(&self, sample: &PathSample, motion: &UMotion) -> f64 {
        let v = axis_velocity(sample, motion.0[0]);
        let a = axis_acceleration(sample, motion.0[0], motion.0[1]);
        let mut worst: f64 = 0.0;
        for (k, p) in self.piezos.iter().enumerate() {
            let Some(p) = p else { continue };
            let x = sample.d[0][k];
            let (_, f_max) = p.envelope_n(x, self.metres_per_unit);
            if f_max <= 0.0 {
                return f64::INFINITY;
            }
            let f = p.required_force_n(x, v[k], a[k], self.metres_per_unit);
            // |F − F_max/2| / (F_max/2), one division
            worst = worst.max((2.0 * f - f_max).abs() / f_max);
        }
        worst
    }
    /// On a line P''ₖ = 0, so F = F_s + m·s·P'ₖ·ü + c·s·P'ₖ·u̇ (F_s the static force) and
    /// |2F − F_max|/F_max = |(2F_s − F_max)/F_max + (2c·s·P'ₖ/F_max)·u̇ + (2m·s·P'ₖ/F_max)·ü|.
    fn line_rows(&self, sample: &PathSample, rows: &mut Vec<LineRow>) -> bool {
        let s = self.metres_per_unit;
        for (k, p) in self.piezos.iter().enumerate() {
            let Some(p) = p else { continue };
            let x = sample.d[0][k];
            let (_, f_max) = p.envelope_n(x, s);
            if f_max <= 0.0 {
                rows.push([f64::INFINITY, 0.0, 0.0]);
                continue;
            }
            let p1 = sample.d[1][k];
            rows.push([
                (2.0 * p.static_force_n(x, s) - f_max) / f_max,
                2.0 * p.damping_n_s_per_m * s * p1 / f_max,
                2.0 * p.moving_mass_kg * s * p1 / f_max,
            ]);
        }
        true
    }
    fn ddu_bounds(&self, sample: &PathSample, ud: f64) -> Option<(f64, f64)> {
        let s = self.metres_per_unit;
        let mut out = UNBOUNDED;
        for (k, p) in self.piezos.iter().enumerate() {
            let Some(p) = p else { continue };
            let x = sample.d[0][k];
            let (f_min, f_max) = p.envelope_n(x, s);
            let (p1, p2) = (sample.d[1][k], sample.d[2][k]);
            let rest = p.static_force_n(x, s)
                + (p.moving_mass_kg * p2 * ud * ud + p.damping_n_s_per_m * p1 * ud) * s;
            let slope = p.moving_mass_kg * p1 * s;
            out = intersect(out, linear_ddu_interval(rest, slope, f_min, f_max));
        }
        Some(out)
    }
}
