//! Canned cycles G73, G81, G82, G83, G85, G86, G89 in the XY plane (G17), as LinuxCNC's
//! `convert_cycle_*` run them, with G98 (retract to the old Z) / G99 (to R):
//!
//! 1. A series of cycle blocks (until a non-cycle motion mode or G80) remembers the initial
//!    level: Z when it starts. If that is below R, Z first traverses up to R (which becomes the
//!    initial level).
//! 2. For each of the L repeats (default 1; with G91 X, Y step incrementally, R is relative to
//!    the Z at the start and Z to R): traverse to the hole at the old level (G98: the initial
//!    level; G99: the current Z; then the clear height), traverse Z to R, then the strokes: G81 feed to Z; G82 feed, dwell P; G83 peck by Q, back to R
//!    between pecks and rapid down to 0.254 mm (0.010 in) above the last depth; G73 peck by Q
//!    with a 0.254 mm chip-break retract; G85 feed in, feed out to R; G86 feed in, dwell P,
//!    rapid out; G89 feed in, dwell P, feed out to R. Then traverse to the clear height
//!    (G98: the initial level; G99: R). This is rs274's sequence of canonical moves.
//!
//! Z, R, P, Q are sticky between cycle blocks. On an XY stage with `--extra-axes ignore|tool`
//! the Z strokes are zero-length; each hole is then an exact-stop rest point (and, with
//! `tool`, the tool is on while Z is below the tool height).

use super::codes::{Cycle, Plane};
use super::interp::Interp;
use super::modal::Block;
use super::syntax::Word;
use crate::diag::Diagnostic;
use crate::path::RestKind;

/// LinuxCNC's G73_RAPID_DELTA / G83_RAPID_DELTA, in inches.
const PECK_CLEARANCE_INCH: f64 = 0.010;
/// Millimetres per inch.
const MM_PER_INCH: f64 = 25.4;

#[derive(Debug, Clone, Copy)]
pub(super) struct CycleState {
    /// G98 (the default) true, G99 false.
    pub retract_old_z: bool,
    /// Sticky Z (bottom), R, P, Q as written (program units; Z, R already absolute if G90).
    pub z: Option<f64>,
    pub r: Option<f64>,
    pub p: Option<f64>,
    pub q: Option<f64>,
    /// The initial level of the current series (machine Z), `None` outside a series.
    pub initial_z: Option<f64>,
}

impl Default for CycleState {
    fn default() -> Self {
        CycleState {
            retract_old_z: true,
            z: None,
            r: None,
            p: None,
            q: None,
            initial_z: None,
        }
    }
}

type Res = Result<(), Diagnostic>;

