//! The interpreter: modal state + checked blocks → toolpath pieces and rest points, executing
//! each block in LinuxCNC's order (feed mode, F, ignored words, G4, plane, units, path
//! control, distance modes, motion, stops).
//!
//! State at the start: position (0, 0, 0) in machine coordinates, every offset 0 (so program
//! and machine coordinates agree until G92, G10 or G54–G59.3 change that; whether the path is
//! inside the stage's travel is checked later, against the stage), G21 millimetres, G90,
//! G91.1, G17, G94, G54, G99 (rs274's default retract mode), no motion mode, no feed, G64 continuous mode with the default
//! blend tolerance (LinuxCNC's default mode; `ParseOptions::exact` turns blending off). Coordinates are
//! converted to the stage unit as they are read, so G20/G21 may change anywhere.
//!
//! Axes the stage lacks (`ParseOptions::stage_axes`) follow `ParseOptions::extra_axes`: with
//! `error` the first block that moves along one is an error; otherwise the interpreter keeps
//! tracking them but the toolpath holds them at 0 (every piece is projected: exact for lines
//! and Bézier pieces), so a move along them alone is a zero-length piece, dropped. With `tool`,
//! the tool is on while the program Z ≤ `tool_z`; a line crossing that height is split there and
//! every switch is a [`RestKind::Tool`] rest point.

mod coordinates;
mod curves;
mod cutter_comp;
mod cycle_strokes;
mod cycles;
mod state;
mod straight;
mod tool_events;
mod tool_offsets;
mod tool_state;
mod values;

pub(crate) use state::Interp;
use state::{CycleState, Offsets};

use crate::diag::{Diagnostic, Severity};
use crate::path::{BlendMode, MotionKind, RestKind, SegmentMeta, Toolpath, ToolpathBuilder};
use crate::program::gcode::arc as codes_arc;
use crate::program::gcode::code_number;
use crate::program::gcode::codes::{self, GEffect, MEffect, Motion, PathControl, Plane, Spindle};
use crate::program::gcode::modal::Block;
use crate::program::gcode::params::Params;
use crate::program::gcode::syntax::Word;
use crate::program::{ExtraAxes, ParseOptions};
use crate::units::LengthUnit;
use nalgebra::Vector3;
use std::collections::HashSet;

/// Seconds per minute: F is in length units per minute, feed caps in units per second.
const SECONDS_PER_MINUTE: f64 = 60.0;

type Res = Result<(), Diagnostic>;

/// The builder blends G64 joints unless the options ask for the exact path.
fn blending(opts: &ParseOptions, b: ToolpathBuilder) -> ToolpathBuilder {
    if opts.exact {
        b
    } else {
        b.with_blending(opts.blend_tolerance_stage())
    }
}

impl<'s> Interp<'s> {
    pub(crate) fn new(name: &'s str, source: &'s str, opts: &ParseOptions) -> Self {
        Interp {
            name,
            source,
            opts: opts.clone(),
            pos: Vector3::zeros(),
            units: LengthUnit::Mm,
            absolute: true,
            arc_absolute: false,
            plane: Plane::Xy,
            motion: None,
            feed: None,
            path: PathControl::Blend,
            blend_p: None,
            blend_q: None,
            prev_pq: None,
            builder: blending(
                opts,
                ToolpathBuilder::new(opts.stage_unit, Vector3::zeros()),
            ),
            warnings: Vec::new(),
            warned: HashSet::new(),
            blocks: 0,
            last_line: 1,
            ended: false,
            params: Params::default(),
            offsets: Offsets::with_homes(opts.homes),
            dropped: std::array::from_fn(|k| {
                !opts.stage_axes[k] && opts.extra_axes != ExtraAxes::Error
            }),
            tool_on: None,
            tool_events: Default::default(),
            cycle: CycleState::default(),
            spindle: Spindle::Stopped,
            machine_block: false,
            comp: cutter_comp::queue::CompState::default(),
            tools: opts
                .tool_table
                .as_deref()
                .cloned()
                .unwrap_or_else(|| crate::program::tool_table::ToolTable::new(LengthUnit::Mm)),
        }
        .with_initial_tool()
    }

