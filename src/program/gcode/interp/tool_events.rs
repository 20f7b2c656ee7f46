//! The tool's events from M codes (`ParseOptions::tool`): M3/M4 switch the tool on and M5
//! off, with power S / s_max (M4: dynamic, scaled by the planned speed when sampled);
//! M62–M65 P n switch digital output n, and the tool follows it (`tool_output`, or any
//! output); M67/M68 E n Q v set analog output n; a mapped M code (`[tool] map`, the built-in
//! plotter M300) switches the tool on or off. They run before the block's motion (LinuxCNC's
//! order: spindle and I/O before motion), so an event takes effect where the block's move
//! starts: on the move, or at a rest point with `switch = "rest"`. Only changes are events.
//!
//! M62/M63 (synchronised) and M64/M65 (immediate) give the same position here: the path
//! position where the next move starts, which is where the stage is when either runs.

use super::state::Interp;

use crate::diag::Diagnostic;
use crate::path::{MAX_OUTPUTS, OutputChange, RestKind};
use crate::program::gcode::codes::MEffect;
use crate::program::gcode::modal::Block;
use crate::program::gcode::syntax::Word;
use crate::program::{MapAction, SwitchMode};

type Res = Result<(), Diagnostic>;

impl Interp<'_> {
    /// The block's tool M codes and S, before its motion.
    pub(crate) fn tool_codes(&mut self, b: &Block) -> Res {
        let mapped = b.m.iter().any(|(_, _, i)| i.effect == MEffect::Mapped);
        if let Some(w) = b.word('S')
            && !mapped
        {
            if w.value < 0.0 {
                return Err(self.error(&w, "negative spindle speed", "S must be ≥ 0"));
            }
            self.tool_events.s = w.value;
        }
        let mode = self.opts.tool.switch;
        for &(w, n, info) in &b.m {
            match (n, info.effect) {
                (3 | 4, _) => {
                    self.tool_events.beam = Some(n == 4);
                    self.switch_tool(true, b.line, mode);
                }
                (5, _) => {
                    self.tool_events.beam = None;
                    self.switch_tool(false, b.line, mode);
                }
                (62..=65, _) => self.digital_output(b, &w, n)?,
                (67 | 68, _) => self.analog_output(b, &w, n)?,
                (_, MEffect::Mapped) => {
                    let s = b.value('S');
                    let Some(map) = self.opts.tool.lookup(n, s) else {
                        let known = self.opts.tool.describe_code(n);
                        let given = s.map_or(String::new(), |s| format!(" S{s}"));
                        return Err(self.error(
                            &w,
                            format!("M{n}{given} is not mapped to a tool action (mapped: {known})"),
                            "add it to the stage file's [tool] map",
                        ));
                    };
                    match map.action {
                        MapAction::On => self.switch_tool(true, b.line, mode),
                        MapAction::Off => self.switch_tool(false, b.line, mode),
                        MapAction::Ignore => self.warn_once_labelled(
                            format!("M{n}"),
                            &w,
                            format!("M{n} ignored: mapped to \"ignore\""),
                            "ignored (warned once per kind)",
                        ),
                    }
                }
                _ => {}
            }
        }
        self.update_power(b);
        Ok(())
    }

    /// Sets the tool state; a change is an event (and a rest point with [`SwitchMode::Rest`]).
    pub(crate) fn switch_tool(&mut self, on: bool, line: usize, mode: SwitchMode) {
        if self.tool_events.on == Some(on) {
            return;
        }
        self.tool_events.on = Some(on);
        self.builder.output(OutputChange::Tool { on }, line);
        if mode == SwitchMode::Rest {
            self.builder.rest(RestKind::Tool { on }, line);
        }
    }

    /// The output number of word `letter` (0 … 63) for the code `w`.
    fn output_index(&self, b: &Block, w: &Word, n: i64, letter: char) -> Result<u8, Diagnostic> {
        let Some(p) = b.word(letter) else {
            return Err(self.error(
                w,
                format!("M{n} needs a `{letter}` word (the output number)"),
                "no output number",
            ));
        };
        let k = p.value;
        if k.fract() != 0.0 || !(0.0..f64::from(MAX_OUTPUTS)).contains(&k) {
            return Err(self.error(
                &p,
                format!(
                    "output number {letter}{k} is not a whole number from 0 to {}",
                    MAX_OUTPUTS - 1
                ),
                "expected 0 … 63",
            ));
        }
        Ok(k as u8)
    }

    /// M62/M64 (on) and M63/M65 (off) P n; the tool follows the output it is tied to.
    fn digital_output(&mut self, b: &Block, w: &Word, n: i64) -> Res {
        let index = self.output_index(b, w, n, 'P')?;
        let on = matches!(n, 62 | 64);
        let bit = 1u64 << index;
        let was = self.tool_events.digital;
        let now = if on { was | bit } else { was & !bit };
        if now != was {
            self.tool_events.digital = now;
            self.builder
                .output(OutputChange::Digital { index, on }, b.line);
        }
        // Also without a change: `M3 … M63 P1` switches a tool M3 turned on off.
        let tool = match self.opts.tool.tool_output {
            Some(k) if k == index => Some(on),
            Some(_) => None,
            None => Some(now != 0),
        };
        if let Some(tool) = tool {
            self.switch_tool(tool, b.line, self.opts.tool.switch);
        }
        Ok(())
    }

    /// M67/M68 E n Q v.
    fn analog_output(&mut self, b: &Block, w: &Word, n: i64) -> Res {
        let index = self.output_index(b, w, n, 'E')?;
        let Some(q) = b.word('Q') else {
            return Err(self.error(
                w,
                format!("M{n} needs a `Q` word (the output value)"),
                "no value",
            ));
        };
        let analog = &mut self.tool_events.analog;
        match analog.iter_mut().find(|a| a.0 == index) {
            Some(a) if a.1 == q.value => return Ok(()),
            Some(a) => a.1 = q.value,
            None => analog.push((index, q.value)),
        }
        let change = OutputChange::Analog {
            index,
            value: q.value,
        };
        self.builder.output(change, b.line);
        Ok(())
    }

    /// A power event where M3/M4/M5 or S changed the power (level S / s_max, clipped).
    fn update_power(&mut self, b: &Block) {
        let ev = &self.tool_events;
        let want = match ev.beam {
            Some(dynamic) => ((ev.s / self.opts.tool.s_max).min(1.0), dynamic),
            None => (0.0, false),
        };
        if ev.power == Some(want) || (ev.power.is_none() && ev.beam.is_none()) {
            return;
        }
        if ev.beam.is_some()
            && ev.s > self.opts.tool.s_max
            && let Some(w) = b.word('S')
        {
            let message = format!(
                "S{} is above the stage's s_max {}: the power is clipped to 1",
                ev.s, self.opts.tool.s_max
            );
            self.warn_once_labelled(
                "s_max".into(),
                &w,
                message,
                "set [tool] s_max in the stage file (warned once)",
            );
        }
        self.tool_events.power = Some(want);
        let (level, dynamic) = want;
        self.builder
            .output(OutputChange::Power { level, dynamic }, b.line);
    }
}
