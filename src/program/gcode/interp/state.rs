//! The interpreter's state: the modal settings, the position, the offsets and the canned-cycle
//! settings that every part of the interpreter reads (`mod.rs` executes blocks; `values`,
//! `coordinates`, `straight`, `curves`, `cycles` and `cycle_strokes` add the methods of their
//! part).

use crate::diag::Diagnostic;
use crate::path::ToolpathBuilder;
use crate::program::ParseOptions;
use crate::program::gcode::codes::{Cycle, Motion, PathControl, Plane, Spindle};
use crate::program::gcode::params::Params;
use crate::units::LengthUnit;
use nalgebra::Vector3;
use std::collections::HashSet;

pub(crate) struct Interp<'s> {
    pub(crate) name: &'s str,
    pub(crate) source: &'s str,
    pub(crate) opts: ParseOptions,
    /// Current position in stage units.
    pub(crate) pos: Vector3<f64>,
    pub(crate) units: LengthUnit,
    pub(crate) absolute: bool,
    pub(crate) arc_absolute: bool,
    pub(crate) plane: Plane,
    pub(crate) motion: Option<Motion>,
    /// F as written (program units per minute).
    pub(crate) feed: Option<f64>,
    pub(crate) path: PathControl,
    pub(crate) blend_p: Option<f64>,
    pub(crate) blend_q: Option<f64>,
    /// (P, Q) of the previous block if it was a G5, in stage units.
    pub(crate) prev_pq: Option<[f64; 2]>,
    pub(crate) builder: ToolpathBuilder,
    pub(crate) warnings: Vec<Diagnostic>,
    pub(crate) warned: HashSet<String>,
    pub(crate) blocks: usize,
    pub(crate) last_line: usize,
    /// M2 / M30 seen: nothing after it runs.
    pub(crate) ended: bool,
    pub(crate) params: Params,
    pub(crate) offsets: Offsets,
    /// Axes held at 0 in the toolpath (absent from the stage, extra axes not an error).
    pub(crate) dropped: [bool; 3],
    /// The tool state of the Z rule (`--extra-axes tool`).
    pub(crate) tool_on: Option<bool>,
    /// What the tool M codes set (`tool_events`).
    pub(crate) tool_events: super::tool_state::ToolEvents,
    pub(crate) cycle: CycleState,
    /// M3 / M4 / M5: there is no spindle, but G84 and G86–G88 refuse to run without one
    /// turning, as LinuxCNC does.
    pub(crate) spindle: Spindle,
    /// G53 on the current block.
    pub(crate) machine_block: bool,
    /// Cutter radius compensation (G40–G42.1) and its queue of waiting moves.
    pub(crate) comp: super::cutter_comp::queue::CompState,
    /// The tool table (from the options; G10 L1/L10/L11 write it).
    pub(crate) tools: crate::program::tool_table::ToolTable,
}

/// Coordinate systems G54 … G59.3.
pub(crate) const COORDINATE_SYSTEMS: usize = 9;

#[derive(Debug, Clone)]
pub(crate) struct Offsets {
    /// Stored offsets of G54 … G59.3 (#5221 …).
    pub g5x: [Vector3<f64>; COORDINATE_SYSTEMS],
    /// 0-based index of the active system (0 = G54).
    pub cs: usize,
    /// The offset in force: the active system's, copied when it is selected or set by G10
    /// (setting #5221… directly takes effect at the next G54–G59.3, as in LinuxCNC).
    pub active: Vector3<f64>,
    pub g92: Vector3<f64>,
    pub g92_stored: Vector3<f64>,
    pub g92_active: bool,
    pub g28: Vector3<f64>,
    pub g30: Vector3<f64>,
    /// The tool length offset in force (G43 / G43.1 / G43.2; G49 clears it).
    pub tool: Vector3<f64>,
}

impl Default for Offsets {
    fn default() -> Self {
        Offsets {
            g5x: [Vector3::zeros(); COORDINATE_SYSTEMS],
            cs: 0,
            active: Vector3::zeros(),
            g92: Vector3::zeros(),
            g92_stored: Vector3::zeros(),
            g92_active: false,
            g28: Vector3::zeros(),
            g30: Vector3::zeros(),
            tool: Vector3::zeros(),
        }
    }
}

impl Offsets {
    /// No offsets; G28 / G30 stored at `homes` (machine coordinates, stage units).
    pub(crate) fn with_homes(homes: [[f64; 3]; 2]) -> Self {
        Offsets {
            g28: Vector3::from(homes[0]),
            g30: Vector3::from(homes[1]),
            ..Offsets::default()
        }
    }

    /// machine − program.
    pub(crate) fn total(&self) -> Vector3<f64> {
        self.active
            + self.tool
            + if self.g92_active {
                self.g92
            } else {
                Vector3::zeros()
            }
    }
}

#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CycleState {
    /// G98 true, G99 (rs274's default) false.
    pub retract_old_z: bool,
    /// Sticky bottom, R, P, Q, I J K as written (program units).
    pub bottom: Option<f64>,
    pub r: Option<f64>,
    pub p: Option<f64>,
    pub q: Option<f64>,
    pub ijk: [Option<f64>; 3],
    /// The initial level of the current series (machine coordinate along the drilling
    /// axis), `None` outside a series.
    pub initial_level: Option<f64>,
    /// The cycle mode in force (LinuxCNC's `motion_mode`), `None` outside a series.
    pub mode: Option<Cycle>,
}

impl CycleState {
    /// G80 or a non-cycle motion ends the series.
    pub(crate) fn end_series(&mut self) {
        self.initial_level = None;
        self.mode = None;
    }
}
