//! The check report: one row per check, printed as a table or serialised as JSON.
//!
//! JSON (stable): `{"ok": bool, "format": "csv"|"bin", "samples": N, "period_s": T,
//! "duration_s": D, "max_path_deviation": d|null, "max_path_deviation_at_s": t|null,
//! "path_deviation": {"distance": d, "at_s": t, "sample": k, "setpoints": "FILE:LINE" (binary:
//! "FILE: frame K"), "program": "PROGRAM:LINE", "program_line": L, "nearest": [x, y, z],
//! "limit": D|null, "ok": bool}|null, "rows": [{"axis": "x"|"y"|"z"|"path"|"time", "quantity": …, "peak": …, "limit": …|null,
//! "utilisation": …|null, "at_s": …, "ok": bool, "verifiable": bool}, …]}`. `ok` of a row: no
//! excess found; `verifiable`: the rounding slack of the samples is small enough to find one
//! (see [`super::UNVERIFIABLE_SLACK_SHARE`]); the report's `ok` needs both on every row. Quantities: `period` (peak = largest
//! |t_k − t₀ − kT|/T), `travel min`, `travel max`, `still` (absent axis: largest |x − x₀|),
//! `start at rest`, `end at rest` (speeds), `velocity`, `acceleration`, `jerk`, `jounce`,
//! `crackle`, `piezo force` (peak and limit are utilisations), `feed`.

use super::{LIMIT_REL_TOL, PERIOD_REL_TOL, UNVERIFIABLE_NOISE_FACTOR, UNVERIFIABLE_SLACK_SHARE};
use crate::stage::{AXIS_NAMES, Stage};
use serde::Serialize;
use std::fmt::Write;

/// What a report row checks; serialised as the stable names listed above.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Quantity {
    /// Sample times against t = k·T (peak: largest |t_k − t₀ − kT|/T).
    #[serde(rename = "period")]
    Period,
    /// The period announced in the file (binary header) against the samples' period.
    #[serde(rename = "header period")]
    HeaderPeriod,
    /// Lowest position of an axis against its travel minimum.
    #[serde(rename = "travel min")]
    TravelMin,
    /// Highest position of an axis against its travel maximum.
    #[serde(rename = "travel max")]
    TravelMax,
    /// An axis the stage lacks: largest |x − x₀| (it must not move).
    #[serde(rename = "still")]
    Still,
    /// Speed of the first sample (the motion starts at rest).
    #[serde(rename = "start at rest")]
    StartAtRest,
    /// Speed of the last sample (the motion ends at rest).
    #[serde(rename = "end at rest")]
    EndAtRest,
    /// The n-th time derivative of an axis position, n = 1 (velocity) … 5 (crackle).
    #[serde(rename = "velocity")]
    Velocity,
    /// Second time derivative of an axis position.
    #[serde(rename = "acceleration")]
    Acceleration,
    /// Third time derivative of an axis position.
    #[serde(rename = "jerk")]
    Jerk,
    /// Fourth time derivative of an axis position (snap).
    #[serde(rename = "jounce")]
    Jounce,
    /// Fifth time derivative of an axis position.
    #[serde(rename = "crackle")]
    Crackle,
    /// Piezo actuator force against its envelope (peak and limit are utilisations).
    #[serde(rename = "piezo force")]
    PiezoForce,
    /// Tangential speed against the stage's feed cap.
    #[serde(rename = "feed")]
    Feed,
}

impl Quantity {
    /// The time-derivative orders 1…5 in order.
    pub const DERIVATIVES: [Quantity; 5] = [
        Quantity::Velocity,
        Quantity::Acceleration,
        Quantity::Jerk,
        Quantity::Jounce,
        Quantity::Crackle,
    ];