impl Interp<'_> {
    pub(super) fn canned_cycle(&mut self, b: &Block, c: Cycle, at: &Word) -> Res {
        if self.plane != Plane::Xy {
            return Err(self.error(
                at,
                format!(
                    "canned cycles run in the XY plane (G17) here; the {} plane is active",
                    self.plane.name()
                ),
                "not in G17",
            ));
        }
        let f = self.factor();
        let zoff = self.offsets.total().z;
        let sticky = |v: Option<f64>, old: Option<f64>| v.or(old);
        self.cycle.z = sticky(b.value('Z'), self.cycle.z);
        self.cycle.r = sticky(b.value('R'), self.cycle.r);
        self.cycle.p = sticky(b.value('P'), self.cycle.p);
        self.cycle.q = sticky(b.value('Q'), self.cycle.q);
        let (Some(z), Some(r)) = (self.cycle.z, self.cycle.r) else {
            return Err(self.error(
                at,
                "a canned cycle needs `Z` (bottom) and `R` (retract plane)",
                "missing Z or R",
            ));
        };
        let old_z = self.pos.z;
        let (r, bottom) = if self.absolute {
            (r * f + zoff, z * f + zoff)
        } else {
            (old_z + r * f, old_z + r * f + z * f)
        };
        let repeats = match b.word('L') {
            Some(l) if l.value.round() < 1.0 => {
                return Err(self.error(&l, "canned cycle repeats `L` must be at least 1", "L"));
            }
            Some(l) => l.value.round() as usize,
            None => 1,
        };
        let peck = match c {
            Cycle::G73 | Cycle::G83 => match self.cycle.q {
                Some(q) if q > 0.0 => Some(q * f),
                _ => return Err(self.error(at, "G73 / G83 need a positive peck depth `Q`", "Q")),
            },
            _ => None,
        };
        let dwell = self.cycle.p.unwrap_or(0.0);
        let clearance = self.peck_clearance();
        let mut initial = self.cycle.initial_z.unwrap_or(self.pos.z);
        if initial < r {
            let mut up = self.pos;
            up.z = r;
            self.traverse(b, at, up)?;
            initial = r;
        }
        self.cycle.initial_z = Some(initial);
        let clear_z = if self.cycle.retract_old_z { initial } else { r };
        let mut old_z = if self.cycle.retract_old_z {
            initial
        } else {
            self.pos.z
        };
        let hole0 = self.pos;
        for k in 1..=repeats {
            let mut hole = self.pos;
            let offs = self.offsets.total();
            for (i, letter) in ['X', 'Y'].into_iter().enumerate() {
                if let Some(v) = b.value(letter) {
                    hole[i] = if self.absolute {
                        v * f + offs[i]
                    } else {
                        hole0[i] + v * f * k as f64
                    };
                }
            }
            hole.z = old_z;
            self.traverse(b, at, hole)?;
            old_z = clear_z;
            if self.pos.z != r {
                self.traverse(b, at, with_z(hole, r))?;
            }
            self.cycle_strokes(b, c, at, hole, r, bottom, peck, clearance, dwell)?;
            if self.dropped[2] {
                // The strokes took no path: the hole is still a stop.
                self.builder.rest(RestKind::ExactStop, b.line);
            }
            self.traverse(b, at, with_z(hole, clear_z))?;
        }
        Ok(())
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

    #[allow(clippy::too_many_arguments)]
    fn cycle_strokes(
        &mut self,
        b: &Block,
        c: Cycle,
        at: &Word,
        hole: nalgebra::Vector3<f64>,
        r: f64,
        bottom: f64,
        peck: Option<f64>,
        clearance: f64,
        dwell: f64,
    ) -> Res {
        let at_z = |z| with_z(hole, z);
        match c {
            Cycle::G81 => self.feed_to(b, at, at_z(bottom))?,
            Cycle::G82 | Cycle::G86 => {
                self.feed_to(b, at, at_z(bottom))?;
                self.builder
                    .rest(RestKind::Dwell { seconds: dwell }, b.line);
            }
            Cycle::G85 => {
                self.feed_to(b, at, at_z(bottom))?;
                self.feed_to(b, at, at_z(r))?;
            }
            Cycle::G89 => {
                self.feed_to(b, at, at_z(bottom))?;
                self.builder
                    .rest(RestKind::Dwell { seconds: dwell }, b.line);
                self.feed_to(b, at, at_z(r))?;
            }
            Cycle::G73 | Cycle::G83 => {
                let delta = peck.expect("checked by the caller");
                let mut depth = r - delta;
                while depth > bottom {
                    self.feed_to(b, at, at_z(depth))?;
                    if c == Cycle::G83 {
                        self.traverse(b, at, at_z(r))?;
                        self.traverse(b, at, at_z(depth + clearance))?;
                    } else {
                        self.traverse(b, at, at_z(depth + clearance))?;
                    }
                    depth -= delta;
                }
                self.feed_to(b, at, at_z(bottom))?;
            }
        }
        Ok(())
    }
}

fn with_z(mut p: nalgebra::Vector3<f64>, z: f64) -> nalgebra::Vector3<f64> {
    p.z = z;
    p
}
