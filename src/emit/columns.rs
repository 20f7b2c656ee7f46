//! Row columns and their values at a sample.
//!
//! Every row starts with `t,x,y,z`; `--columns` appends any of `vx vy vz ax ay az jx jy jz
//! feed u line tool power dout<n> aout<n>` (in the order given). v, a, j are the planned
//! (analytic) derivatives from the chain rule, `feed` = |v| (tangential speed), `u` the path
//! parameter, `line` the 1-based source line of the block being executed (written as a number
//! in every format). The output columns follow the program's tool events
//! ([`crate::path::OutputSignals`]): `tool` 1 while the tool is on (M3/M4 … M5, a digital
//! output, a mapped M code or the Z rule of `--extra-axes tool`), else 0; `power` the beam
//! power in [0, 1] (0 on travel moves); `dout<n>` digital output n (0/1, M62–M65 P n);
//! `aout<n>` analog output n (M67/M68 E n Q v, the value Q as written).

use crate::kinematics::{UMotion, axis_derivatives};
use crate::path::{MAX_OUTPUTS, MotionKind, OutputSignals, Toolpath};
use nalgebra::Vector3;
use std::borrow::Cow;

/// A setpoint column: the base `t,x,y,z` and the optional extras of `--columns`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Column {
    /// `t`: sample time k·T (s).
    T,
    /// `x`: position (stage units).
    X,
    /// `y`: position (stage units).
    Y,
    /// `z`: position (stage units).
    Z,
    /// `vx`: planned velocity (stage units/s).
    Vx,
    /// `vy`: planned velocity (stage units/s).
    Vy,
    /// `vz`: planned velocity (stage units/s).
    Vz,
    /// `ax`: planned acceleration (stage units/s²).
    Ax,
    /// `ay`: planned acceleration (stage units/s²).
    Ay,
    /// `az`: planned acceleration (stage units/s²).
    Az,
    /// `jx`: planned jerk (stage units/s³).
    Jx,
    /// `jy`: planned jerk (stage units/s³).
    Jy,
    /// `jz`: planned jerk (stage units/s³).
    Jz,
    /// `feed`: planned tangential speed |v| (stage units/s).
    Feed,
    /// `u`: path parameter (stage units, ≈ arc length).
    U,
    /// `line`: 1-based source line of the block being executed.
    Line,
    /// `tool`: 1 while the tool is on, else 0.
    Tool,
    /// `power`: beam power in [0, 1] (S / s_max, scaled by |v|/F with M4; 0 on travel moves).
    Power,
    /// `dout<n>`: digital output n (0 or 1).
    Dout(u8),
    /// `aout<n>`: analog output n (the programmed value).
    Aout(u8),
}

/// The columns every file starts with.
pub(crate) const BASE_COLUMNS: [Column; 4] = [Column::T, Column::X, Column::Y, Column::Z];

/// Optional columns in their documented order.
pub(crate) const OPTIONAL_COLUMNS: [Column; 14] = [
    Column::Vx,
    Column::Vy,
    Column::Vz,
    Column::Ax,
    Column::Ay,
    Column::Az,
    Column::Jx,
    Column::Jy,
    Column::Jz,
    Column::Feed,
    Column::U,
    Column::Line,
    Column::Tool,
    Column::Power,
];

impl Column {
    pub(crate) fn name(self) -> Cow<'static, str> {
        match self {
            Column::Dout(n) => format!("dout{n}").into(),
            Column::Aout(n) => format!("aout{n}").into(),
            c => c.static_name().into(),
        }
    }

    fn static_name(self) -> &'static str {
        match self {
            Column::T => "t",
            Column::X => "x",
            Column::Y => "y",
            Column::Z => "z",
            Column::Vx => "vx",
            Column::Vy => "vy",
            Column::Vz => "vz",
            Column::Ax => "ax",
            Column::Ay => "ay",
            Column::Az => "az",
            Column::Jx => "jx",
            Column::Jy => "jy",
            Column::Jz => "jz",
            Column::Feed => "feed",
            Column::U => "u",
            Column::Line => "line",
            Column::Tool => "tool",
            Column::Power => "power",
            Column::Dout(_) => "dout",
            Column::Aout(_) => "aout",
        }
    }

    /// The column named `name` (`t`, `vx`, `feed`, …), `None` for an unknown name.
    pub fn from_name(name: &str) -> Option<Column> {
        let numbered = |prefix: &str| {
            let digits = name.strip_prefix(prefix)?;
            let n: u8 = digits.parse().ok()?;
            (n < MAX_OUTPUTS && digits == n.to_string()).then_some(n)
        };
        if let Some(n) = numbered("dout") {
            return Some(Column::Dout(n));
        }
        if let Some(n) = numbered("aout") {
            return Some(Column::Aout(n));
        }
        BASE_COLUMNS
            .into_iter()
            .chain(OPTIONAL_COLUMNS)
            .find(|c| c.name() == name)
    }

    /// Column list of a file: `t,x,y,z` then the extras (duplicates and base columns in
    /// `extra` are dropped).
    pub fn with_extras(extra: &[Column]) -> Vec<Column> {
        let mut out = BASE_COLUMNS.to_vec();
        for &c in extra {
            if !out.contains(&c) {
                out.push(c);
            }
        }
        out
    }
}