    /// The stable name (as in JSON and the table).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Period => "period",
            Quantity::HeaderPeriod => "header period",
            Quantity::TravelMin => "travel min",
            Quantity::TravelMax => "travel max",
            Quantity::Still => "still",
            Quantity::StartAtRest => "start at rest",
            Quantity::EndAtRest => "end at rest",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
            Quantity::Jerk => "jerk",
            Quantity::Jounce => "jounce",
            Quantity::Crackle => "crackle",
            Quantity::PiezoForce => "piezo force",
            Quantity::Feed => "feed",
        }
    }

    /// The time-derivative order that a uniform slow-down scales this quantity by (u̇ → u̇/λ
    /// scales it by λ⁻ⁿ); `None` for what slowing down cannot change (travel, period, …).
    pub fn time_order(self) -> Option<usize> {
        match self {
            Quantity::Velocity | Quantity::Feed => Some(1),
            Quantity::Acceleration | Quantity::PiezoForce => Some(2),
            Quantity::Jerk => Some(3),
            Quantity::Jounce => Some(4),
            Quantity::Crackle => Some(5),
            _ => None,
        }
    }
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One check: the peak of a quantity on an axis, against its limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitRow {
    /// `x`, `y`, `z`, `path` (feed, deviation) or `time` (period).
    pub axis: String,
    /// What is checked.
    pub quantity: Quantity,
    /// Largest value found, in stage units and seconds (the quantity's own unit).
    pub peak: f64,
    /// The stage's limit in the same unit; `None` when the stage sets none.
    pub limit: Option<f64>,
    /// peak / limit (≤ 1 passes, up to the check's rounding slack).
    pub utilisation: Option<f64>,
    /// Time of the peak (s).
    pub at_s: f64,
    /// No excess found (peak within the limit and the rounding slack).
    pub ok: bool,
    /// False when the rounding slack of the samples is above [`UNVERIFIABLE_SLACK_SHARE`] of
    /// the limit: the samples cannot show that the limit holds ("unverifiable at this rate").
    pub verifiable: bool,
}

impl LimitRow {
    /// Shown to hold: no excess found, and one would have been.
    pub fn holds(&self) -> bool {
        self.ok && self.verifiable
    }
}

/// The outcome of checking a setpoint file against a stage: one row per check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    /// Every row passes.
    pub ok: bool,
    /// `csv` or `bin`.
    pub format: String,
    /// Number of samples read.
    pub samples: u64,
    /// Sample period T (s).
    pub period_s: f64,
    /// Time of the last sample (s).
    pub duration_s: f64,
    /// Largest distance of a sample from the program's toolpath (stage units), when a program was given.
    pub max_path_deviation: Option<f64>,
    /// Time of that largest deviation (s).
    pub max_path_deviation_at_s: Option<f64>,
    /// The largest deviation, where it is and its limit, when a program was given.
    pub path_deviation: Option<PathDeviation>,
    /// The checks, in table order.
    pub rows: Vec<LimitRow>,
    /// With a program: whether the `tool`/`dout<n>` columns switch where it does.
    pub switches: Option<super::SwitchReport>,
}

/// The largest distance of a sample from the programmed path, and where it is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathDeviation {
    /// The distance (stage units).
    pub distance: f64,
    /// Time of the sample (s).
    pub at_s: f64,
    /// 0-based index of the sample.
    pub sample: u64,
    /// The setpoint row: `FILE:LINE` (text), `FILE: frame K` (binary).
    pub setpoints: String,
    /// The program's source line of the nearest programmed piece, as `PROGRAM:LINE` (set by
    /// [`CheckReport::limit_path_deviation`]).
    pub program: Option<String>,
    /// 1-based source line of the nearest programmed piece.
    pub program_line: usize,
    /// The nearest point of the programmed path (stage coordinates).
    pub nearest: [f64; 3],
    /// The largest distance allowed (stage units), when checked against one.
    pub limit: Option<f64>,
    /// Within the limit (true without one).
    pub ok: bool,
}

impl CheckReport {
    /// Checks the largest deviation against `limit` (stage units): the report fails above
    /// it. `program` names the program in the deviation's location.
    pub fn limit_path_deviation(&mut self, limit: f64, program: &str) {
        if let Some(d) = &mut self.path_deviation {
            d.limit = Some(limit);
            // A NaN distance (a non-finite sample cannot be read, but be safe) fails.
            d.ok = d.distance <= limit;
            d.program = Some(format!("{program}:{}", d.program_line));
        }
        self.ok = self.holds();
    }

    /// Every row holds and the deviation is within its limit.
    pub(crate) fn holds(&self) -> bool {
        self.rows.iter().all(LimitRow::holds)
            && self.path_deviation.as_ref().is_none_or(|d| d.ok)
            && self.switches.as_ref().is_none_or(|s| s.ok)
    }
}

pub(super) struct Builder<'a> {
    stage: &'a Stage,
    period_s: f64,
    rows: Vec<LimitRow>,
}

impl<'a> Builder<'a> {
    pub(crate) fn new(stage: &'a Stage, period_s: f64) -> Self {
        Builder {
            stage,
            period_s,
            rows: Vec::new(),
        }
    }

