//! Servo-rate verification of a planned trajectory, as the stage will see it, and its last-resort
//! repair.
//!
//! The planner checks its constraints on the continuous derivatives (plus a model of what the
//! servo sees at segment joints). The setpoint file is what counts: this step samples the
//! trajectory at the servo period exactly as the emitter does and runs the independent checker
//! ([`crate::check`]) on those samples, in memory. If a limit is exceeded, the sections playing
//! where it is exceeded are slowed in time, each alone (sections are rest to rest): with
//! u̇ → u̇/λ every n-th time derivative scales by λ⁻ⁿ, so λ = max Uₙ^(1/n) restores the
//! continuous limits. Only when local rounds do not converge is the whole motion slowed
//! uniformly (the last resort, named in the repairs). At toolpath joints the sampled jounce and
//! crackle are ≈ Δj/T and Δj/T² with Δj ∝ u̇³, which scale only as λ⁻³, so orders above 3 use
//! the exponent 1/3. The loop re-checks until the samples pass; a trajectory that still fails
//! is an error, never emitted.

use crate::check::input::{Row, RowSource};
use crate::check::report::Quantity;
use crate::check::{self, CheckError, CheckReport};
use crate::path::Toolpath;
use crate::stage::Stage;
use crate::trajectory::{Section, Trajectory, TrajectoryError};

/// Extra slow-down on top of the measured excess, so that one round usually suffices.
const SLOWDOWN_MARGIN: f64 = 1e-3;
/// Rounds of local (per-section) slow-down before the uniform last resort…
const LOCAL_ROUNDS: usize = 24;
/// …and rounds in all before giving up.
const MAX_ROUNDS: usize = LOCAL_ROUNDS + 8;

/// Why a plan's servo-rate samples could not be made to pass the independent check.
#[derive(Debug, thiserror::Error)]
pub enum ServoCheckError {
    /// The planned sections do not form a trajectory.
    #[error("the planned trajectory is invalid: {0}")]
    Trajectory(#[from] TrajectoryError),
    /// The checker could not run on the samples.
    #[error("verifying the planned samples: {0}")]
    Check(#[from] CheckError),
    /// A limit is exceeded that a uniform slow-down does not reduce (travel, period, …).
    #[error(
        "the planned samples violate {quantity} of axis {axis} ({util:.1} % of the limit), which slowing down cannot fix"
    )]
    NotBySlowing {
        /// Axis of the failing row (`x`, `y`, `z`, `path`, `time`).
        axis: String,
        /// What fails.
        quantity: Quantity,
        /// Its utilisation, in per cent of the limit.
        util: f64,
    },
    /// Still over a limit after the last slow-down round.
    #[error("the planned samples still exceed the limits after {MAX_ROUNDS} slow-downs")]
    StillViolated,
}

/// A trajectory whose servo-rate samples pass every limit.
pub(crate) struct Verified {
    pub trajectory: Trajectory,
    pub report: CheckReport,
    /// The effective time-scaling factor: the stretched over the planned duration of the
    /// moves (1 when the plan passed as it was).
    pub slowdown: f64,
    /// One line per slow-down round: what was exceeded and by how much.
    pub repairs: Vec<String>,
    /// Wall time of the check and its repairs, seconds.
    pub elapsed_s: f64,
}

