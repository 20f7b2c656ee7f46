//! The independent verifier: reads only the samples (CSV or binary) and checks them against a
//! stage, as the servo would see them.
//!
//! Checks, each a row of the report:
//! - `period`: t_k = t₀ + k·T with T the stage's servo period (|error| ≤ `PERIOD_REL_TOL`·T
//!   plus float rounding of t), and a binary header's period equal to T;
//! - `travel`: every present axis stays inside its travel; an absent axis does not move;
//! - `start at rest` / `end at rest`: |x₁ − x₀|/T and |x_N − x_{N−1}|/T at most a_max·T, the
//!   speed a stage at rest can reach in one period;
//! - per axis `velocity` … `crackle`: backward differences Δⁿx/Tⁿ (see `differences`) with
//!   the stage held at the first sample before the start and at the last after the end (as it
//!   is), against the axis limits;
//! - `piezo force`: F = m·a + c·v + k·δ + F_p with v = (x_{k+1} − x_{k−1})/2T and
//!   a = (x_{k+1} − 2x_k + x_{k−1})/T² at x_k, inside [0, F_b(1 − δ/δ_f)] (see
//!   `crate::stage::piezo`); utilisation F/F_max, or 1 + |F|/F_max when F < 0;
//! - `feed`: the tangential speed |Δx|/T against `stage.feed`;
//! - with a program, the largest distance of a sample from the programmed path, where it is
//!   (the setpoint row, the nearest program point and its source line), and against a limit
//!   when one is given ([`CheckReport::limit_path_deviation`]).
//!
//! A limit holds when peak ≤ limit·(1 + [`LIMIT_REL_TOL`]) + the rounding slack of the
//! difference (2ⁿ·ε·|x|max/Tⁿ). Where that slack exceeds [`UNVERIFIABLE_SLACK_SHARE`] of the
//! limit (high orders at high sample rates: at 10 MHz the jerk slack of a 100 µm stage is
//! 1.8e8 µm/s³), the samples cannot show that the limit holds: the row is reported
//! "unverifiable at this rate" and the report is not ok.
//!
//! Non-finite samples (NaN, ±inf in t, x, y or z) and a binary header whose period is not a
//! finite number > 0 are errors (the file cannot be checked), as in CSV.

pub mod deviation;
pub(crate) mod differences;
pub mod input;
mod merge;
pub(crate) mod report;
pub mod switches;

use crate::emit::bin::BinError;
use crate::path::Toolpath;
use crate::stage::Stage;
use differences::{History, rounding_slack};
use input::{Row, RowSource};
use nalgebra::Vector3;
pub use report::{CheckReport, LimitRow, PathDeviation, Quantity};
pub use switches::{SwitchProblem, SwitchReport};

/// Relative slack on every limit for float rounding in the planner and in the file.
pub const LIMIT_REL_TOL: f64 = 1e-6;
/// Share of a limit above which the rounding slack of its difference makes the check blind to
/// an excess of that size: the row is then unverifiable.
pub const UNVERIFIABLE_SLACK_SHARE: f64 = 0.01;
/// On an unverifiable row, a peak within this many slacks above the limit counts as the
/// positions' rounding (computed positions carry a few ulps), not as an excess.
pub const UNVERIFIABLE_NOISE_FACTOR: f64 = 4.0;
/// Largest allowed deviation of a sample time from t₀ + k·T, relative to T.
pub const PERIOD_REL_TOL: f64 = 1e-9;
/// Held samples appended before the start and after the end: enough for every difference
/// order to see the boundary.
pub(crate) const PADDING: usize = 5;

