//! The simulation loop: setpoints stream in, every present axis runs its closed loop one servo
//! period per row, and the statistics of the report accumulate on the way.
//!
//! Memory is bounded: a window of the setpoints around the current sample (two rows of
//! look-ahead for the feedforward, ±W rows for the setpoint-polyline contour reference) and
//! the report's running peaks; the samples themselves go to an observer (trace file,
//! recording) and are not kept. Time is O(samples): the nearest point on the toolpath or on
//! the setpoint polyline follows the motion (a whole-window scan, O(W), only where it jumps).
//!
//! After the last setpoint r_N the loop keeps running for `settle_s` with r_N held, for the
//! residual vibration and the settling time.

use super::contour::{ContourReference, Polyline};
use super::noise::Noise;
use super::report::{
    AxisReport, ContourReport, ControllerReport, NearReport, Peak, PlantReport, ResidualReport,
    Rms, SimReport,
};
use super::servo::{AxisModel, AxisServo, AxisStep};
use super::tuning::tune;
use super::{SimError, SimOptions};
use crate::check::PERIOD_REL_TOL;
use crate::check::deviation::PathDistance;
use crate::check::input::{Column, Row, RowSource};
use crate::path::Toolpath;
use crate::stage::{AXIS_NAMES, Control, Stage};
use nalgebra::Vector3;
use std::collections::VecDeque;

/// Smallest half-window of setpoints for the polyline contour reference.
const MIN_WINDOW: usize = 64;
/// Largest half-window (bounds memory and time when the loop is very slow).
const MAX_WINDOW: usize = 8192;
/// The half-window covers this many time constants of the slowest closed-loop pole.
const WINDOW_TIME_CONSTANTS: f64 = 8.0;
/// Most periods simulated after the last setpoint (`settle_s` / period): 10⁸ is 83 min at
/// 20 kHz; the settling loop's count comes from an option, so it is bounded.
const MAX_SETTLE_PERIODS: f64 = 1e8;
/// A setpoint may pass its axis's travel by this fraction of the span (the rounding of the
/// written positions).
const TRAVEL_REL_TOL: f64 = 1e-9;
/// Phase margin below which the report warns.
const LOW_PHASE_MARGIN_DEG: f64 = 30.0;

/// One simulated period, as observers (trace file, recording) see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleRecord {
    /// Time of the period (s).
    pub t_s: f64,
    /// True after the last setpoint (the last setpoint held).
    pub settling: bool,
    /// The setpoint r_k (stage units).
    pub commanded: [f64; 3],
    /// The simulated position y_k (stage units).
    pub simulated: [f64; 3],
    /// Distance from the path (while settling: from the programmed path, or from r_N).
    pub contour: Option<f64>,
    /// Delivered force per axis (N).
    pub force_n: [f64; 3],
    /// Force limit of the envelope at this position per axis (N; infinite when unlimited).
    pub force_limit_n: [f64; 3],
}

/// An axis in the loop with its statistics.
struct AxisRun {
    index: usize,
    servo: AxisServo,
    report: AxisReport,
    rms: Rms,
}

