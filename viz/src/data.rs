//! The plain data a recording shows.
//!
//! Everything is in stage units (`RecordingData::units`, e.g. "um") and seconds: positions in
//! units, velocities in units/s, accelerations in units/s², jerk in units/s³, jounce in units/s⁴,
//! piezo forces in newtons. Per-axis arrays are ordered x, y, z. The structs hold no `nanofeed`
//! types (this crate must not depend on `nanofeed`), so the conversion from a plan is a few
//! `map`s written by the caller.
//!
//! Sample vectors of [`MotionSamples`] are columnar: every `Vec` has one entry per time stamp
//! `t_s[i]`. Give them at full servo rate or pre-thinned; [`crate::save`] decimates each series to
//! `RecordingOptions::max_points` itself (keeping every bucket's extremes, so peaks survive).

/// Everything one recording shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordingData {
    /// Recording name shown by the viewer (e.g. the program's file name).
    pub title: String,
    /// Length unit label of every position ("um", "nm", "mm", "in").
    pub units: String,
    pub toolpath: ToolpathData,
    pub motion: MotionSamples,
    pub limits: Limits,
    pub phase_plane: PhasePlane,
    /// Improvement history of the heuristic planner, one entry per scan, in scan order.
    pub scans: Vec<Scan>,
    pub warnings: Vec<Warning>,
}

/// The geometric toolpath, as polylines.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ToolpathData {
    /// One entry per path piece (segment or a sub-interval of one), in path order.
    pub pieces: Vec<Piece>,
    /// All motion in one plane of constant z: the recording adds a 2-D top view.
    pub planar: bool,
    /// Where the tool comes to rest (start, end, corners, dwells, pauses, exact stops).
    pub rest_points: Vec<Marker>,
    /// Where a blend (corner rounding) joins two segments.
    pub blends: Vec<Marker>,
    /// The path split where the tool (beam, pen, tip) switches or its power changes, in path
    /// order; empty when the program never switches a tool.
    pub tool: Vec<ToolStrip>,
}

/// A stretch of the toolpath with one tool state.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ToolStrip {
    /// Polyline (stage units); it starts where the previous strip ends.
    pub points: Vec<[f64; 3]>,
    /// The tool is on.
    pub on: bool,
    /// Power level in [0, 1] while on, when the program sets one (M3/M4 S).
    pub power: Option<f64>,
}

/// One coloured strip of the toolpath.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Piece {
    /// Polyline through the piece (at least two points to be visible), stage units.
    pub points: Vec<[f64; 3]>,
    /// Planned tangential feed on this piece (e.g. its peak u̇), units/s; sets the colour.
    pub feed: f64,
}

/// A labelled point on the toolpath.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Marker {
    pub position: [f64; 3],
    /// Short label shown next to the point, e.g. "corner 90°" or "dwell 0.5 s".
    pub label: String,
}

/// The planned motion sampled in time (columnar; all vectors as long as `t_s`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MotionSamples {
    /// Seconds of motion from the program start, non-decreasing.
    pub t_s: Vec<f64>,
    /// Path parameter (arc length) u at each sample, units; places the tool in the phase plane.
    pub u: Vec<f64>,
    pub position: Vec<[f64; 3]>,
    pub velocity: Vec<[f64; 3]>,
    pub acceleration: Vec<[f64; 3]>,
    pub jerk: Vec<[f64; 3]>,
    pub jounce: Vec<[f64; 3]>,
    /// Tangential feed |P'|·u̇ = u̇ for an arc-length parameter, units/s.
    pub feed: Vec<f64>,
    /// Piezo force per axis (None: the axis has no piezo model).
    pub piezo: [Option<PiezoSamples>; 3],
}

/// Piezo force demand and the force the amplifier can deliver, per sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PiezoSamples {
    /// Force the motion demands (signed), N.
    pub demand: Vec<f64>,
    /// Force available at that instant (≥ 0; the envelope is ±envelope), N.
    pub envelope: Vec<f64>,
}

/// The stage's limits.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Limits {
    /// Per axis x, y, z; None: the stage has no such axis (its series are not shown).
    pub axes: [Option<AxisLimits>; 3],
    /// Stage feed cap (tangential), units/s; None: uncapped.
    pub feed_cap: Option<f64>,
}

/// Limits of one axis (None: not limited in that order).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AxisLimits {
    /// Travel range [min, max], units.
    pub travel: Option<[f64; 2]>,
    pub velocity: Option<f64>,
    pub acceleration: Option<f64>,
    pub jerk: Option<f64>,
    pub jounce: Option<f64>,
}

impl AxisLimits {
    /// Symmetric limit of derivative order 1…4 (velocity … jounce).
    pub fn of_order(&self, order: usize) -> Option<f64> {
        match order {
            1 => self.velocity,
            2 => self.acceleration,
            3 => self.jerk,
            4 => self.jounce,
            _ => None,
        }
    }
}

/// The u–u̇ phase plane (u: arc length in units, u̇: feed in units/s).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PhasePlane {
    /// Final feed curve (u, u̇), increasing u.
    pub curve: Vec<(f64, f64)>,
    /// Knots of the heuristic profile (u, u̇), increasing u.
    pub knots: Vec<(f64, f64)>,
    /// Time-optimal reference curve of the bi-directional scan (u, u̇); may be empty.
    pub reference: Vec<(f64, f64)>,
}

/// The state after one scan of the heuristic planner.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scan {
    /// Scan number (0 = initial guess).
    pub scan: usize,
    /// Traverse time of the profile after this scan, s.
    pub duration_s: f64,
    /// u̇ at each knot after this scan (same order and length as `PhasePlane::knots`).
    pub knot_ud: Vec<f64>,
}

/// Severity of a [`Warning`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Level {
    Info,
    #[default]
    Warning,
    Error,
}

/// A text log entry (ignored words, clipped feeds, repaired violations, …).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Warning {
    pub level: Level,
    pub text: String,
    /// Time of motion it refers to, s (None: logged at t = 0).
    pub t_s: Option<f64>,
}