fn tool_value(signals: &OutputSignals, u: f64) -> f64 {
    if signals.tool_at(u) == Some(true) {
        1.0
    } else {
        0.0
    }
}

/// Everything a row can hold at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SampleState {
    pub(crate) t: f64,
    pub(crate) u: f64,
    /// `[x, v, a, j, s, c]`.
    pub d: [Vector3<f64>; 6],
    pub line: usize,
    /// The tool state (1 on, 0 off; 0 when the toolpath has no tool changes).
    pub tool: f64,
    /// The beam power in [0, 1].
    pub power: f64,
}

impl SampleState {
    /// Evaluates the toolpath at u with the time derivatives of u (chain rule); `signals`
    /// are its [`Toolpath::output_signals`]. An empty toolpath is its origin at rest.
    pub(crate) fn at(
        (toolpath, signals): (&Toolpath, &OutputSignals),
        t: f64,
        u: f64,
        motion: &UMotion,
    ) -> SampleState {
        if toolpath.segments.is_empty() {
            let z = Vector3::zeros();
            return SampleState {
                t,
                u,
                d: [toolpath.origin, z, z, z, z, z],
                line: 0,
                tool: tool_value(signals, u),
                power: 0.0,
            };
        }
        let index = toolpath.locate(u);
        let sample = toolpath.sample_in(index, u);
        let d = axis_derivatives(&sample, motion);
        let meta = &toolpath.segments[index].meta;
        SampleState {
            t,
            u,
            d,
            line: meta.line,
            tool: tool_value(signals, u),
            power: signals.power_at(
                u,
                meta.kind == MotionKind::Rapid,
                meta.feed_cap,
                d[1].norm(),
            ),
        }
    }

    /// The value of `column`; the numbered outputs are looked up in `signals`.
    pub(crate) fn value(&self, column: Column, signals: &OutputSignals) -> f64 {
        let axis = |order: usize, k: usize| self.d[order][k];
        match column {
            Column::T => self.t,
            Column::X => axis(0, 0),
            Column::Y => axis(0, 1),
            Column::Z => axis(0, 2),
            Column::Vx => axis(1, 0),
            Column::Vy => axis(1, 1),
            Column::Vz => axis(1, 2),
            Column::Ax => axis(2, 0),
            Column::Ay => axis(2, 1),
            Column::Az => axis(2, 2),
            Column::Jx => axis(3, 0),
            Column::Jy => axis(3, 1),
            Column::Jz => axis(3, 2),
            Column::Feed => self.d[1].norm(),
            Column::U => self.u,
            Column::Line => self.line as f64,
            Column::Tool => self.tool,
            Column::Power => self.power,
            Column::Dout(n) => signals.digital_at(n, self.u),
            Column::Aout(n) => signals.analog_at(n, self.u),
        }
    }

    /// Fills `out` (same length as `columns`).
    pub(crate) fn fill(&self, columns: &[Column], signals: &OutputSignals, out: &mut [f64]) {
        for (slot, &c) in out.iter_mut().zip(columns) {
            *slot = self.value(c, signals);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_extras_keep_base_first() {
        for c in BASE_COLUMNS.into_iter().chain(OPTIONAL_COLUMNS) {
            assert_eq!(Column::from_name(&c.name()), Some(c));
        }
        assert_eq!(Column::from_name("vq"), None);
        assert_eq!(Column::from_name("dout3"), Some(Column::Dout(3)));
        assert_eq!(Column::from_name("aout63"), Some(Column::Aout(63)));
        for bad in ["dout64", "dout", "dout03", "aout+1", "doutx"] {
            assert_eq!(Column::from_name(bad), None, "{bad}");
        }
        assert_eq!(Column::Dout(7).name(), "dout7");
        let cols = Column::with_extras(&[Column::Feed, Column::X, Column::Feed, Column::Line]);
        let names: Vec<_> = cols.iter().map(|c| c.name()).collect();
        assert_eq!(names, ["t", "x", "y", "z", "feed", "line"]);
    }
}
