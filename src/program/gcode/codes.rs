//! What each G and M code means here: its LinuxCNC modal group and its effect, or why it is
//! rejected. Codes that cannot matter on a piezo stage without spindle, coolant or tool table
//! are [`GEffect::Ignored`] (one warning per kind); codes that would change the motion but are
//! not implemented are errors naming the feature (see `unsupported.rs` for the words).

use super::unsupported::unsupported_g;
use crate::units::LengthUnit;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Motion {
    /// G0
    Rapid,
    /// G1
    Linear,
    /// G2
    ArcCw,
    /// G3
    ArcCcw,
    /// G5
    Cubic,
    /// G5.1
    Quadratic,
    /// G73, G81–G89.
    Cycle(Cycle),
}

/// The canned cycles implemented (see `interp/cycles.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Cycle {
    /// G73: peck drilling with chip break.
    G73,
    /// G81: drilling.
    G81,
    /// G82: drilling with dwell.
    G82,
    /// G83: peck drilling.
    G83,
    /// G84: right-hand tapping (feed in, dwell, feed out with the spindle reversed).
    G84,
    /// G85: boring, feed out.
    G85,
    /// G86: boring, spindle stop, rapid out.
    G86,
    /// G87: back boring.
    G87,
    /// G88: boring, dwell, program stop for a manual retract.
    G88,
    /// G89: boring, dwell, feed out.
    G89,
}

/// The spindle's state (M3, M4, M5, M19): G84, G86, G87 and G88 check it as LinuxCNC does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Spindle {
    Stopped,
    Clockwise,
    CounterClockwise,
}

impl Motion {
    pub(crate) fn is_arc(self) -> bool {
        matches!(self, Motion::ArcCw | Motion::ArcCcw)
    }
    pub(crate) fn is_spline(self) -> bool {
        matches!(self, Motion::Cubic | Motion::Quadratic)
    }
}

/// The arc plane: G17 (XY, normal Z), G18 (ZX, normal Y), G19 (YZ, normal X).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Plane {
    Xy,
    Zx,
    Yz,
}

impl Plane {
    /// Axis indices (first, second, normal); the arc turns counter-clockwise from first to
    /// second, seen from the positive normal (LinuxCNC orders the G18 plane as Z then X).
    pub(crate) fn axes(self) -> [usize; 3] {
        match self {
            Plane::Xy => [0, 1, 2],
            Plane::Zx => [2, 0, 1],
            Plane::Yz => [1, 2, 0],
        }
    }
    pub(crate) fn name(self) -> &'static str {
        match self {
            Plane::Xy => "XY (G17)",
            Plane::Zx => "XZ (G18)",
            Plane::Yz => "YZ (G19)",
        }
    }
}

/// G61 / G61.1 / G64.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PathControl {
    ExactPath,
    ExactStop,
    Blend,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum GEffect {
    Motion(Motion),
    Dwell,
    Plane(Plane),
    Units(LengthUnit),
    /// G90 (true) / G91.
    Absolute(bool),
    /// G90.1 (true) / G91.1.
    ArcAbsolute(bool),
    /// G94.
    FeedPerMinute,
    PathControl(PathControl),
    /// G92, G92.1, G92.2, G92.3, G10, G28.1, G30.1 (see `interp/coordinates.rs`).
    Offset,
    /// G28 (false) / G30 (true).
    Home(bool),
    /// G53: this block's coordinates are machine coordinates.
    MachineCoordinates,
    /// G54 … G59.3 (0-based).
    CoordinateSystem(usize),
    /// G98 (true: back to the old Z) / G99 (to R).
    RetractOldZ(bool),
    /// G80.
    CancelCycle,
    /// G40, G41, G41.1, G42, G42.1 (see `interp/cutter_comp`).
    CutterCompensation,
    /// G43, G43.1, G43.2, G49 (see `interp/tool_offsets.rs`).
    ToolLengthOffset,
    /// No effect on a piezo stage; the text says why.
    Ignored(&'static str),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GInfo {
    /// LinuxCNC modal group (0 = non-modal); `None` for codes outside any group here.
    pub(crate) group: Option<u8>,
    pub(crate) effect: GEffect,
}

pub(crate) fn group_name(group: u8) -> &'static str {
    match group {
        0 => "non-modal codes",
        1 => "motion",
        2 => "plane selection",
        3 => "distance mode",
        4 => "arc distance mode",
        5 => "feed rate mode",
        6 => "units",
        7 => "cutter compensation",
        8 => "tool length offset",
        10 => "canned cycle return mode",
        12 => "coordinate system",
        13 => "path control mode",
        14 => "spindle speed mode",
        15 => "lathe diameter mode",
        _ => "?",
    }
}