    fn push(
        &mut self,
        axis: &str,
        quantity: Quantity,
        peak: f64,
        limit: Option<f64>,
        slack: f64,
        at_s: f64,
    ) {
        let verifiable = limit.is_none_or(|l| slack <= UNVERIFIABLE_SLACK_SHARE * l.abs());
        // Where the slack dwarfs the limit, computed positions carry a few ulps of rounding,
        // not the half ulp the slack assumes: a peak within a few slacks is that noise, and
        // the row is unverifiable, not exceeded (at 10 MHz x jounce read 1.07 slacks).
        let noise = if verifiable {
            slack
        } else {
            UNVERIFIABLE_NOISE_FACTOR * slack
        };
        let (utilisation, ok) = match limit {
            Some(l) => (
                Some(if l > 0.0 {
                    peak / l
                } else if peak > 0.0 {
                    f64::INFINITY
                } else {
                    0.0
                }),
                peak <= l + l.abs() * LIMIT_REL_TOL + noise,
            ),
            None => (None, !peak.is_nan()),
        };
        self.rows.push(LimitRow {
            axis: axis.to_string(),
            quantity,
            peak,
            limit,
            utilisation,
            at_s,
            ok,
            verifiable,
        });
    }

    pub(crate) fn period(&mut self, worst: f64, at_s: f64, announced: Option<f64>) {
        self.push(
            "time",
            Quantity::Period,
            worst,
            Some(PERIOD_REL_TOL),
            0.0,
            at_s,
        );
        if let Some(p) = announced {
            let rel = (p / self.period_s - 1.0).abs();
            self.push(
                "time",
                Quantity::HeaderPeriod,
                rel,
                Some(PERIOD_REL_TOL),
                0.0,
                0.0,
            );
        }
    }

    pub(crate) fn travel(&mut self, axis: usize, min: f64, max: f64, t0: f64, x_max: f64) {
        let name = AXIS_NAMES[axis];
        let slack = 4.0 * f64::EPSILON * x_max;
        match &self.stage.axes[axis] {
            Some(a) => {
                let [lo, hi] = a.travel;
                let span = hi - lo;
                // As excursions across the travel: ≤ 1 inside.
                self.push(
                    name,
                    Quantity::TravelMin,
                    (hi - min) / span,
                    Some(1.0),
                    slack / span,
                    t0,
                );
                self.push(
                    name,
                    Quantity::TravelMax,
                    (max - lo) / span,
                    Some(1.0),
                    slack / span,
                    t0,
                );
            }
            None => self.push(name, Quantity::Still, max - min, Some(0.0), slack, t0),
        }
    }

    pub(crate) fn rest(&mut self, axis: usize, start: f64, end: f64, t_end: f64) {
        let Some(a) = &self.stage.axes[axis] else {
            return;
        };
        let bound = a.acceleration * self.period_s;
        let name = AXIS_NAMES[axis];
        self.push(name, Quantity::StartAtRest, start, Some(bound), 0.0, 0.0);
        self.push(name, Quantity::EndAtRest, end, Some(bound), 0.0, t_end);
    }

    pub(crate) fn derivative(
        &mut self,
        axis: usize,
        order: usize,
        peak: f64,
        at_s: f64,
        slack: f64,
    ) {
        let Some(a) = &self.stage.axes[axis] else {
            return;
        };
        let limit = a.limit(order);
        self.push(
            AXIS_NAMES[axis],
            Quantity::DERIVATIVES[order - 1],
            peak,
            limit,
            slack,
            at_s,
        );
    }

    pub(crate) fn piezo(&mut self, axis: usize, util: f64, at_s: f64, accel_slack: f64) {
        let Some(a) = &self.stage.axes[axis] else {
            return;
        };
        let Some(p) = &a.piezo else { return };
        // Rounding of the acceleration estimate, as a share of the blocked force.
        let slack =
            p.moving_mass_kg * accel_slack * self.stage.metres_per_unit() / p.blocked_force_n;
        self.push(
            AXIS_NAMES[axis],
            Quantity::PiezoForce,
            util,
            Some(1.0),
            slack,
            at_s,
        );
    }

    pub(crate) fn feed(&mut self, peak: f64, at_s: f64, slack: f64) {
        if let Some(f) = self.stage.feed {
            self.push("path", Quantity::Feed, peak, Some(f), slack, at_s);
        } else {
            self.push("path", Quantity::Feed, peak, None, slack, at_s);
        }
    }

