//! One part of a [`super::Trajectory`]: a move with its time table (kept whole, or compact:
//! rebuilt from its source whenever it is sampled) or a hold.

use super::table::MoveTable;
use super::timeline::TrajectoryError;
use super::{Profile, ProfileSource, Section};
use std::sync::Arc;

#[derive(Clone)]
pub(super) enum Part {
    Move(MoveTable),
    /// A move whose table is rebuilt from its source (and stretched by `slowdown`) while it
    /// is sampled, then dropped.
    Compact {
        source: Arc<dyn ProfileSource>,
        /// The table's pieces' right ends (8 bytes a piece: no refinement when rebuilt).
        ends_u: Arc<[f64]>,
        slowdown: f64,
        duration_s: f64,
    },
    Hold {
        u: f64,
    },
}

/// The table of a compact move as played: rebuilt on its pieces, stretched once by
/// `slowdown` (deterministic: every rebuild gives the same table, bit for bit).
fn compact_table(source: &dyn ProfileSource, ends_u: &[f64], slowdown: f64) -> MoveTable {
    let table = MoveTable::on_pieces(source.build(), ends_u);
    if slowdown == 1.0 {
        table
    } else {
        table.stretched(slowdown)
    }
}

/// The last compact move's table a sampler built: (part index, table).
pub(super) type BuiltTable = Option<(usize, MoveTable)>;

impl Part {
    /// The same part played `f` times slower (holds keep their time; a compact move is
    /// stretched once, by the product, when rebuilt).
    pub(super) fn scaled(&self, f: f64) -> Part {
        match self {
            Part::Move(table) if f != 1.0 => Part::Move(table.stretched(f)),
            Part::Compact {
                source,
                ends_u,
                slowdown,
                duration_s,
            } if f != 1.0 => Part::Compact {
                source: Arc::clone(source),
                ends_u: Arc::clone(ends_u),
                slowdown: slowdown * f,
                duration_s: duration_s * f,
            },
            other => other.clone(),
        }
    }

    /// A move's duration (`None` for a hold).
    pub(super) fn move_duration_s(&self) -> Option<f64> {
        match self {
            Part::Move(table) => Some(table.duration_s),
            Part::Compact { duration_s, .. } => Some(*duration_s),
            Part::Hold { .. } => None,
        }
    }

    pub(super) fn u_range(&self) -> (f64, f64) {
        match self {
            Part::Move(table) => table.profile.u_range(),
            Part::Compact { source, .. } => source.u_range(),
            Part::Hold { u } => (*u, *u),
        }
    }

    /// A move's table (`None` for a hold); a compact move's is built into `built` unless it
    /// holds this part's (`index`) already.
    pub(super) fn table<'a>(
        &'a self,
        index: usize,
        built: &'a mut BuiltTable,
    ) -> Option<&'a MoveTable> {
        match self {
            Part::Hold { .. } => None,
            Part::Move(table) => Some(table),
            Part::Compact {
                source,
                ends_u,
                slowdown,
                ..
            } => {
                if built.as_ref().map(|b| b.0) != Some(index) {
                    *built = Some((index, compact_table(&**source, ends_u, *slowdown)));
                }
                built.as_ref().map(|b| &b.1)
            }
        }
    }
}

/// The time table of move `index`, its range and its duration checked.
fn checked_table(index: usize, profile: Box<dyn Profile>) -> Result<MoveTable, TrajectoryError> {
    let (u0, u1) = profile.u_range();
    if !(u0.is_finite() && u1.is_finite() && u1 > u0) {
        return Err(TrajectoryError::BadRange { index, u0, u1 });
    }
    let table = MoveTable::build(profile);
    if !table.duration_s.is_finite() {
        return Err(TrajectoryError::InfiniteTime { index });
    }
    Ok(table)
}

/// Part `index` of a trajectory and its duration: a move's time table built (a compact move's
/// then reduced to its pieces' ends), a hold checked.
pub(super) fn build_part(index: usize, section: Section) -> Result<(Part, f64), TrajectoryError> {
    match section {
        Section::Move(profile) => {
            let table = checked_table(index, profile)?;
            let dt = table.duration_s;
            Ok((Part::Move(table), dt))
        }
        Section::Compact(source) => {
            let table = checked_table(index, source.build())?;
            let dt = table.duration_s;
            let Some(ends_u) = table.ends_u() else {
                return Ok((Part::Move(table), dt));
            };
            debug_assert_eq!(compact_table(&*source, &ends_u, 1.0).duration_s, dt);
            let part = Part::Compact {
                source,
                ends_u: ends_u.into(),
                slowdown: 1.0,
                duration_s: dt,
            };
            Ok((part, dt))
        }
        Section::Hold { u, duration_s } => {
            if !(duration_s >= 0.0 && duration_s.is_finite()) {
                return Err(TrajectoryError::BadHold { index, duration_s });
            }
            Ok((Part::Hold { u }, duration_s))
        }
    }
}
