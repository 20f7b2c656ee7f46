//! What the tool does along the path: output events placed at path positions u, and the
//! signals they give at any u (the `tool`, `power`, `dout<n>`, `aout<n>` columns).
//!
//! An event takes effect at its u: a sample at u′ ≥ u has the new value, so on a move the
//! row's column changes in the first sample that passes the programmed position (within one
//! servo period of it), and at a rest point every sample of the rest has the new value. Of
//! two events at one u the later in program order wins.
//!
//! Power: while the beam is on (M3/M4) the level is S / `s_max`; with M4 (grbl's dynamic
//! laser mode) it is scaled by the planned speed, power = S/s_max · |v| / F, clipped to
//! [0, 1] (F the block's programmed feed; a block without F is not scaled). A travel move
//! (G0) never carries power.

use serde::Serialize;

/// The most digital (`dout0` … `dout63`) and analog (`aout0` … `aout63`) outputs.
pub const MAX_OUTPUTS: u8 = 64;

/// What an output event sets.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum OutputChange {
    /// The tool (beam, pen, tip) switches on or off: the `tool` column.
    Tool {
        /// True when it switches on.
        on: bool,
    },
    /// The beam power level S / s_max in [0, 1] (0 when off); `dynamic`: scaled by |v| / F
    /// per sample (M4).
    Power {
        /// S / s_max, clipped to [0, 1].
        level: f64,
        /// M4: scaled by the planned speed over the programmed feed.
        dynamic: bool,
    },
    /// A digital output (M62–M65 P n): the `dout<n>` column.
    Digital {
        /// Output number n (0 … 63).
        index: u8,
        /// True when it switches on.
        on: bool,
    },
    /// An analog output (M67/M68 E n Q v): the `aout<n>` column.
    Analog {
        /// Output number n (0 … 63).
        index: u8,
        /// The value Q as written.
        value: f64,
    },
}

/// One output event on the path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OutputEvent {
    /// Path parameter where it takes effect.
    pub u: f64,
    /// 1-based source line that programmed it.
    pub line: usize,
    /// What it sets.
    pub change: OutputChange,
}

/// A step signal: values in path order, each holding from its u on.
#[derive(Debug, Clone, Default, PartialEq)]
struct Steps<T>(Vec<(f64, T)>);

impl<T: Copy> Steps<T> {
    fn at(&self, u: f64) -> Option<T> {
        let upto = self.0.partition_point(|s| s.0 <= u);
        upto.checked_sub(1).map(|i| self.0[i].1)
    }
}

/// The output signals of a path, for lookups in O(log events) per sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OutputSignals {
    tool: Steps<bool>,
    power: Steps<(f64, bool)>,
    digital: Vec<(u8, Steps<bool>)>,
    analog: Vec<(u8, Steps<f64>)>,
}

impl OutputSignals {
    /// The signals of `events` (sorted by u, program order among equal u); `tool` switches
    /// that come from rest points instead are added by [`OutputSignals::with_tool_rests`].
    pub fn new(events: &[OutputEvent]) -> Self {
        let mut s = OutputSignals::default();
        for e in events {
            match e.change {
                OutputChange::Tool { on } => s.tool.0.push((e.u, on)),
                OutputChange::Power { level, dynamic } => s.power.0.push((e.u, (level, dynamic))),
                OutputChange::Digital { index, on } => {
                    channel(&mut s.digital, index).0.push((e.u, on));
                }
                OutputChange::Analog { index, value } => {
                    channel(&mut s.analog, index).0.push((e.u, value));
                }
            }
        }
        s
    }

    /// `self` with the tool switches `rests` (u, on) when the events had none (paths built
    /// with [`crate::path::RestKind::Tool`] rest points only).
    pub fn with_tool_rests(mut self, rests: impl Iterator<Item = (f64, bool)>) -> Self {
        if self.tool.0.is_empty() {
            self.tool.0 = rests.collect();
        }
        self
    }

    /// True when the path has any tool switch.
    pub fn has_tool(&self) -> bool {
        !self.tool.0.is_empty()
    }

    /// The tool state at u (off before the first switch); `None` without switches.
    pub fn tool_at(&self, u: f64) -> Option<bool> {
        self.tool.0.first()?;
        Some(self.tool.at(u).unwrap_or(false))
    }