/// Samples `sections` at the stage's servo period and repairs violations of limits of order
/// ≤ `max_order` (2 for the time-optimal reference, whose jerk is unbounded by design).
///
/// Repair is local first: the sections whose samples carry an excess (those playing during the
/// o·T window of the offending o-th difference) are slowed, each by its own factor, and only
/// they; the other sections keep their time (sections are rest to rest, so each can be
/// stretched alone). After [`LOCAL_ROUNDS`] rounds that have not cleared everything, the whole
/// motion is slowed uniformly, the named last resort.
pub(crate) fn verify(
    sections: Vec<Section>,
    toolpath: &Toolpath,
    stage: &Stage,
    max_order: usize,
) -> Result<Verified, ServoCheckError> {
    let started = std::time::Instant::now();
    let is_move: Vec<bool> = sections
        .iter()
        .map(|s| !matches!(s, Section::Hold { .. }))
        .collect();
    // The time tables are built once; each round plays them time-scaled (exact, no rebuild).
    let base = Trajectory::try_new(sections)?;
    let durations: Vec<f64> = (0..is_move.len())
        .map(|i| base.section_duration_s(i))
        .collect();
    let mut scale = vec![1.0; is_move.len()];
    let mut repairs = Vec::new();
    let period_s = stage.period_s();
    for round in 0..MAX_ROUNDS {
        let trajectory = base.time_scaled(&scale);
        let report = check_samples(&trajectory, toolpath, stage)?;
        let excesses = excesses(&report, max_order)?;
        if excesses.is_empty() {
            let planned: f64 = durations.iter().sum();
            let stretched: f64 = (0..is_move.len())
                .map(|i| {
                    if is_move[i] {
                        durations[i] * scale[i]
                    } else {
                        durations[i]
                    }
                })
                .sum();
            return Ok(Verified {
                trajectory,
                report,
                slowdown: if planned > 0.0 {
                    stretched / planned
                } else {
                    1.0
                },
                repairs,
                elapsed_s: started.elapsed().as_secs_f64(),
            });
        }
        if round < LOCAL_ROUNDS {
            // Every section with an excess, not only the worst one per row of the report.
            let local = section_excesses(&trajectory, toolpath, stage, max_order);
            if !local.is_empty() {
                let count = local.len();
                let mut worst: f64 = 1.0;
                for (i, factor) in local {
                    let f = factor * (1.0 + SLOWDOWN_MARGIN);
                    scale[i] *= f;
                    worst = worst.max(f);
                }
                repairs.push(format!(
                    "servo-rate samples exceeded {} (worst of the report): {count} section(s) slowed where the excesses are, by at most {:.4} % (local)",
                    excesses[0].what,
                    (worst - 1.0) * 100.0
                ));
                continue;
            }
            for e in &excesses {
                let window_s = e.order as f64 * period_s;
                let first = trajectory.section_at(e.at_s - window_s);
                let last = trajectory.section_at(e.at_s);
                for f in &mut scale[first..=last] {
                    *f *= e.factor * (1.0 + SLOWDOWN_MARGIN);
                }
                repairs.push(format!(
                    "servo-rate samples exceeded {} at t = {:.6} s: section{} {} slowed by {:.4} % (local)",
                    e.what,
                    e.at_s,
                    if first == last { "" } else { "s" },
                    if first == last { format!("{first}") } else { format!("{first}–{last}") },
                    (e.factor * (1.0 + SLOWDOWN_MARGIN) - 1.0) * 100.0
                ));
            }
        } else {
            let worst = excesses.iter().fold(1.0, |w, e| e.factor.max(w)) * (1.0 + SLOWDOWN_MARGIN);
            for f in &mut scale {
                *f *= worst;
            }
            repairs.push(format!(
                "servo-rate samples exceeded {} after {LOCAL_ROUNDS} local rounds: the whole motion slowed by {:.4} % (last resort)",
                excesses[0].what,
                (worst - 1.0) * 100.0
            ));
        }
    }
    Err(ServoCheckError::StillViolated)
}

/// Per move section, the time-scaling factor that clears the largest excess of its own servo
/// samples: per-axis backward differences Δⁿx/Tⁿ (n ≤ `max_order`, as the checker forms them)
/// against the stage's limits, each excess charged to the sections playing during its n·T
/// window. Orders above 3 scale as λ⁻³ at joints (see the module docs), so their factor is
/// U^(1/3). The checker stays the judge; this only says where to repair.
fn section_excesses(
    trajectory: &Trajectory,
    toolpath: &Toolpath,
    stage: &Stage,
    max_order: usize,
) -> Vec<(usize, f64)> {
    let period_s = stage.period_s();
    let orders = max_order.min(5);
    let limits: [[Option<f64>; 6]; 3] = std::array::from_fn(|axis| {
        std::array::from_fn(|o| stage.axes[axis].as_ref().and_then(|a| a.limit(o)))
    });
    let mut factor: std::collections::BTreeMap<usize, f64> = Default::default();
    let mut ring = [[0.0f64; 3]; 6];
    for (k, (t, u, _)) in trajectory.samples(period_s).enumerate() {
        let x = toolpath.position(u);
        ring.rotate_right(1);
        ring[0] = [x[0], x[1], x[2]];
        for n in 1..=orders.min(k) {
            for (axis, lim) in limits.iter().enumerate() {
                let Some(limit) = lim[n] else { continue };
                let diff = backward_difference(&ring, n, axis) / period_s.powi(n as i32);
                let util = diff.abs() / limit;
                // Above the checker's own rounding allowance (2ⁿ·ε·|x|/Tⁿ), with room.
                let allowance = ROUNDING_ROOM * 2f64.powi(n as i32) * f64::EPSILON * x.abs().max()
                    / period_s.powi(n as i32)
                    / limit;
                if util > 1.0 + allowance {
                    let f = util.powf(1.0 / n.min(3) as f64);
                    let first = trajectory.section_at(t - n as f64 * period_s);
                    let last = trajectory.section_at(t);
                    for i in first..=last {
                        let e = factor.entry(i).or_insert(1.0);
                        *e = e.max(f);
                    }
                }
            }
        }
    }
    factor.into_iter().collect()
}