/// Simulates the setpoints of `source` on `stage`; `observer` sees every period.
pub fn simulate(
    name: &str,
    source: &mut dyn RowSource,
    stage: &Stage,
    toolpath: Option<&Toolpath>,
    options: &SimOptions,
    observer: &mut dyn FnMut(&SampleRecord) -> std::io::Result<()>,
) -> Result<SimReport, SimError> {
    let period_s = stage.period_s();
    let settle_periods = options.settle_s / period_s;
    if settle_periods.is_nan() || settle_periods > MAX_SETTLE_PERIODS {
        return Err(SimError::Options(format!(
            "--settle-time {:e} s is {settle_periods:.3e} servo periods, more than \
             {MAX_SETTLE_PERIODS:e}",
            options.settle_s
        )));
    }
    if let Some(p) = source.announced_period_s()
        && ((p - period_s) / period_s).abs() > PERIOD_REL_TOL
    {
        return Err(SimError::Period(format!(
            "{name}: the file's period is {p} s, the stage's servo period {period_s} s"
        )));
    }
    let first = source
        .next_row()?
        .ok_or_else(|| SimError::Empty(name.into()))?;
    let travel = stage.axes.each_ref().map(|a| a.as_ref().map(|a| a.travel));
    within_travel(source, travel, 0, &first)?;
    let mut warnings = Vec::new();
    let mut axes = build_axes(stage, first.x, &mut warnings)?;
    let slowest_pole = axes
        .iter()
        .map(|a| a.report.controller.spectral_radius)
        .fold(0.0, f64::max);
    let window = polyline_window(slowest_pole);
    let mut contour_ref = match toolpath {
        Some(tp) => ContourReference::Program(PathDistance::new(tp)),
        None => ContourReference::Setpoints { hint: 0 },
    };
    let mut rows = Window::new(source, travel, first.t, first.x, period_s, window)?;
    let mut contour = ContourReport {
        reference: contour_ref.name().into(),
        peak: 0.0,
        peak_at_s: first.t,
        peak_commanded: first.x,
        peak_simulated: first.x,
        rms: 0.0,
        near: None,
    };
    let mut contour_rms = Rms::default();
    let mut near = options
        .near
        .map(|(point, radius)| NearReport::new(point, radius));
    let mut k = 0usize;
    while rows.fill(k)? {
        let t_s = first.t + k as f64 * period_s;
        let commanded = rows.get(k as isize);
        let (simulated, steps) = step_axes(&mut axes, |j| rows.get(j), k, commanded, t_s);
        let sim_v = Vector3::from(simulated);
        let d = contour_ref.distance(sim_v, &rows.around(k));
        contour_rms.add(d);
        if d > contour.peak {
            contour.peak = d;
            contour.peak_at_s = t_s;
            contour.peak_commanded = commanded;
            contour.peak_simulated = simulated;
        }
        if let Some(n) = &mut near {
            n.add(commanded, simulated, d, t_s);
        }
        observer(&record(t_s, false, commanded, simulated, Some(d), &steps))?;
        k += 1;
    }
    contour.rms = contour_rms.value();
    let last = rows.get(k as isize - 1);
    let last_t = first.t + (k - 1) as f64 * period_s;
    let mut settling = Settling {
        axes: &mut axes,
        contour: &mut contour_ref,
        near: near.as_mut(),
        last,
        last_t,
        period_s,
    };
    let residual = settling.run(options, observer)?;
    if let Some(n) = near.as_ref().filter(|n| n.samples == 0) {
        warnings.push(format!(
            "--near {:?}: no setpoint or simulated position is within {} (the closest is {} \
             away); nothing was measured there",
            n.point, n.radius, n.closest
        ));
    }
    contour.near = near;
    let ok = options.max_contour_error.is_none_or(|m| contour.peak <= m);
    Ok(SimReport {
        version: super::report::REPORT_VERSION,
        samples: k as u64,
        period_s,
        duration_s: last_t - first.t,
        units: stage.units.symbol().to_string(),
        axes: axes
            .into_iter()
            .map(|mut a| {
                a.report.rms_following_error = a.rms.value();
                a.report
            })
            .collect(),
        contour,
        residual,
        max_contour_error: options.max_contour_error,
        ok,
        warnings,
    })
}

/// Steps every axis once; absent axes stay at the setpoint.
fn step_axes(
    axes: &mut [AxisRun],
    get: impl Fn(isize) -> [f64; 3],
    k: usize,
    commanded: [f64; 3],
    t_s: f64,
) -> ([f64; 3], Vec<AxisStep>) {
    let mut simulated = commanded;
    let ki = k as isize;
    let window = [get(ki - 1), commanded, get(ki + 1), get(ki + 2)];
    let steps = axes
        .iter_mut()
        .map(|a| {
            let i = a.index;
            let step = a.servo.step(window.map(|r| r[i]));
            simulated[i] = step.position;
            let err = (commanded[i] - step.position).abs();
            a.rms.add(err);
            a.report.peak_following_error.add(err, t_s);
            a.report.peak_force_n.add(step.force_n, t_s);
            let util = if step.demand_n >= 0.0 {
                step.demand_n / step.force_limit_n
            } else {
                1.0 + step.demand_n.abs() / step.force_limit_n
            };
            a.report.peak_force_utilisation.add(util, t_s);
            if step.force_n != step.demand_n {
                a.report.saturated_samples += 1;
            }
            step
        })
        .collect();
    (simulated, steps)
}

fn record(
    t_s: f64,
    settling: bool,
    commanded: [f64; 3],
    simulated: [f64; 3],
    contour: Option<f64>,
    steps: &[AxisStep],
) -> SampleRecord {
    let mut force_n = [0.0; 3];
    let mut force_limit_n = [0.0; 3];
    for (k, s) in steps.iter().enumerate() {
        force_n[k] = s.force_n;
        force_limit_n[k] = s.force_limit_n;
    }
    SampleRecord {
        t_s,
        settling,
        commanded,
        simulated,
        contour,
        force_n,
        force_limit_n,
    }
}