    /// The tool switches (u, on) in path order.
    pub fn tool_switches(&self) -> &[(f64, bool)] {
        &self.tool.0
    }

    /// The power at u on a piece (a rapid one when `rapid`) with programmed feed `feed_cap` at tangential
    /// speed `speed` (see the module doc).
    pub fn power_at(&self, u: f64, rapid: bool, feed_cap: f64, speed: f64) -> f64 {
        let Some((level, dynamic)) = self.power.at(u) else {
            return 0.0;
        };
        if rapid || self.tool_at(u) == Some(false) {
            return 0.0;
        }
        let scale = if dynamic && feed_cap.is_finite() && feed_cap > 0.0 {
            speed / feed_cap
        } else {
            1.0
        };
        (level * scale).clamp(0.0, 1.0)
    }

    /// Digital output `index` at u: 1 or 0 (0 before its first event).
    pub fn digital_at(&self, index: u8, u: f64) -> f64 {
        let on = find(&self.digital, index).and_then(|s| s.at(u));
        if on == Some(true) { 1.0 } else { 0.0 }
    }

    /// Analog output `index` at u (0 before its first event).
    pub fn analog_at(&self, index: u8, u: f64) -> f64 {
        find(&self.analog, index)
            .and_then(|s| s.at(u))
            .unwrap_or(0.0)
    }
}

fn channel<T>(list: &mut Vec<(u8, Steps<T>)>, index: u8) -> &mut Steps<T> {
    let i = match list.iter().position(|c| c.0 == index) {
        Some(i) => i,
        None => {
            list.push((index, Steps(Vec::new())));
            list.len() - 1
        }
    };
    &mut list[i].1
}

fn find<T>(list: &[(u8, Steps<T>)], index: u8) -> Option<&Steps<T>> {
    list.iter().find(|c| c.0 == index).map(|c| &c.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn event(u: f64, change: OutputChange) -> OutputEvent {
        OutputEvent { u, line: 1, change }
    }

    #[test]
    fn steps_hold_from_their_position_and_the_last_at_one_point_wins() {
        let s = OutputSignals::new(&[
            event(1.0, OutputChange::Digital { index: 2, on: true }),
            event(
                3.0,
                OutputChange::Digital {
                    index: 2,
                    on: false,
                },
            ),
            event(3.0, OutputChange::Digital { index: 2, on: true }),
            event(
                2.0,
                OutputChange::Analog {
                    index: 0,
                    value: 0.25,
                },
            ),
        ]);
        let table = [
            (0.5, 0.0, 0.0),
            (1.0, 1.0, 0.0),
            (2.5, 1.0, 0.25),
            (3.0, 1.0, 0.25),
        ];
        for (u, d, a) in table {
            assert_eq!(s.digital_at(2, u), d, "u = {u}");
            assert_eq!(s.analog_at(0, u), a, "u = {u}");
        }
        assert_eq!(s.digital_at(5, 2.0), 0.0, "an output never set is 0");
        assert_eq!(s.tool_at(2.0), None);
    }

    #[test]
    fn dynamic_power_follows_speed_and_travel_has_none() {
        let s = OutputSignals::new(&[
            event(0.0, OutputChange::Tool { on: true }),
            event(
                0.0,
                OutputChange::Power {
                    level: 0.8,
                    dynamic: true,
                },
            ),
            event(
                5.0,
                OutputChange::Power {
                    level: 0.5,
                    dynamic: false,
                },
            ),
            event(7.0, OutputChange::Tool { on: false }),
        ]);
        let lin = false;
        assert_eq!(s.power_at(1.0, lin, 10.0, 5.0), 0.4, "0.8 · 5/10");
        assert_eq!(s.power_at(1.0, lin, 10.0, 20.0), 1.0, "clipped");
        assert_eq!(s.power_at(1.0, true, 10.0, 5.0), 0.0);
        assert_eq!(s.power_at(6.0, lin, 10.0, 1.0), 0.5, "M3: constant");
        assert_eq!(s.power_at(8.0, lin, 10.0, 10.0), 0.0, "tool off");
    }
}
