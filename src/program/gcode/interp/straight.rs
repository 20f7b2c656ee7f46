//! Axes the stage lacks and the tool switch (`ParseOptions::extra_axes`): straight moves go
//! through here. With `error` a block moving along an absent axis is an error; otherwise the
//! toolpath holds dropped axes at 0 (a projection: exact for lines and Bézier control points),
//! and with `tool` a rest point marks every switch of "program Z ≤ `tool_z`", a line that
//! crosses that height being split at the crossing s = (z_t − z₀)/(z₁ − z₀).

use super::state::Interp;
use crate::diag::Diagnostic;
use crate::path::SegmentMeta;
use crate::program::ExtraAxes;
use crate::program::gcode::codes::Motion;
use crate::program::gcode::modal::Block;
use crate::program::gcode::syntax::Word;
use nalgebra::Vector3;

type Res = Result<(), Diagnostic>;

impl Interp<'_> {
    /// A toolpath point: dropped axes held at 0.
    pub(crate) fn project(&self, mut p: Vector3<f64>) -> Vector3<f64> {
        for k in 0..3 {
            if self.dropped[k] {
                p[k] = 0.0;
            }
        }
        p
    }

    /// A block's end point must be finite (a finite word can still overflow once converted to
    /// stage units and offset: `G20 X[10**306]`); with `--extra-axes error`, a block moving
    /// along an axis the stage lacks is an error.
    pub(crate) fn check_axes(&self, b: &Block, end: &Vector3<f64>, at: &Word) -> Res {
        if let Some(k) = (0..3).find(|&k| !end[k].is_finite()) {
            let letter = ['X', 'Y', 'Z'][k];
            let w = b.word(letter).unwrap_or(*at);
            return Err(self.error(
                &w,
                format!(
                    "the end point's {letter} is {} in stage units: the coordinate is too large",
                    end[k]
                ),
                "expected a coordinate that stays finite",
            ));
        }
        if self.opts.extra_axes != ExtraAxes::Error {
            return Ok(());
        }
        for (k, letter) in ['X', 'Y', 'Z'].into_iter().enumerate() {
            if !self.opts.stage_axes[k] && end[k] != self.pos[k] {
                let w = b.word(letter).unwrap_or(*at);
                return Err(self.error(
                    &w,
                    format!(
                        "this block moves along {letter} but the stage has no {} axis; \
                         `--extra-axes ignore` drops {letter} moves, `--extra-axes tool` makes Z \
                         switch a tool",
                        letter.to_ascii_lowercase()
                    ),
                    "move along an absent axis",
                ));
            }
        }
        Ok(())
    }

    /// The tool state at machine position `p` (with `--extra-axes tool`).
    pub(crate) fn tool_state_at(&self, p: &Vector3<f64>) -> bool {
        (p.z - self.offsets.total().z) / self.factor() <= self.opts.tool_z
    }

    /// After a move to `self.pos`: a rest point where the tool switches.
    pub(crate) fn update_tool(&mut self, line: usize) {
        if let Some(on) = self.tool_on {
            let now = self.tool_state_at(&self.pos);
            if now != on {
                self.tool_on = Some(now);
                self.switch_tool(now, line, self.opts.tool.z_switch);
            }
        }
    }

    /// A straight move to `end` (machine coordinates) with `meta`: checked against absent
    /// axes, projected, split where it crosses the tool height.
    pub(crate) fn straight(
        &mut self,
        b: &Block,
        at: &Word,
        end: Vector3<f64>,
        meta: SegmentMeta,
    ) -> Res {
        self.check_axes(b, &end, at)?;
        self.straight_to(b.line, end, meta);
        Ok(())
    }

    /// A straight move from here to `end` (checked), projected, split where it crosses the
    /// tool height.
    pub(crate) fn straight_to(&mut self, line: usize, end: Vector3<f64>, meta: SegmentMeta) {
        if let Some(on) = self.tool_on
            && self.tool_state_at(&end) != on
        {
            let z0 = (self.pos.z - self.offsets.total().z) / self.factor();
            let z1 = (end.z - self.offsets.total().z) / self.factor();
            let s = ((self.opts.tool_z - z0) / (z1 - z0)).clamp(0.0, 1.0);
            let mid = self.pos + (end - self.pos) * s;
            let (p0, p1) = (self.project(self.pos), self.project(mid));
            self.builder.push_line(p0, p1, meta);
            self.pos = mid;
            self.tool_on = Some(!on);
            self.switch_tool(!on, line, self.opts.tool.z_switch);
        }
        let (p0, p1) = (self.project(self.pos), self.project(end));
        self.builder.push_line(p0, p1, meta);
        self.pos = end;
        self.update_tool(line);
    }

    /// A rapid move to `end` (machine coordinates).
    pub(crate) fn traverse(&mut self, b: &Block, at: &Word, end: Vector3<f64>) -> Res {
        let meta = self.meta(b, Motion::Rapid, at)?;
        self.straight(b, at, end, meta)
    }

    /// A feed move to `end` (machine coordinates).
    pub(crate) fn feed_to(&mut self, b: &Block, at: &Word, end: Vector3<f64>) -> Res {
        let meta = self.meta(b, Motion::Linear, at)?;
        self.straight(b, at, end, meta)
    }
}