/// The loop after the last setpoint r_N, held.
struct Settling<'a, 'p> {
    axes: &'a mut [AxisRun],
    contour: &'a mut ContourReference<'p>,
    near: Option<&'a mut NearReport>,
    last: [f64; 3],
    last_t: f64,
    period_s: f64,
}

impl Settling<'_, '_> {
    /// Runs `settle_s` and measures the residual |r_N − y| (and the contour error near the
    /// `--near` point, which the settling stage may still wander from).
    fn run(
        &mut self,
        options: &SimOptions,
        observer: &mut dyn FnMut(&SampleRecord) -> std::io::Result<()>,
    ) -> Result<ResidualReport, SimError> {
        let steps_n = (options.settle_s / self.period_s).ceil() as usize;
        let last = self.last;
        let end: VecDeque<Vector3<f64>> = [Vector3::from(last)].into();
        let mut peak = 0.0_f64;
        let mut last_outside: Option<usize> = None;
        for s in 1..=steps_n {
            let mut simulated = last;
            let mut steps = Vec::with_capacity(self.axes.len());
            for a in self.axes.iter_mut() {
                let step = a.servo.step([last[a.index]; 4]);
                simulated[a.index] = step.position;
                steps.push(step);
            }
            let r = (Vector3::from(simulated) - end[0]).norm();
            peak = peak.max(r);
            if r > options.settle_band {
                last_outside = Some(s);
            }
            let t_s = self.last_t + s as f64 * self.period_s;
            let end_only = Polyline {
                points: &end,
                start: 0,
                lo: 0,
                hi: 1,
            };
            let d = self.contour.distance(Vector3::from(simulated), &end_only);
            if let Some(n) = &mut self.near {
                n.add(last, simulated, d, t_s);
            }
            observer(&record(t_s, true, last, simulated, Some(d), &steps))?;
        }
        let settle_time_s = match last_outside {
            None => Some(0.0),
            Some(s) if s < steps_n => Some(s as f64 * self.period_s),
            Some(_) => None,
        };
        Ok(ResidualReport {
            window_s: steps_n as f64 * self.period_s,
            band: options.settle_band,
            peak,
            settle_time_s,
        })
    }
}

/// The servo loops of the present axes, at rest at `start`.
fn build_axes(
    stage: &Stage,
    start: [f64; 3],
    warnings: &mut Vec<String>,
) -> Result<Vec<AxisRun>, SimError> {
    let period_s = stage.period_s();
    let mut out = Vec::new();
    for (index, axis) in stage.present_axes() {
        let name = AXIS_NAMES[index];
        let piezo = axis
            .piezo
            .as_ref()
            .ok_or_else(|| SimError::NoPlant(name.to_string()))?;
        let control = axis.control.clone().unwrap_or(Control::default_for_plant());
        let mut model = AxisModel::from_piezo(piezo, stage.metres_per_unit());
        model.model.gain = control.feedforward_gain;
        let tuned = tune(&model.plant, &control, period_s);
        let m = &tuned.margins;
        if !m.stable {
            warnings.push(format!(
                "axis {name}: the closed loop is unstable (largest pole |z| = {:.6})",
                m.spectral_radius
            ));
        } else if m
            .phase_margin_deg
            .is_some_and(|pm| pm < LOW_PHASE_MARGIN_DEG)
        {
            warnings.push(format!(
                "axis {name}: phase margin {:.1}° is below {LOW_PHASE_MARGIN_DEG}°",
                m.phase_margin_deg.unwrap_or(0.0)
            ));
        }
        let modes = &model.plant.modes;
        let plant = PlantReport {
            first_mode_hz: modes[0].frequency_hz(),
            first_mode_damping_ratio: modes[0].damping_ratio(),
            second_mode_hz: modes.get(1).map(|m| m.frequency_hz()),
            second_mode_damping_ratio: modes.get(1).map(|m| m.damping_ratio()),
        };
        let controller = ControllerReport::new(
            control.kind,
            &tuned,
            control.feedforward,
            control.feedforward_gain,
            control.noise_rms,
        );
        let noise = (control.noise_rms > 0.0).then(|| {
            Noise::new(
                control.noise_seed.wrapping_add(index as u64),
                control.noise_rms,
            )
        });
        let servo = AxisServo::new(
            model,
            tuned.gains,
            control.feedforward,
            noise,
            start[index],
            period_s,
        );
        out.push(AxisRun {
            index,
            servo,
            report: AxisReport {
                axis: name.to_string(),
                plant,
                controller,
                peak_following_error: Peak::default(),
                rms_following_error: 0.0,
                peak_force_n: Peak::default(),
                peak_force_utilisation: Peak::default(),
                saturated_samples: 0,
            },
            rms: Rms::default(),
        });
    }
    Ok(out)
}