/// Why a file could not be checked (exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    /// The file could not be read (its name, the I/O error).
    #[error("{0}: {1}")]
    Io(String, #[source] std::io::Error),
    /// The binary file is malformed (its name, the decoder's error).
    #[error("{0}: {1}")]
    Binary(String, #[source] BinError),
    /// A CSV header or row could not be read (located at the offending line).
    #[error("{0}")]
    Malformed(Box<crate::diag::Diagnostic>),
    /// The file holds no samples (its name).
    #[error("{0}: no samples")]
    Empty(String),
    /// A sample holds a NaN or infinite value.
    #[error("{name}: frame {frame}: `{column}` is {value}, not a finite number")]
    NonFinite {
        /// The file's name.
        name: String,
        /// 0-based frame index.
        frame: u64,
        /// The column holding it.
        column: &'static str,
        /// The value read.
        value: f64,
    },
    /// A sample's value is refused where no source line shows it (a binary frame, generated
    /// rows).
    #[error("{name}: sample {sample}{}: {message}", byte_offset.map_or(String::new(), |b| format!(" (its value at byte offset {b})")))]
    AtSample {
        /// The file's name.
        name: String,
        /// 0-based sample (frame) index.
        sample: u64,
        /// Byte offset of the offending value in the file, when it is a file.
        byte_offset: Option<u64>,
        /// What is wrong.
        message: String,
    },
    /// The binary header's sample period is not a finite positive number.
    #[error("{name}: the header's sample period is {period_s} s (expected a finite number > 0)")]
    BadPeriod {
        /// The file's name.
        name: String,
        /// The period read (s).
        period_s: f64,
    },
}

/// A running peak and when it happened.
#[derive(Debug, Clone, Copy)]
struct Peak {
    value: f64,
    at_s: f64,
}

impl Peak {
    fn new() -> Self {
        Peak {
            value: 0.0,
            at_s: 0.0,
        }
    }
    fn add(&mut self, value: f64, t: f64) {
        if value > self.value || value.is_nan() {
            *self = Peak { value, at_s: t };
        }
    }
}

/// Streams rows through all checks.
struct Verifier<'a> {
    stage: &'a Stage,
    period_s: f64,
    hist: [History; 3],
    k: u64,
    t0: f64,
    last: Option<Row>,
    prev_x: [f64; 3],
    /// `peaks[axis][order − 1]` for orders 1 … 5; `[axis][5]` the piezo utilisation.
    peaks: [[Peak; 6]; 3],
    feed: Peak,
    period_error: Peak,
    min: [f64; 3],
    max: [f64; 3],
    start_speed: [f64; 3],
    end_speed: [f64; 3],
    path: Option<deviation::PathDistance<'a>>,
    deviation: Peak,
    /// Where the largest deviation is: (row index, the row's line in the file, nearest
    /// program piece and parameter).
    deviation_at: Option<(u64, Option<usize>, (usize, f64))>,
}

impl<'a> Verifier<'a> {
    fn new(stage: &'a Stage, program: Option<&'a Toolpath>) -> Self {
        Verifier {
            stage,
            period_s: stage.period_s(),
            hist: [History::default(); 3],
            k: 0,
            t0: 0.0,
            last: None,
            prev_x: [0.0; 3],
            peaks: [[Peak::new(); 6]; 3],
            feed: Peak::new(),
            period_error: Peak::new(),
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
            start_speed: [0.0; 3],
            end_speed: [0.0; 3],
            path: program.map(deviation::PathDistance::new),
            deviation: Peak::new(),
            deviation_at: None,
        }
    }

    /// Adds the next row; `line` is where the file holds it (text formats).
    fn add(&mut self, row: Row, line: Option<usize>) {
        if self.k == 0 {
            self.t0 = row.t;
            self.hist = row.x.map(History::held);
            self.prev_x = row.x;
        }
        let expected = self.t0 + self.k as f64 * self.period_s;
        let rounding = 4.0 * f64::EPSILON * row.t.abs().max(expected.abs());
        // Written out rather than `.max(0.0)`, which would turn a NaN time stamp into 0.
        let excess = (row.t - expected).abs() - rounding;
        let error = if excess > 0.0 || excess.is_nan() {
            excess / self.period_s
        } else {
            0.0
        };
        self.period_error.add(error, row.t);
        for axis in 0..3 {
            self.min[axis] = self.min[axis].min(row.x[axis]);
            self.max[axis] = self.max[axis].max(row.x[axis]);
            let speed = (row.x[axis] - self.prev_x[axis]).abs() / self.period_s;
            if self.k == 1 {
                self.start_speed[axis] = speed;
            }
            self.end_speed[axis] = speed;
        }
        if let Some(path) = &mut self.path {
            let d = path.distance(Vector3::from(row.x));
            if self.deviation_at.is_none() || d > self.deviation.value || d.is_nan() {
                self.deviation = Peak {
                    value: d,
                    at_s: row.t,
                };
                self.deviation_at = path.nearest().map(|nearest| (self.k, line, nearest));
            }
        }
        self.prev_x = row.x;
        self.step(row.x, row.t);
        self.k += 1;
        self.last = Some(row);
    }

    /// Pushes a position into the histories and records the differences ending there.
    fn step(&mut self, x: [f64; 3], t: f64) {
        let period = self.period_s;
        let mut v = Vector3::zeros();
        for (axis, &xa) in x.iter().enumerate() {
            let h = &mut self.hist[axis];
            h.push(xa);
            for order in 1..=5 {
                let d = h.derivative(order, period).abs();
                // Δⁿx_k is centred at t_k − nT/2.
                self.peaks[axis][order - 1].add(d, t - order as f64 * period / 2.0);
            }
            v[axis] = h.derivative(1, period);
            if let Some(util) = self.piezo_utilisation(axis) {
                self.peaks[axis][5].add(util, t - period);
            }
        }
        self.feed.add(v.norm(), t - period / 2.0);
    }