    fn with_initial_tool(mut self) -> Self {
        if self.opts.extra_axes == ExtraAxes::Tool {
            let on = 0.0 <= self.opts.tool_z;
            self.tool_on = Some(on);
            self.switch_tool(on, 1, self.opts.tool.z_switch);
        }
        self
    }

    pub(crate) fn finish(mut self) -> (Toolpath, Vec<Diagnostic>, usize) {
        self.warnings
            .sort_by_key(|d| (d.location.line, d.location.col));
        (
            self.builder.finish(self.last_line),
            self.warnings,
            self.blocks,
        )
    }

    /// Warns (once) that `/` lines run (the block-delete switch is off, LinuxCNC's default).
    pub(crate) fn block_delete(&mut self, line: &crate::program::gcode::syntax::Line) {
        let offset = self.source[line.offset..]
            .find('/')
            .map_or(line.offset, |i| line.offset + i);
        let w = Word {
            letter: '/',
            value: 0.0,
            offset,
            len: 1,
        };
        self.warn_once_labelled(
            "block delete".into(),
            &w,
            "block delete `/`: the line runs (the block-delete switch is off, as in LinuxCNC by default)"
                .into(),
            "this line and later `/` lines run (warned once)",
        );
    }

    /// Warns (once) about a skipped control character at byte `offset`.
    pub(crate) fn control_character(&mut self, c: char, offset: usize) {
        let w = Word {
            letter: c,
            value: 0.0,
            offset,
            len: c.len_utf8(),
        };
        let message = format!("control character U+{:04X} ignored", c as u32);
        self.warn_once(format!("control U+{:04X}", c as u32), &w, message);
    }

    /// Program length unit → stage unit.
    pub(crate) fn factor(&self) -> f64 {
        if self.opts.program_in_stage_units {
            1.0
        } else {
            self.units.factor_to(self.opts.stage_unit)
        }
    }

