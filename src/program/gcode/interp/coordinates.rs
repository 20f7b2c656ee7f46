//! Coordinate systems (LinuxCNC semantics), all in stage units:
//!
//! program = machine − g5x[cs] − g92 (when G92 is in force).
//!
//! - G54–G59.3 select coordinate system 1–9 (G54 at the start, every offset 0).
//! - G10 L2 Pn X… sets system n's offset (P0: the current one); G10 L20 Pn X… sets it so that
//!   the current point has the given coordinates in system n.
//! - G92 X… shifts so that the current point has the given coordinates; G92.1 clears the shift
//!   and its stored copy (#5211–#5219), G92.2 clears the shift only, G92.3 restores it.
//! - G28 / G30 traverse (through the point the axis words give, if any) to the stored
//!   position #5161… / #5181… (machine coordinates; the stage file's `g28_position` /
//!   `g30_position`, else 0, until G28.1 / G30.1 stores the current
//!   point, as on a LinuxCNC machine with an empty parameter file); with axis words only those
//!   axes move. G53 takes the block's coordinates as machine coordinates.
//!
//! Parameters #5161–#5169, #5181–#5189, #5210–#5219, #5220, #5221–#5389 and #5420–#5428 are
//! these values in the current program unit, computed on read. Setting the stored positions and
//! offsets (#5161–#5189, #5211–#5219, #5221–#5389) changes what G28/G30, G92.3 and the next
//! G54–G59.3 use, as in LinuxCNC; #5210, #5220 and the position #5420–#5428 are read-only. Only X, Y, Z are kept (A B C U V W
//! offsets read as 0). G10 L2 R (rotation) is not supported.

use super::state::Interp;
use crate::diag::Diagnostic;
use crate::path::RestKind;
use crate::program::gcode::modal::Block;
use crate::program::gcode::syntax::Word;
use nalgebra::Vector3;

type Res = Result<(), Diagnostic>;