    fn piezo_utilisation(&self, axis: usize) -> Option<f64> {
        let piezo = self.stage.axes[axis].as_ref()?.piezo.as_ref()?;
        let h = &self.hist[axis];
        let (x_next, x, x_prev) = (h.back(0), h.back(1), h.back(2));
        let v = (x_next - x_prev) / (2.0 * self.period_s);
        let a = (x_next - 2.0 * x + x_prev) / (self.period_s * self.period_s);
        let mpu = self.stage.metres_per_unit();
        let force = piezo.required_force_n(x, v, a, mpu);
        let (_, f_max) = piezo.envelope_n(x, mpu);
        Some(if f_max <= 0.0 {
            f64::INFINITY
        } else if force >= 0.0 {
            force / f_max
        } else {
            1.0 - force / f_max
        })
    }

    /// The largest deviation and where it is (`name`: the setpoint file's).
    fn path_deviation(&self, name: &str) -> Option<PathDeviation> {
        let path = self.path.as_ref()?;
        let (sample, line, (piece, s)) = self.deviation_at?;
        let segment = &path.toolpath().segments[piece];
        Some(PathDeviation {
            distance: self.deviation.value,
            at_s: self.deviation.at_s,
            sample,
            setpoints: match line {
                Some(line) => format!("{name}:{line}"),
                None => format!("{name}: frame {sample}"),
            },
            program_line: segment.meta.line,
            program: None,
            nearest: segment.curve.position(s).into(),
            limit: None,
            ok: true,
        })
    }

    fn finish(mut self, name: &str, format: &str, announced_period_s: Option<f64>) -> CheckReport {
        let last = self.last.expect("at least one row");
        for i in 1..=PADDING {
            self.step(last.x, last.t + i as f64 * self.period_s);
        }
        let duration_s = last.t - self.t0;
        let mut b = report::Builder::new(self.stage, self.period_s);
        b.period(
            self.period_error.value,
            self.period_error.at_s,
            announced_period_s,
        );
        for axis in 0..3 {
            let x_max = self.min[axis].abs().max(self.max[axis].abs());
            b.travel(axis, self.min[axis], self.max[axis], self.t0, x_max);
            b.rest(axis, self.start_speed[axis], self.end_speed[axis], last.t);
            for order in 1..=5 {
                let p = self.peaks[axis][order - 1];
                let slack = rounding_slack(order, x_max, self.period_s);
                b.derivative(axis, order, p.value, p.at_s, slack);
            }
            let p = self.peaks[axis][5];
            b.piezo(
                axis,
                p.value,
                p.at_s,
                rounding_slack(2, x_max, self.period_s),
            );
        }
        let x_max = (0..3)
            .map(|a| self.min[a].abs().max(self.max[a].abs()))
            .fold(0.0, f64::max);
        b.feed(
            self.feed.value,
            self.feed.at_s,
            rounding_slack(1, x_max, self.period_s),
        );
        b.finish(format, self.k, duration_s, self.path_deviation(name))
    }
}

/// Checks every row of `source` against `stage` (and measures the distance from `program`'s
/// path when given; checks the switches of the output columns against `planned`'s when
/// given, see [`switches`]).
pub(crate) fn check(
    name: &str,
    source: &mut dyn RowSource,
    stage: &Stage,
    program: Option<&Toolpath>,
    planned: Option<&Toolpath>,
) -> Result<CheckReport, CheckError> {
    let mut v = Verifier::new(stage, program);
    let columns = source.output_columns();
    let mut switches = planned.map(|p| switches::SwitchCheck::new(p, &columns, stage.period_s()));
    while let Some(row) = source.next_row()? {
        let line = source.line();
        if let Some(s) = &mut switches {
            let sample = v.k;
            let at = || match line {
                Some(line) => format!("{name}:{line}"),
                None => format!("{name}: frame {sample}"),
            };
            s.add(row.t, row.x, source.output_values(), at);
        }
        v.add(row, line);
    }
    if v.k == 0 {
        return Err(CheckError::Empty(name.to_string()));
    }
    let mut report = v.finish(name, source.format(), source.announced_period_s());
    if let Some(s) = switches {
        report.switches = Some(s.finish());
        report.ok = report.holds();
    }
    Ok(report)
}

/// Opens and checks a stream (CSV or binary, auto-detected).
pub fn check_stream<'a>(
    name: &str,
    input: Box<dyn std::io::BufRead + 'a>,
    stage: &Stage,
    program: Option<&Toolpath>,
) -> Result<CheckReport, CheckError> {
    check_stream_planned(name, input, stage, program, None)
}

/// [`check_stream`], and with `planned` (the toolpath `plan` sampled, with its output
/// events) every switch of the file's `tool` and `dout<n>` columns against the program's
/// (see [`switches`]).
pub fn check_stream_planned<'a>(
    name: &str,
    input: Box<dyn std::io::BufRead + 'a>,
    stage: &Stage,
    program: Option<&Toolpath>,
    planned: Option<&Toolpath>,
) -> Result<CheckReport, CheckError> {
    let mut source = input::open(name, input)?;
    check(name, &mut *source, stage, program, planned)
}