    /// The unit numbers are written in (for messages).
    pub(crate) fn program_unit(&self) -> &'static str {
        if self.opts.program_in_stage_units {
            self.opts.stage_unit.symbol()
        } else {
            self.units.symbol()
        }
    }

    pub(crate) fn error(&self, w: &Word, message: impl Into<String>, label: &str) -> Diagnostic {
        Diagnostic::at_offset(self.name, self.source, w.offset, w.len, message, label)
    }

    fn warn_once(&mut self, kind: String, w: &Word, message: String) {
        self.warn_once_labelled(kind, w, message, "ignored (warned once per kind)");
    }

    pub(crate) fn warn_once_labelled(
        &mut self,
        kind: String,
        w: &Word,
        message: String,
        label: &str,
    ) {
        if self.warned.insert(kind) {
            let d = Diagnostic::at_offset(self.name, self.source, w.offset, w.len, message, label);
            debug_assert!(!d.render(Severity::Warning).is_empty());
            self.warnings.push(d);
        }
    }

    pub(crate) fn execute(&mut self, b: &Block) -> Res {
        let pos_before = self.pos;
        self.execute_block(b)?;
        // After G40 the programmed point counts until the next move.
        if !self.comp_active() && self.pos != pos_before {
            self.comp.programmed = None;
        }
        Ok(())
    }

    fn execute_block(&mut self, b: &Block) -> Res {
        self.blocks += 1;
        self.last_line = b.line;
        self.ignored_words(b)?;
        for (w, t, info) in &b.g {
            if let GEffect::Ignored(why) = info.effect {
                let code = code_number::code_text('G', *t);
                self.warn_once(code.clone(), w, format!("{code} ignored: {why}"));
            }
        }
        for (w, n, info) in &b.m {
            match info.effect {
                MEffect::Ignored(why) => {
                    self.warn_once(format!("M{n}"), w, format!("M{n} ignored: {why}"));
                }
                MEffect::Spindle(state) => self.spindle = state,
                _ => {}
            }
        }
        if let Some(w) = b.word('F') {
            if w.value < 0.0 {
                return Err(self.error(&w, "negative feed rate", "F must be ≥ 0"));
            }
            self.feed = Some(w.value);
        }
        self.tool_codes(b)?;
        if let Some((w, _, _)) = b.g.iter().find(|(_, t, _)| *t == 40) {
            self.dwell(b, w)?;
        }
        self.modes(b)?;
        self.cutter_comp_codes(b)?;
        self.tool_length_codes(b)?;
        self.offset_codes(b)?;
        if let Some((w, _, info)) =
            b.g.iter()
                .find(|(_, _, i)| matches!(i.effect, GEffect::Home(_)))
        {
            let GEffect::Home(second) = info.effect else {
                unreachable!()
            };
            self.refuse_with_comp(w, "Cannot use g28 or g30 with cutter radius comp")?;
            self.go_home(b, w, second)?;
        }
        let axes_used =
            b.g.iter()
                .any(|(_, _, i)| matches!(i.effect, GEffect::Offset | GEffect::Home(_)))
                || b.has_g(431);
        let motion_here = b.motion();
        let executes = motion_here.is_some() || (b.axis_word().is_some() && !axes_used);
        let mode = if executes {
            motion_here.map(|m| m.1).or(self.motion)
        } else {
            None
        };
        if executes && mode.is_none() {
            let w = b
                .axis_word()
                .expect("executes without motion code implies an axis word");
            return Err(self.error(
                &w,
                "axis words with no motion mode in force",
                "no G0, G1, G2, G3, G5 or G5.1 is active to use this",
            ));
        }
        self.check_users(b, mode)?;
        if let Some(m) = mode {
            if !matches!(m, Motion::Cycle(_)) {
                self.cycle.end_series();
            }
            self.motion = Some(m);
            let at = motion_here.map_or_else(|| b.axis_word().unwrap(), |(w, _)| w);
            self.motion_block(b, m, &at)?;
        }
        for (_, _, info) in &b.m {
            match info.effect {
                MEffect::Pause => self.comp_rest(RestKind::Pause, b.line),
                MEffect::End => {
                    self.end_of_program()?;
                    self.ended = true;
                }
                MEffect::Ignored(_) | MEffect::Spindle(_) | MEffect::Output | MEffect::Mapped => {}
            }
        }
        Ok(())
    }

    fn ignored_words(&mut self, b: &Block) -> Res {
        let table = [
            ('T', "T (tool number) ignored: there is no tool changer"),
            (
                'D',
                "D (cutter compensation number) ignored: no G41, G41.1, G42 or G42.1 uses it",
            ),
            (
                'H',
                "H (tool length offset number) ignored: no G43 or G43.2 uses it",
            ),
        ];
        let comp_on =
            b.g.iter()
                .any(|(_, t, _)| matches!(t, 410 | 411 | 420 | 421));
        let length = b.has_g(430) || b.has_g(432);
        for (letter, msg) in table {
            let used = (letter == 'D' && comp_on) || (letter == 'H' && length);
            if !used && let Some(w) = b.word(letter) {
                self.warn_once(letter.to_string(), &w, msg.to_string());
            }
        }
        if let Some(w) = b.word('E')
            && !b.has_m(67)
            && !b.has_m(68)
        {
            return Err(self.error(
                &w,
                "`E` word with nothing to use it",
                "E is used by M67/M68; numbers have no exponent: `1.5E2` is 1.5 followed by the word E2",
            ));
        }
        let cycle = matches!(b.motion(), Some((_, Motion::Cycle(_))))
            || (b.motion().is_none() && matches!(self.motion, Some(Motion::Cycle(_))));
        if let Some(w) = b.word('L')
            && !b.has_m(66)
            && !b.has_g(100)
            && !b.has_g(411)
            && !b.has_g(421)
            && !cycle
        {
            return Err(self.error(
                &w,
                "`L` word with nothing to use it",
                "L is used by G10, canned cycles and M66",
            ));
        }
        Ok(())
    }

    fn dwell(&mut self, b: &Block, g4: &Word) -> Res {
        let Some(p) = b.word('P') else {
            return Err(self.error(g4, "G4 dwell needs a `P` word (seconds)", "no P"));
        };
        if p.value < 0.0 {
            return Err(self.error(&p, "negative dwell time", "P must be ≥ 0 seconds"));
        }
        self.comp_rest(RestKind::Dwell { seconds: p.value }, b.line);
        Ok(())
    }

    fn modes(&mut self, b: &Block) -> Res {
        self.machine_block = false;
        for (_, _, info) in &b.g {
            match info.effect {
                GEffect::CoordinateSystem(cs) => {
                    self.offsets.cs = cs;
                    self.offsets.active = self.offsets.g5x[cs];
                }
                GEffect::RetractOldZ(old) => self.cycle.retract_old_z = old,
                GEffect::MachineCoordinates => self.machine_block = true,
                GEffect::CancelCycle => {
                    if matches!(self.motion, Some(Motion::Cycle(_))) {
                        self.motion = None;
                    }
                    self.cycle.end_series();
                }
                GEffect::Plane(p) => {
                    if p != self.plane
                        && let Some((w, _, _)) =
                            b.g.iter().find(|(_, _, i)| i.effect == GEffect::Plane(p))
                    {
                        self.refuse_with_comp(
                            w,
                            "Cannot change planes with cutter radius compensation on",
                        )?;
                    }
                    self.plane = p;
                }
                GEffect::Units(u) => self.units = u,
                GEffect::Absolute(a) => self.absolute = a,
                GEffect::ArcAbsolute(a) => self.arc_absolute = a,
                GEffect::PathControl(pc) => {
                    self.path = pc;
                    let f = self.factor();
                    let (p, q) = if pc == PathControl::Blend {
                        (b.value('P').map(|v| v * f), b.value('Q').map(|v| v * f))
                    } else {
                        (None, None)
                    };
                    self.blend_p = p;
                    self.blend_q = q;
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Every I J K P Q R on the line must have a user.
    fn check_users(&self, b: &Block, mode: Option<Motion>) -> Res {
        let arc = mode.is_some_and(Motion::is_arc);
        let cubic = mode == Some(Motion::Cubic);
        let spline = mode.is_some_and(Motion::is_spline);
        let cycle = matches!(mode, Some(Motion::Cycle(_)));
        let peck = matches!(
            mode,
            Some(Motion::Cycle(codes::Cycle::G73 | codes::Cycle::G83))
        );
        let back_bore = mode == Some(Motion::Cycle(codes::Cycle::G87));
        let g10 = b.has_g(100);
        let g64 = b.has_g(640);
        // M19 R (angle) Q (timeout) P (direction).
        let orient = b.has_m(19);
        let io = b.m.iter().any(|(_, n, _)| (62..=66).contains(n));
        let rules: [(char, bool, &str); 6] = [
            ('I', arc || spline || back_bore, "G2, G3, G5, G5.1 or G87"),
            ('J', arc || spline || back_bore, "G2, G3, G5, G5.1 or G87"),
            ('K', arc || back_bore, "G2, G3 or G87"),
            (
                'R',
                arc || cycle || g10 || orient,
                "G2, G3, G10, M19 or a canned cycle",
            ),
            (
                'P',
                arc || cubic || g64 || io || g10 || cycle || orient || b.has_g(40),
                "G2, G3, G4, G5, G10, G64, a canned cycle, M19 or M62–M66",
            ),
            (
                'Q',
                cubic || g64 || peck || orient || g10 || (66..=68).any(|n| b.has_m(n)),
                "G5, G10, G64, G73, G83, M19 or M66–M68",
            ),
        ];
        for (letter, used, users) in rules {
            if !used && let Some(w) = b.word(letter) {
                return Err(self.error(
                    &w,
                    format!("`{letter}` word with no {users} to use it"),
                    "unused word",
                ));
            }
        }
        Ok(())
    }

    pub(crate) fn meta(
        &mut self,
        b: &Block,
        m: Motion,
        at: &Word,
    ) -> Result<SegmentMeta, Diagnostic> {
        let kind = match m {
            Motion::Rapid => MotionKind::Rapid,
            Motion::Linear | Motion::Cycle(_) => MotionKind::Linear,
            Motion::ArcCw | Motion::ArcCcw => MotionKind::Arc,
            Motion::Cubic | Motion::Quadratic => MotionKind::Bezier,
        };
        let feed_cap = match (m, self.feed) {
            (Motion::Rapid, _) => f64::INFINITY,
            (_, Some(0.0)) => {
                return Err(self.error(at, "feed move with zero feed rate", "F is 0 here"));
            }
            (_, Some(f)) => f * self.factor() / SECONDS_PER_MINUTE,
            (_, None) => {
                self.warn_once_labelled(
                    "no-feed".into(),
                    at,
                    "feed move before any F word: its speed is limited by the stage only".into(),
                    "no F in force (warned once)",
                );
                f64::INFINITY
            }
        };
        let blend = match self.path {
            PathControl::ExactPath => BlendMode::ExactPath,
            PathControl::ExactStop => BlendMode::ExactStop,
            PathControl::Blend => BlendMode::Blend {
                p_tolerance: self.blend_p,
                q_tolerance: self.blend_q,
            },
        };
        Ok(SegmentMeta {
            line: b.line,
            kind,
            feed_cap,
            blend,
        })
    }

    fn motion_block(&mut self, b: &Block, m: Motion, at: &Word) -> Res {
        let u_before = self.builder.u();
        if let Motion::Cycle(c) = m {
            self.prev_pq = None;
            self.refuse_with_comp(at, "Cannot use canned cycles with cutter compensation on")?;
            return self.canned_cycle(b, c, at);
        }
        let meta = self.meta(b, m, at)?;
        let end = self.target(b);
        if self.comp_active() {
            if let Some((w, _, _)) = b.g.iter().find(|(_, t, _)| *t == 530) {
                self.refuse_with_comp(w, "Cannot use g53 with cutter radius comp")?;
            }
            if matches!(m, Motion::Cubic | Motion::Quadratic) {
                self.refuse_with_comp(at, "Cannot convert spline with cutter radius compensation")?;
            }
            self.check_axes(b, &end, at)?;
            if m.is_arc() {
                self.comp_arc(b, m == Motion::ArcCw, end, at, meta)?;
            } else {
                self.comp_straight(at, end, meta)?;
            }
            // The tool switches as the queued moves reach the builder (`comp_flush`).
            return Ok(());
        }
        self.comp_exit_check(at, m.is_arc())?;
        match m {
            Motion::Rapid | Motion::Linear | Motion::Cycle(_) => {
                self.straight(b, at, end, meta)?;
            }
            Motion::ArcCw | Motion::ArcCcw => {
                self.check_axes(b, &end, at)?;
                let arc = self.arc(b, m == Motion::ArcCw, end, at)?;
                self.push_arc_move(&arc, meta, at)?;
            }
            Motion::Cubic | Motion::Quadratic => {
                self.check_axes(b, &end, at)?;
                let control = self.spline(b, m, end, at)?;
                if !control.iter().all(|c| c.iter().all(|x| x.is_finite())) {
                    return Err(self.error(
                        at,
                        "a control point of this curve is not finite in stage units: \
                         a coordinate is too large",
                        "expected a curve of finite size",
                    ));
                }
                let control = control.map(|c| self.project(c));
                self.builder.push_bezier(control, meta);
            }
        }
        if m != Motion::Cubic {
            self.prev_pq = None;
        }
        self.pos = end;
        self.comp.programmed = None;
        self.update_tool(b.line);
        if self.path == PathControl::ExactStop && self.builder.u() > u_before {
            self.builder.rest(RestKind::ExactStop, b.line);
        }
        Ok(())
    }

    /// An arc into the builder: exact, or as projected Bézier pieces when its plane holds a
    /// dropped axis.
    pub(crate) fn push_arc_move(
        &mut self,
        arc: &codes_arc::Arc,
        meta: SegmentMeta,
        at: &Word,
    ) -> Res {
        let [a, b_axis, n] = arc.axes;
        if self.dropped[a] || self.dropped[b_axis] {
            // The arc's plane holds a dropped axis: its projection is no arc, so the
            // projected Bézier pieces (within the arc tolerance) stand for it.
            let pieces = arc
                .pieces(self.opts.arc_tolerance)
                .map_err(|msg| self.error(at, msg, "this arc"))?;
            for p in pieces {
                let p = p.map(|c| self.project(c));
                self.builder.push_bezier(p, meta);
            }
        } else {
            // Exact; a dropped helix axis projects it onto its own circle.
            let mut shape = arc.shape();
            if self.dropped[n] {
                shape.center[n] = 0.0;
                shape.nu = 0.0;
            }
            self.builder.push_arc(shape, meta);
        }
        Ok(())
    }
}