impl Interp<'_> {
    /// The block's end point in machine coordinates: absolute words are program coordinates
    /// (machine ones with G53), incremental ones add to the current point.
    pub(crate) fn target(&self, b: &Block) -> Vector3<f64> {
        let f = self.factor();
        let offset = if self.machine_block {
            Vector3::zeros()
        } else {
            self.offsets.total()
        };
        // With cutter compensation the programmed point, not the tool's, is where the
        // program is.
        let mut t = self.comp.programmed.unwrap_or(self.pos);
        for (i, c) in ['X', 'Y', 'Z'].into_iter().enumerate() {
            if let Some(v) = b.value(c) {
                t[i] = if self.absolute && !self.machine_block {
                    v * f + offset[i]
                } else if self.machine_block {
                    v * f
                } else {
                    t[i] + v * f
                };
            }
        }
        t
    }

    /// A numbered parameter the interpreter owns, in program units.
    pub(crate) fn system_numbered(&self, n: usize) -> Option<f64> {
        let f = self.factor();
        let axis = |v: &Vector3<f64>, k: usize| if k < 3 { v[k] / f } else { 0.0 };
        let o = &self.offsets;
        Some(match n {
            5161..=5169 => axis(&o.g28, n - 5161),
            5181..=5189 => axis(&o.g30, n - 5181),
            5210 => f64::from(u8::from(o.g92_active)),
            5211..=5219 => axis(&o.g92_stored, n - 5211),
            5220 => (o.cs + 1) as f64,
            5221..=5389 if (n - 5221) % 20 < 9 => axis(&o.g5x[(n - 5221) / 20], (n - 5221) % 20),
            5420..=5428 => axis(&self.program_position(), n - 5420),
            _ => return None,
        })
    }

    /// Predefined named parameters (LinuxCNC's `#<_x>` …), in program units.
    pub(crate) fn system_named(&self, name: &str) -> Option<f64> {
        let p = self.program_position() / self.factor();
        let flag = |c: bool| f64::from(u8::from(c));
        Some(match name {
            "_x" => p.x,
            "_y" => p.y,
            "_z" => p.z,
            "_a" | "_b" | "_c" | "_u" | "_v" | "_w" => 0.0,
            "_metric" => flag(self.units == crate::units::LengthUnit::Mm),
            "_imperial" => flag(self.units == crate::units::LengthUnit::Inch),
            "_absolute" => flag(self.absolute),
            "_incremental" => flag(!self.absolute),
            "_feed" => self.feed.unwrap_or(0.0),
            "_rpm" | "_current_tool" | "_selected_tool" | "_current_pocket" => 0.0,
            "_coord_system" => [
                540.0, 550.0, 560.0, 570.0, 580.0, 590.0, 591.0, 592.0, 593.0,
            ][self.offsets.cs],
            "_call_level" => self.params.call_level() as f64,
            "_line" => self.last_line as f64,
            "_value" | "_value_returned" => 0.0,
            _ => return None,
        })
    }

    /// Sets a stored position or offset parameter (program units); false when `n` is not one.
    pub(crate) fn set_system_numbered(&mut self, n: usize, v: f64) -> bool {
        let v = v * self.factor();
        let o = &mut self.offsets;
        match n {
            5161..=5163 => o.g28[n - 5161] = v,
            5181..=5183 => o.g30[n - 5181] = v,
            5211..=5213 => o.g92_stored[n - 5211] = v,
            5221..=5389 if (n - 5221) % 20 < 3 => o.g5x[(n - 5221) / 20][(n - 5221) % 20] = v,
            5164..=5169 | 5184..=5189 | 5214..=5219 => {}
            5221..=5389 if (n - 5221) % 20 < 9 => {}
            _ => return false,
        }
        true
    }

    /// The current point in program coordinates (stage units).
    pub(crate) fn program_position(&self) -> Vector3<f64> {
        self.pos - self.offsets.total()
    }

    /// G92 family, G10, G28/G30 (+ .1): the block's non-modal offset codes.
    pub(crate) fn offset_codes(&mut self, b: &Block) -> Res {
        let f = self.factor();
        let given = |k: usize| b.value(['X', 'Y', 'Z'][k]).map(|v| v * f);
        for &(w, t, _) in &b.g {
            match t {
                920 => {
                    let base = self.pos - self.offsets.active;
                    let mut g92 = if self.offsets.g92_active {
                        self.offsets.g92
                    } else {
                        Vector3::zeros()
                    };
                    for k in 0..3 {
                        if let Some(v) = given(k) {
                            g92[k] = base[k] - v;
                        }
                    }
                    self.finite_offset(g92, b, &w)?;
                    self.offsets.g92 = g92;
                    self.offsets.g92_stored = g92;
                    self.offsets.g92_active = true;
                }
                921 => {
                    self.offsets.g92 = Vector3::zeros();
                    self.offsets.g92_stored = Vector3::zeros();
                    self.offsets.g92_active = false;
                }
                922 => self.offsets.g92_active = false,
                923 => {
                    self.offsets.g92 = self.offsets.g92_stored;
                    self.offsets.g92_active = true;
                }
                100 => self.g10(b, &w)?,
                281 => self.offsets.g28 = self.pos,
                301 => self.offsets.g30 = self.pos,
                _ => {}
            }
        }
        Ok(())
    }

    /// An offset must stay finite in stage units (a finite word can overflow once converted
    /// and subtracted): the error names the block's first axis word.
    fn finite_offset(&self, offset: Vector3<f64>, b: &Block, code: &Word) -> Res {
        if offset.iter().all(|c| c.is_finite()) {
            return Ok(());
        }
        let w = b.axis_word().unwrap_or(*code);
        Err(self.error(
            &w,
            "this offset is not finite in stage units: the coordinate is too large",
            "expected a coordinate that stays finite",
        ))
    }

    fn g10(&mut self, b: &Block, g10: &Word) -> Res {
        let f = self.factor();
        let Some(l) = b.word('L') else {
            return Err(self.error(g10, "G10 needs an `L` word (L2 or L20 here)", "no L"));
        };
        match l.value.round() as i64 {
            l @ (1 | 10 | 11) => return self.g10_tool(b, g10, l),
            2 | 20 => {}
            _ => {
                return Err(self.error(
                    &l,
                    format!(
                        "G10 L{} is not supported (L2 and L20 set work offsets)",
                        l.value
                    ),
                    "L",
                ));
            }
        }
        let Some(p) = b.word('P') else {
            return Err(self.error(
                g10,
                "G10 L2/L20 needs `P` (0 = the current system, 1–9 = G54–G59.3)",
                "no P",
            ));
        };
        let n = p.value.round();
        if (p.value - n).abs() > super::values::INTEGER_TOLERANCE || !(0.0..=9.0).contains(&n) {
            return Err(self.error(
                &p,
                "G10 P must be 0 (the current system) or 1 to 9 (G54–G59.3)",
                "P",
            ));
        }
        if let Some(r) = b.word('R')
            && r.value != 0.0
        {
            return Err(self.error(
                &r,
                "rotated coordinate systems (G10 L2 R) are not supported",
                "R",
            ));
        }
        let cs = if n == 0.0 {
            self.offsets.cs
        } else {
            n as usize - 1
        };
        let g92 = if self.offsets.g92_active {
            self.offsets.g92
        } else {
            Vector3::zeros()
        };
        for (k, c) in ['X', 'Y', 'Z'].into_iter().enumerate() {
            if let Some(v) = b.value(c) {
                self.offsets.g5x[cs][k] = if l.value.round() as i64 == 2 {
                    v * f
                } else {
                    self.pos[k] - g92[k] - v * f
                };
            }
        }
        self.finite_offset(self.offsets.g5x[cs], b, g10)?;
        if cs == self.offsets.cs {
            self.offsets.active = self.offsets.g5x[cs];
        }
        Ok(())
    }

    /// G28 / G30: through the axis words' point (if any) to the stored position.
    pub(crate) fn go_home(&mut self, b: &Block, at: &Word, second: bool) -> Res {
        let home = if second {
            self.offsets.g30
        } else {
            self.offsets.g28
        };
        let axes: Vec<usize> = (0..3).filter(|&k| b.has(['X', 'Y', 'Z'][k])).collect();
        let mut end = home;
        if !axes.is_empty() {
            let via = self.target(b);
            self.traverse(b, at, via)?;
            end = self.pos;
            for &k in &axes {
                end[k] = home[k];
            }
        }
        self.traverse(b, at, end)?;
        let _ = RestKind::Start;
        Ok(())
    }
}