/// Half-window W covering [`WINDOW_TIME_CONSTANTS`] time constants of the slowest closed-loop
/// pole (|z| = ρ decays as ρᵏ: one time constant is −1/ln ρ periods), so that the setpoints
/// the lagging stage is still passing are in the window.
fn polyline_window(spectral_radius: f64) -> usize {
    let samples = -WINDOW_TIME_CONSTANTS / spectral_radius.ln();
    if samples.is_finite() && samples > 0.0 {
        (samples.ceil().min(MAX_WINDOW as f64) as usize).max(MIN_WINDOW)
    } else {
        MAX_WINDOW
    }
}

/// Refuses a setpoint outside a present axis's travel: the stage cannot be commanded there,
/// and the simulation of it (1e300 µm) would report infinities, not errors.
fn within_travel(
    source: &dyn RowSource,
    travel: [Option<[f64; 2]>; 3],
    sample: u64,
    row: &Row,
) -> Result<(), SimError> {
    for (k, travel) in travel.iter().enumerate() {
        let Some([lo, hi]) = *travel else { continue };
        let x = row.x[k];
        let slack = TRAVEL_REL_TOL * (hi - lo);
        if x < lo - slack || x > hi + slack {
            return Err(SimError::Input(source.row_error(
                sample,
                Column::Axis(k),
                format!(
                    "{} = {} is outside the stage's travel [{lo}, {hi}] of axis {}",
                    AXIS_NAMES[k],
                    if x.abs() < 1e9 {
                        format!("{x}")
                    } else {
                        format!("{x:e}")
                    },
                    AXIS_NAMES[k]
                ),
                "outside the travel",
            )));
        }
    }
    Ok(())
}

/// The setpoints around the current sample, read ahead from the source.
struct Window<'s, 'a> {
    /// Travel of each present axis, every setpoint is checked against.
    travel: [Option<[f64; 2]>; 3],
    source: &'s mut (dyn RowSource + 'a),
    t0: f64,
    period_s: f64,
    half: usize,
    /// Setpoint `start` is `points[0]`.
    start: usize,
    points: VecDeque<Vector3<f64>>,
    exhausted: bool,
}

impl<'s, 'a> Window<'s, 'a> {
    fn new(
        source: &'s mut (dyn RowSource + 'a),
        travel: [Option<[f64; 2]>; 3],
        t0: f64,
        x0: [f64; 3],
        period_s: f64,
        half: usize,
    ) -> Result<Self, SimError> {
        let mut points = VecDeque::with_capacity(2 * half + 4);
        points.push_back(Vector3::from(x0));
        Ok(Window {
            travel,
            source,
            t0,
            period_s,
            half,
            start: 0,
            points,
            exhausted: false,
        })
    }

    fn end(&self) -> usize {
        self.start + self.points.len()
    }

    /// Reads ahead to k + max(W, 2) and drops rows before k − W; false when k is past the end.
    fn fill(&mut self, k: usize) -> Result<bool, SimError> {
        let want = k + self.half.max(2) + 1;
        while !self.exhausted && self.end() < want {
            match self.source.next_row()? {
                Some(row) => {
                    let index = self.end();
                    let expected = self.t0 + index as f64 * self.period_s;
                    let rounding = 4.0 * f64::EPSILON * row.t.abs().max(expected.abs());
                    if (row.t - expected).abs() - rounding > PERIOD_REL_TOL * self.period_s {
                        return Err(SimError::Input(self.source.row_error(
                            index as u64,
                            Column::T,
                            format!(
                                "t = {} s, expected {expected} s (the stage's servo period \
                                 is {} s)",
                                row.t, self.period_s
                            ),
                            "not on the servo period's grid",
                        )));
                    }
                    within_travel(&*self.source, self.travel, index as u64, &row)?;
                    self.points.push_back(Vector3::from(row.x));
                }
                None => self.exhausted = true,
            }
        }
        while self.start + self.half < k && self.points.len() > 1 {
            self.points.pop_front();
            self.start += 1;
        }
        Ok(k < self.end())
    }

    /// Setpoint j, held at the first before the start and at the last after the end.
    fn get(&self, j: isize) -> [f64; 3] {
        let j = j.clamp(self.start as isize, self.end() as isize - 1) as usize;
        self.points[j - self.start].into()
    }

    /// The setpoints k − W … k + W present in the window.
    fn around(&self, k: usize) -> Polyline<'_> {
        Polyline {
            points: &self.points,
            start: self.start,
            lo: k.saturating_sub(self.half).max(self.start) - self.start,
            hi: (k + self.half + 1).min(self.end()) - self.start,
        }
    }
}
