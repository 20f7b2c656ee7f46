//! Servo-rate verification of a planned trajectory, as the stage will see it, and its last-resort
//! repair.
//!
//! The planner checks its constraints on the continuous derivatives (plus a model of what the
//! servo sees at segment joints). The setpoint file is what counts: this step samples the
//! trajectory at the servo period exactly as the emitter does and runs the independent checker
//! ([`crate::check`]) on those samples, in memory. If a limit is exceeded, the whole motion is
//! slowed uniformly in time: with u̇ → u̇/λ every n-th time derivative scales by λ⁻ⁿ, so
//! λ = max Uₙ^(1/n) restores the continuous limits. At toolpath joints the sampled jounce and
//! crackle are ≈ Δj/T and Δj/T² with Δj ∝ u̇³, which scale only as λ⁻³, so orders above 3 use
//! the exponent 1/3. The loop re-checks until the samples pass; a trajectory that still fails
//! is an error, never emitted.

use crate::check::input::{Row, RowSource};
use crate::check::report::Quantity;
use crate::check::{self, CheckError, CheckReport};
use crate::kinematics::UMotion;
use crate::path::Toolpath;
use crate::stage::Stage;
use crate::trajectory::{Profile, Section, Trajectory, TrajectoryError};
use std::sync::Arc;

/// Extra slow-down on top of the measured excess, so that one round usually suffices.
const SLOWDOWN_MARGIN: f64 = 1e-3;
/// Rounds of slow-down before giving up.
const MAX_ROUNDS: usize = 8;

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
    pub(crate) trajectory: Trajectory,
    pub(crate) report: CheckReport,
    /// The uniform time-scaling factor applied (1 when the plan passed as it was).
    pub(crate) slowdown: f64,
    /// One line per slow-down round: what was exceeded and by how much.
    pub(crate) repairs: Vec<String>,
}

/// Samples `sections` at the stage's servo period and repairs violations of limits of order
/// ≤ `max_order` (2 for the time-optimal reference, whose jerk is unbounded by design).
pub(crate) fn verify(
    sections: Vec<Section>,
    toolpath: &Toolpath,
    stage: &Stage,
    max_order: usize,
) -> Result<Verified, ServoCheckError> {
    let shared: Vec<Shared> = sections.into_iter().map(Shared::from).collect();
    let mut slowdown = 1.0;
    let mut repairs = Vec::new();
    for _ in 0..MAX_ROUNDS {
        let trajectory = Trajectory::try_new(shared.iter().map(|s| s.scaled(slowdown)).collect())?;
        let report = check_samples(&trajectory, toolpath, stage)?;
        match required_slowdown(&report, max_order)? {
            None => {
                return Ok(Verified {
                    trajectory,
                    report,
                    slowdown,
                    repairs,
                });
            }
            Some((factor, what)) => {
                slowdown *= factor * (1.0 + SLOWDOWN_MARGIN);
                repairs.push(format!(
                    "servo-rate samples exceeded {what}: the whole motion slowed by {:.4} %",
                    (slowdown - 1.0) * 100.0
                ));
            }
        }
    }
    Err(ServoCheckError::StillViolated)
}

fn check_samples(
    trajectory: &Trajectory,
    toolpath: &Toolpath,
    stage: &Stage,
) -> Result<CheckReport, CheckError> {
    let mut rows = TrajectoryRows {
        samples: Box::new(trajectory.samples(stage.period_s())),
        toolpath,
    };
    check::check("planned trajectory", &mut rows, stage, None)
}

/// The factor to slow down by, and a description of the worst excess; `None` when all hold.
fn required_slowdown(
    report: &CheckReport,
    max_order: usize,
) -> Result<Option<(f64, String)>, ServoCheckError> {
    let mut worst: Option<(f64, String)> = None;
    for row in report.rows.iter().filter(|r| !r.ok) {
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
        let factor = util.max(1.0).powf(1.0 / order.min(3) as f64);
        if worst.as_ref().is_none_or(|(f, _)| factor > *f) {
            let what = format!(
                "{} of axis {} ({:.2} %)",
                row.quantity,
                row.axis,
                util * 100.0
            );
            worst = Some((factor, what));
        }
    }
    Ok(worst)
}

/// The emitter's samples as rows for the checker: positions x = P(u(t)) at t = k·T.
struct TrajectoryRows<'a> {
    samples: Box<dyn Iterator<Item = (f64, f64, UMotion)> + 'a>,
    toolpath: &'a Toolpath,
}

impl RowSource for TrajectoryRows<'_> {
    fn next_row(&mut self) -> Result<Option<Row>, CheckError> {
        Ok(self.samples.next().map(|(t, u, _)| Row {
            t,
            x: self.toolpath.position(u).into(),
        }))
    }
    fn format(&self) -> &'static str {
        "trajectory"
    }
}

/// A section whose profile can be reused across slow-down rounds.
enum Shared {
    Move(Arc<dyn Profile>),
    Hold { u: f64, duration_s: f64 },
}

impl From<Section> for Shared {
    fn from(s: Section) -> Self {
        match s {
            Section::Move(p) => Shared::Move(Arc::from(p)),
            Section::Hold { u, duration_s } => Shared::Hold { u, duration_s },
        }
    }
}

impl Shared {
    fn scaled(&self, slowdown: f64) -> Section {
        match self {
            Shared::Move(p) => Section::Move(Box::new(TimeScaled {
                inner: Arc::clone(p),
                slowdown,
            })),
            Shared::Hold { u, duration_s } => Section::Hold {
                u: *u,
                duration_s: *duration_s,
            },
        }
    }
}

/// The same path speed profile played λ times slower: u̇ → u̇/λ, u⁽ⁿ⁾ → u⁽ⁿ⁾/λⁿ.
struct TimeScaled {
    inner: Arc<dyn Profile>,
    slowdown: f64,
}

impl Profile for TimeScaled {
    fn u_range(&self) -> (f64, f64) {
        self.inner.u_range()
    }
    fn motion(&self, u: f64) -> UMotion {
        let mut m = self.inner.motion(u);
        let mut scale = 1.0;
        for d in m.0.iter_mut() {
            scale /= self.slowdown;
            *d *= scale;
        }
        m
    }
    fn rest_exponent(&self) -> f64 {
        self.inner.rest_exponent()
    }
}