    pub(crate) fn finish(
        self,
        format: &str,
        samples: u64,
        duration_s: f64,
        deviation: Option<PathDeviation>,
    ) -> CheckReport {
        CheckReport {
            ok: self.rows.iter().all(LimitRow::holds),
            format: format.to_string(),
            samples,
            period_s: self.period_s,
            duration_s,
            max_path_deviation: deviation.as_ref().map(|d| d.distance),
            max_path_deviation_at_s: deviation.as_ref().map(|d| d.at_s),
            path_deviation: deviation,
            rows: self.rows,
            switches: None,
        }
    }
}

impl CheckReport {
    /// The human-readable table.
    pub fn table(&self, unit: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} samples ({}), period {} s, duration {:.6} s",
            self.samples, self.format, self.period_s, self.duration_s
        );
        let _ = writeln!(
            s,
            "{:<5} {:<14} {:>14} {:>14} {:>8}  {:>10}  result",
            "axis", "quantity", "peak", "limit", "util", "at (s)"
        );
        for r in &self.rows {
            let limit = r.limit.map_or("-".to_string(), |l| format!("{l:.6e}"));
            let util = r
                .utilisation
                .map_or("-".to_string(), |u| format!("{:.1}%", 100.0 * u));
            let _ = writeln!(
                s,
                "{:<5} {:<14} {:>14.6e} {:>14} {:>8}  {:>10.6}  {}",
                r.axis,
                r.quantity.name(),
                r.peak,
                limit,
                util,
                r.at_s,
                match (r.ok, r.verifiable) {
                    (false, _) => "EXCEEDED",
                    (true, true) => "ok",
                    (true, false) => "UNVERIFIABLE at this rate",
                }
            );
        }
        let blind: Vec<String> = self
            .rows
            .iter()
            .filter(|r| r.ok && !r.verifiable)
            .map(|r| format!("{} {}", r.axis, r.quantity))
            .collect();
        if !blind.is_empty() {
            let _ = writeln!(
                s,
                "unverifiable at this rate: {} (the rounding of the positions, 2ⁿ·ε·|x|/Tⁿ, \
                 is above {} % of the limit)",
                blind.join(", "),
                100.0 * UNVERIFIABLE_SLACK_SHARE
            );
        }
        if let Some(d) = &self.path_deviation {
            let [x, y, z] = d.nearest;
            let _ = writeln!(
                s,
                "largest distance from the programmed path: {:.3e} {unit} at {:.6} s ({}; \
                 nearest programmed point ({x:.6}, {y:.6}, {z:.6}) {unit}, {})",
                d.distance,
                d.at_s,
                d.setpoints,
                d.program
                    .clone()
                    .unwrap_or_else(|| format!("program line {}", d.program_line))
            );
            if let Some(limit) = d.limit {
                let _ = writeln!(
                    s,
                    "path deviation limit {limit:.3e} {unit}: {}",
                    if d.ok { "ok" } else { "EXCEEDED" }
                );
            }
        }
        if let Some(sw) = &self.switches {
            sw.write_table(&mut s);
        }
        let rows_hold = self.rows.iter().all(LimitRow::holds);
        let _ = writeln!(
            s,
            "{}",
            if self.ok {
                "all limits hold"
            } else if !self.rows.iter().all(|r| r.ok) {
                "LIMITS EXCEEDED"
            } else if !rows_hold {
                "LIMITS NOT VERIFIED"
            } else if self.switches.as_ref().is_some_and(|sw| !sw.ok) {
                "SWITCHES MISPLACED"
            } else {
                "PATH DEVIATION EXCEEDED"
            }
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::Quantity;

    #[test]
    fn time_orders_of_checked_quantities() {
        let table = [
            (Quantity::Velocity, Some(1)),
            (Quantity::Feed, Some(1)),
            (Quantity::Acceleration, Some(2)),
            (Quantity::PiezoForce, Some(2)),
            (Quantity::Jerk, Some(3)),
            (Quantity::Jounce, Some(4)),
            (Quantity::Crackle, Some(5)),
            (Quantity::TravelMax, None),
            (Quantity::StartAtRest, None),
        ];
        for (q, want) in table {
            assert_eq!(q.time_order(), want, "{q}");
        }
    }

    #[test]
    fn json_names_are_the_stable_ones() {
        for q in Quantity::DERIVATIVES
            .into_iter()
            .chain([Quantity::PiezoForce])
        {
            assert_eq!(
                serde_json::to_string(&q).unwrap(),
                format!("\"{}\"", q.name())
            );
        }
    }
}
