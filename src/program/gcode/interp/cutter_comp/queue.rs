//! The state of cutter compensation and its queue of waiting moves (what
//! `interp/state.rs` holds; `cutter_comp/mod.rs` runs it).

use super::corner::Side;
use crate::path::{RestKind, SegmentMeta};
use crate::program::gcode::arc::Arc;
use crate::program::gcode::syntax::Word;
use nalgebra::Vector3;

/// The compensation state (LinuxCNC's `cutter_comp_*` settings and its canon queue).
#[derive(Debug, Clone, Default)]
pub(crate) struct CompState {
    /// G41 / G42 in force with a radius > 0.
    pub(crate) side: Option<Side>,
    /// The tool radius in stage units.
    pub(crate) radius: f64,
    /// The next XY move is the entry.
    pub(crate) first_move: bool,
    /// The programmed (uncompensated) end of the last move, machine coordinates, while
    /// compensation is on and until the move after G40 (what incremental and omitted
    /// coordinates refer to).
    pub(crate) programmed: Option<Vector3<f64>>,
    /// G40 after compensated moves: the next move must be straight.
    pub(crate) arc_not_allowed: bool,
    /// Moves waiting for the next XY move; the builder is at `endpoint`.
    pub(crate) queue: Vec<Queued>,
    pub(crate) endpoint: Vector3<f64>,
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum Queued {
    /// A straight move to `end`; `dir` its programmed XY direction (the gouge check).
    Line {
        end: Vector3<f64>,
        dir: [f64; 2],
        meta: SegmentMeta,
    },
    Arc {
        arc: Arc,
        turns: i64,
        meta: SegmentMeta,
        at: Word,
    },
    Rest(RestKind, usize),
}