/// Classifies a G code (in tenths). `Err` holds the message for an unsupported or unknown code.
pub(crate) fn classify_g(t: i64) -> Result<GInfo, String> {
    use GEffect::*;
    let m = |group, effect| {
        Ok(GInfo {
            group: Some(group),
            effect,
        })
    };
    match t {
        0 => m(1, Motion(self::Motion::Rapid)),
        10 => m(1, Motion(self::Motion::Linear)),
        20 => m(1, Motion(self::Motion::ArcCw)),
        30 => m(1, Motion(self::Motion::ArcCcw)),
        50 => m(1, Motion(self::Motion::Cubic)),
        51 => m(1, Motion(self::Motion::Quadratic)),
        40 => m(0, Dwell),
        80 => m(15, Ignored("radius mode is the only mode")),
        170 => m(2, Plane(self::Plane::Xy)),
        180 => m(2, Plane(self::Plane::Zx)),
        190 => m(2, Plane(self::Plane::Yz)),
        200 => m(6, Units(LengthUnit::Inch)),
        210 => m(6, Units(LengthUnit::Mm)),
        400 | 410 | 411 | 420 | 421 => m(7, CutterCompensation),
        430..=432 | 490 => m(8, ToolLengthOffset),
        530 => m(0, MachineCoordinates),
        540 => m(12, CoordinateSystem(0)),
        550 => m(12, CoordinateSystem(1)),
        560 => m(12, CoordinateSystem(2)),
        570 => m(12, CoordinateSystem(3)),
        580 => m(12, CoordinateSystem(4)),
        590 => m(12, CoordinateSystem(5)),
        591 => m(12, CoordinateSystem(6)),
        592 => m(12, CoordinateSystem(7)),
        593 => m(12, CoordinateSystem(8)),
        100 | 281 | 301 | 920..=923 => m(0, Offset),
        280 => m(0, Home(false)),
        300 => m(0, Home(true)),
        730 => m(1, Motion(self::Motion::Cycle(Cycle::G73))),
        810 => m(1, Motion(self::Motion::Cycle(Cycle::G81))),
        820 => m(1, Motion(self::Motion::Cycle(Cycle::G82))),
        830 => m(1, Motion(self::Motion::Cycle(Cycle::G83))),
        840 => m(1, Motion(self::Motion::Cycle(Cycle::G84))),
        850 => m(1, Motion(self::Motion::Cycle(Cycle::G85))),
        860 => m(1, Motion(self::Motion::Cycle(Cycle::G86))),
        870 => m(1, Motion(self::Motion::Cycle(Cycle::G87))),
        880 => m(1, Motion(self::Motion::Cycle(Cycle::G88))),
        890 => m(1, Motion(self::Motion::Cycle(Cycle::G89))),
        610 => m(13, PathControl(self::PathControl::ExactPath)),
        611 => m(13, PathControl(self::PathControl::ExactStop)),
        640 => m(13, PathControl(self::PathControl::Blend)),
        // Not in group 1 here (LinuxCNC puts it there): CAM preambles write it next to G0; it
        // ends a canned-cycle motion mode.
        800 => Ok(GInfo {
            group: None,
            effect: CancelCycle,
        }),
        900 => m(3, Absolute(true)),
        910 => m(3, Absolute(false)),
        901 => m(4, ArcAbsolute(true)),
        911 => m(4, ArcAbsolute(false)),
        940 => m(5, FeedPerMinute),
        960 | 970 => m(14, Ignored("there is no spindle")),
        980 => m(10, RetractOldZ(true)),
        990 => m(10, RetractOldZ(false)),
        _ => Err(unsupported_g(t)),
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum MEffect {
    /// M0, M1, M60: a stop point.
    Pause,
    /// M2, M30: end of program.
    End,
    /// M3, M4, M5, M19 (orienting stops it): the spindle state canned cycles check.
    Spindle(Spindle),
    /// M62–M65, M67, M68: digital and analog outputs (`interp::tool_events`).
    Output,
    /// A code the stage's `[tool] map` (or the built-in plotter M300) maps to a tool switch.
    Mapped,
    Ignored(&'static str),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MInfo {
    pub(crate) group: u8,
    pub(crate) effect: MEffect,
}

pub(crate) fn m_group_name(group: u8) -> &'static str {
    match group {
        4 => "stopping",
        5 => "digital/analog I/O",
        6 => "tool change",
        7 => "spindle",
        8 => "coolant",
        9 => "override switches",
        10 => "user-defined",
        _ => "?",
    }
}

/// Classifies an M code. `Err` holds the message for an unsupported or unknown code.
pub(crate) fn classify_m(n: i64) -> Result<MInfo, String> {
    use MEffect::*;
    let m = |group, effect| Ok(MInfo { group, effect });
    match n {
        0 | 1 | 60 => m(4, Pause),
        2 | 30 => m(4, End),
        3 => m(7, Spindle(self::Spindle::Clockwise)),
        4 => m(7, Spindle(self::Spindle::CounterClockwise)),
        5 | 19 => m(7, Spindle(self::Spindle::Stopped)),
        6 | 61 => m(6, Ignored("there is no tool changer")),
        7..=9 => m(8, Ignored("there is no coolant")),
        48..=53 => m(9, Ignored("feed and speed overrides are not modelled")),
        62..=65 | 67 | 68 => m(5, Output),
        66 => m(
            5,
            Ignored("there are no input pins; the program does not wait"),
        ),
        100..=199 => m(10, Ignored("user-defined M codes are not run")),
        70..=73 => Err(format!("modal state save/restore M{n} is not supported")),
        _ => Err(format!("unknown M code M{n}")),
    }
}