/// Room on the rounding allowance when deciding where to repair.
const ROUNDING_ROOM: f64 = 4.0;

/// Δⁿ of axis `axis` over the ring of the last six positions (ring[0] the newest).
fn backward_difference(ring: &[[f64; 3]; 6], n: usize, axis: usize) -> f64 {
    const BINOMIAL: [[f64; 6]; 6] = [
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 2.0, 1.0, 0.0, 0.0, 0.0],
        [1.0, 3.0, 3.0, 1.0, 0.0, 0.0],
        [1.0, 4.0, 6.0, 4.0, 1.0, 0.0],
        [1.0, 5.0, 10.0, 10.0, 5.0, 1.0],
    ];
    let mut sum = 0.0;
    for j in 0..=n {
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        sum += sign * BINOMIAL[n][j] * ring[j][axis];
    }
    sum
}

/// One excess found in the samples: the time-scaling factor that clears it, where, what.
struct Excess {
    factor: f64,
    order: usize,
    at_s: f64,
    what: String,
}

fn check_samples(
    trajectory: &Trajectory,
    toolpath: &Toolpath,
    stage: &Stage,
) -> Result<CheckReport, CheckError> {
    let mut rows = TrajectoryRows::new(trajectory, toolpath, stage.period_s());
    check::check("planned trajectory", &mut rows, stage, None, None)
}

/// Every excess of the report (one per axis and quantity, at its peak), worst first; an
/// excess that time scaling cannot fix is an error.
fn excesses(report: &CheckReport, max_order: usize) -> Result<Vec<Excess>, ServoCheckError> {
    let mut out = Vec::new();
    // An order the samples cannot resolve (its rounding, 2ⁿ·ε·|x|/Tⁿ, is a sizeable share of
    // the limit) shows that rounding, not the motion: slowing down cannot lower it (at 10 MHz
    // it slowed a line 13× for nothing); the planner's own dense check holds that order.
    for row in report.rows.iter().filter(|r| !r.ok && r.verifiable) {
        let util = row.utilisation.unwrap_or(f64::INFINITY);
        let Some(order) = row.quantity.time_order() else {
            return Err(ServoCheckError::NotBySlowing {
                axis: row.axis.clone(),
                quantity: row.quantity,
                util: util * 100.0,
            });
        };
        if order > max_order {
            continue;
        }
        out.push(Excess {
            factor: util.max(1.0).powf(1.0 / order.min(3) as f64),
            order,
            at_s: row.at_s,
            what: format!(
                "{} of axis {} ({:.2} %)",
                row.quantity,
                row.axis,
                util * 100.0
            ),
        });
    }
    out.sort_by(|a, b| b.factor.total_cmp(&a.factor));
    Ok(out)
}

/// The emitter's samples as rows for the checker: positions x = P(u(t)) at t = k·T, computed
/// `SAMPLE_BATCH` at a time in parallel (`Trajectory::sample_batch`: the same samples the
/// emitter writes).
pub(crate) struct TrajectoryRows<'a> {
    trajectory: &'a Trajectory,
    toolpath: &'a Toolpath,
    period_s: f64,
    total: u64,
    next: u64,
    batch: std::vec::IntoIter<Row>,
}

impl<'a> TrajectoryRows<'a> {
    /// The samples t = k·`period_s`, k = 0 ..= ⌈D/T⌉, of `trajectory` on `toolpath`.
    pub(crate) fn new(
        trajectory: &'a Trajectory,
        toolpath: &'a Toolpath,
        period_s: f64,
    ) -> TrajectoryRows<'a> {
        TrajectoryRows {
            trajectory,
            toolpath,
            period_s,
            total: trajectory.sample_count(period_s),
            next: 0,
            batch: Vec::new().into_iter(),
        }
    }
}

impl RowSource for TrajectoryRows<'_> {
    fn next_row(&mut self) -> Result<Option<Row>, CheckError> {
        if self.batch.len() == 0 && self.next < self.total {
            let end = (self.next + crate::trajectory::SAMPLE_BATCH).min(self.total);
            let rows = self
                .trajectory
                .sample_batch(self.period_s, self.next..end, |t, u, _| Row {
                    t,
                    x: self.toolpath.position(u).into(),
                });
            self.next = end;
            self.batch = rows.into_iter();
        }
        Ok(self.batch.next())
    }
    fn format(&self) -> &'static str {
        "trajectory"
    }
}
