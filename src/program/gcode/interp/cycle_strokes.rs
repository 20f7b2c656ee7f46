//! The strokes of one canned-cycle hole, from R and back (LinuxCNC 2.9's canonical moves;
//! "in" and "out" are along the drilling axis, the clear level is G98's initial level or
//! G99's R, and `cycles.rs` traverses to it after the strokes):
//!
//! | cycle | strokes |
//! |---|---|
//! | G81 | feed in |
//! | G82, G86 | feed in, dwell P (G86 stops the spindle: its retract is the rapid) |
//! | G73 | pecks of Q, each followed by a 0.254 mm (0.010 in) chip-break retract, then feed in |
//! | G83 | pecks of Q, back to R after each, rapid down to 0.254 mm above the last depth |
//! | G84 | feed in, dwell P (0 without), feed out to the clear level (spindle reversed) |
//! | G85 | feed in, feed out to R |
//! | G87 | rapid to the offset (I J K in the plane) at R, in at the offset, over to the hole, feed out to the back bore's top (K in G17), feed back in, rapid to the offset, out to the clear level, back to the hole |
//! | G88 | feed in, dwell P, program stop (a [`RestKind::Pause`]); LinuxCNC leaves the retract to the operator, here it is the rapid to the clear level |
//! | G89 | feed in, dwell P, feed out to R |

use super::cycles::{Levels, with_axis};
use super::state::Interp;
use crate::diag::Diagnostic;
use crate::path::RestKind;
use crate::program::gcode::codes::Cycle;
use crate::program::gcode::modal::Block;
use crate::program::gcode::syntax::Word;
use nalgebra::Vector3;

/// LinuxCNC's G73_RAPID_DELTA / G83_RAPID_DELTA, in inches.
const PECK_CLEARANCE_INCH: f64 = 0.010;
/// Millimetres per inch.
const MM_PER_INCH: f64 = 25.4;

type Res = Result<(), Diagnostic>;

impl Interp<'_> {
    pub(crate) fn cycle_strokes(
        &mut self,
        b: &Block,
        c: Cycle,
        at: &Word,
        hole: Vector3<f64>,
        lv: Levels,
    ) -> Res {
        let at_level = |v| with_axis(hole, lv.axis, v);
        let dwell = RestKind::Dwell {
            seconds: self.cycle.p.unwrap_or(0.0),
        };
        match c {
            Cycle::G81 => self.feed_to(b, at, at_level(lv.bottom))?,
            Cycle::G82 | Cycle::G86 => {
                self.feed_to(b, at, at_level(lv.bottom))?;
                self.builder.rest(dwell, b.line);
            }
            Cycle::G84 => {
                self.feed_to(b, at, at_level(lv.bottom))?;
                self.builder.rest(dwell, b.line);
                self.feed_to(b, at, at_level(lv.clear))?;
            }
            Cycle::G85 => {
                self.feed_to(b, at, at_level(lv.bottom))?;
                self.feed_to(b, at, at_level(lv.r))?;
            }
            Cycle::G87 => self.back_bore(b, at, hole, lv)?,
            Cycle::G88 => {
                self.feed_to(b, at, at_level(lv.bottom))?;
                self.builder.rest(dwell, b.line);
                self.builder.rest(RestKind::Pause, b.line);
            }
            Cycle::G89 => {
                self.feed_to(b, at, at_level(lv.bottom))?;
                self.builder.rest(dwell, b.line);
                self.feed_to(b, at, at_level(lv.r))?;
            }
            Cycle::G73 | Cycle::G83 => self.pecks(b, c, at, hole, lv)?,
        }
        Ok(())
    }

    fn pecks(&mut self, b: &Block, c: Cycle, at: &Word, hole: Vector3<f64>, lv: Levels) -> Res {
        let at_level = |v| with_axis(hole, lv.axis, v);
        let Some(delta) = lv.peck else {
            return Err(self.error(at, "G73 / G83 need a positive peck depth `Q`", "Q"));
        };
        let clearance = self.peck_clearance();
        let mut depth = lv.r - delta;
        while depth > lv.bottom {
            self.feed_to(b, at, at_level(depth))?;
            if c == Cycle::G83 {
                self.traverse(b, at, at_level(lv.r))?;
            }
            self.traverse(b, at, at_level(depth + clearance))?;
            depth -= delta;
        }
        self.feed_to(b, at, at_level(lv.bottom))
    }

    /// G87: the offset point is the hole moved by I J K in the plane (always incremental);
    /// the back bore's top is the drilling axis's offset word, absolute in G90 and relative
    /// to the bottom in G91.
    fn back_bore(&mut self, b: &Block, at: &Word, hole: Vector3<f64>, lv: Levels) -> Res {
        let f = self.factor();
        let ijk = self.cycle.ijk.map(|v| v.unwrap_or(0.0) * f);
        let mut offset = hole;
        for k in (0..3).filter(|k| *k != lv.axis) {
            offset[k] += ijk[k];
        }
        let top = if self.absolute {
            ijk[lv.axis] + self.offsets.total()[lv.axis]
        } else {
            lv.bottom + ijk[lv.axis]
        };
        let (at_hole, at_offset) = (
            |v| with_axis(hole, lv.axis, v),
            |v| with_axis(offset, lv.axis, v),
        );
        self.traverse(b, at, at_offset(lv.r))?;
        self.traverse(b, at, at_offset(lv.bottom))?;
        self.traverse(b, at, at_hole(lv.bottom))?;
        self.feed_to(b, at, at_hole(top))?;
        self.feed_to(b, at, at_hole(lv.bottom))?;
        self.traverse(b, at, at_offset(lv.bottom))?;
        self.traverse(b, at, at_offset(lv.clear))?;
        self.traverse(b, at, at_hole(lv.clear))
    }

    fn peck_clearance(&self) -> f64 {
        let inch = self.units == crate::units::LengthUnit::Inch;
        let program_units = if inch {
            PECK_CLEARANCE_INCH
        } else {
            PECK_CLEARANCE_INCH * MM_PER_INCH
        };
        program_units * self.factor()
    }
}
