//! Tool length offsets and the tool table (LinuxCNC semantics), stage units:
//!
//! machine = program + g5x + g92 + tool offset.
//!
//! - G43 `H n` puts tool n's X Y Z offsets from the table in force (no H: the loaded tool, and
//!   none is loaded here, so 0); G43.1 sets those the block's axis words give (program units; the others stay);
//!   G43.2 `H n` adds tool n's to those in force; G49 clears them. The machine does not move
//!   until the next move (its omitted coordinates keep their machine value).
//! - G10 L1 `P n` writes tool n's entry: `R` the radius (the table keeps the diameter 2R) and
//!   X Y Z its offsets (program units). G10 L10 `P n` sets the offsets so that the current
//!   point has the given coordinates with the current work offsets; G10 L11 the same with
//!   G59.3's and no G92. The table changes in memory only.
//!
//! The `--extra-axes tool` rule reads the program Z (the tool tip), so a length offset moves
//! the stage's Z without switching the tool.

use super::state::{COORDINATE_SYSTEMS, Interp};
use crate::diag::Diagnostic;
use crate::program::gcode::modal::Block;
use crate::program::gcode::syntax::Word;
use nalgebra::Vector3;

type Res = Result<(), Diagnostic>;

const AXES: [char; 3] = ['X', 'Y', 'Z'];

impl Interp<'_> {
    /// Table unit → stage unit.
    fn table_factor(&self) -> f64 {
        self.tools.unit.factor_to(self.opts.stage_unit)
    }

    /// Tool `H`'s offsets (stage units); no H: the loaded tool (none: 0).
    fn h_offset(&mut self, b: &Block, code: &str) -> Result<Vector3<f64>, Diagnostic> {
        let Some(h) = b.word('H') else {
            return Ok(Vector3::zeros());
        };
        let n =
            self.whole_tool_number(&h, &format!("{code} requires H word to be a whole number"))?;
        let tool = self.tool(n, &h)?;
        Ok(Vector3::from(tool.offset) * self.table_factor())
    }

    /// G43, G43.1, G43.2, G49 on block `b`.
    pub(crate) fn tool_length_codes(&mut self, b: &Block) -> Res {
        let Some(&(w, t, _)) =
            b.g.iter()
                .find(|(_, t, _)| matches!(t, 430 | 431 | 432 | 490))
        else {
            return Ok(());
        };
        let f = self.factor();
        let offset = match t {
            430 => self.h_offset(b, "G43")?,
            431 => {
                Vector3::from_fn(|k, _| b.value(AXES[k]).map_or(self.offsets.tool[k], |v| v * f))
            }
            432 => self.offsets.tool + self.h_offset(b, "G43.2")?,
            _ => Vector3::zeros(),
        };
        if !offset.iter().all(|c| c.is_finite()) {
            return Err(self.error(
                &w,
                "this tool offset is not finite in stage units",
                "expected a finite offset",
            ));
        }
        self.offsets.tool = offset;
        Ok(())
    }

    /// G10 L1 / L10 / L11 (`l`): write tool `P`'s entry.
    pub(crate) fn g10_tool(&mut self, b: &Block, g10: &Word, l: i64) -> Res {
        let Some(p) = b.word('P') else {
            return Err(self.error(g10, format!("G10 L{l} needs `P` (the tool number)"), "no P"));
        };
        let n = self.whole_tool_number(&p, "G10 tool number `P` must be a whole number")?;
        let mut entry = self.tool(n, &p)?;
        let (f, table) = (self.factor(), self.table_factor());
        let o = &self.offsets;
        let base = match l {
            10 => {
                self.pos
                    - o.active
                    - if o.g92_active {
                        o.g92
                    } else {
                        Vector3::zeros()
                    }
            }
            11 => self.pos - o.g5x[COORDINATE_SYSTEMS - 1],
            _ => Vector3::zeros(),
        };
        for (k, letter) in AXES.into_iter().enumerate() {
            if let Some(v) = b.value(letter) {
                let stage = if l == 1 { v * f } else { base[k] - v * f };
                entry.offset[k] = stage / table;
            }
        }
        if let Some(r) = b.value('R') {
            entry.diameter = 2.0 * r * f / table;
        }
        if !(entry.diameter.is_finite() && entry.offset.iter().all(|c| c.is_finite())) {
            return Err(self.error(
                g10,
                "this tool entry is not finite in the table's unit",
                "expected finite values",
            ));
        }
        *self.tools.entry(n) = entry;
        Ok(())
    }
}
