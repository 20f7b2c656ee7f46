//! The geometry of one motion block, for the interpreter: G5 / G5.1 control points and G2 / G3
//! arcs (centre from IJK or R, LinuxCNC's radius checks in the program's unit, turns, sweep).
//! Tolerances: LinuxCNC's absolute ones for the unit in force (in program-in-stage-units mode
//! the millimetre values are used on the stage's numbers), converted to stage units.

use super::state::Interp;
use crate::diag::Diagnostic;
use crate::program::gcode::arc::{self, Arc};
use crate::program::gcode::bezier;
use crate::program::gcode::codes::{Motion, Plane};
use crate::program::gcode::modal::Block;
use crate::program::gcode::syntax::Word;
use crate::units::LengthUnit;
use nalgebra::Vector3;

impl Interp<'_> {
    pub(crate) fn spline(
        &mut self,
        b: &Block,
        m: Motion,
        end: Vector3<f64>,
        at: &Word,
    ) -> Result<[Vector3<f64>; 4], Diagnostic> {
        let code = if m == Motion::Cubic { "G5" } else { "G5.1" };
        if self.plane != Plane::Xy {
            return Err(self.error(
                at,
                format!(
                    "{code} needs the XY plane (G17); the {} plane is active",
                    self.plane.name()
                ),
                "not in G17",
            ));
        }
        if let Some(z) = b.word('Z') {
            return Err(self.error(
                &z,
                format!("{code} moves in the XY plane only"),
                "Z not allowed",
            ));
        }
        let f = self.factor();
        let (i, j) = (b.value('I').map(|v| v * f), b.value('J').map(|v| v * f));
        if m == Motion::Quadratic {
            if i.is_none() && j.is_none() {
                return Err(self.error(
                    at,
                    "G5.1 needs `I` and/or `J` (the control point)",
                    "no I or J",
                ));
            }
            let ij = [i.unwrap_or(0.0), j.unwrap_or(0.0)];
            if ij == [0.0, 0.0] {
                return Err(self.error(
                    at,
                    "G5.1 with a zero I, J offset",
                    "control point at the start",
                ));
            }
            return Ok(bezier::quadratic(self.pos, ij, end));
        }
        let ij = match (i, j, self.prev_pq) {
            (Some(i), Some(j), _) => [i, j],
            (None, None, Some([p, q])) => [-p, -q],
            (None, None, None) => {
                return Err(self.error(
                    at,
                    "the first G5 of a series needs `I` and `J`",
                    "no I, J and no previous G5 to continue",
                ));
            }
            _ => {
                return Err(self.error(
                    at,
                    "G5 needs both `I` and `J`, or neither",
                    "only one given",
                ));
            }
        };
        let (Some(p), Some(q)) = (b.value('P'), b.value('Q')) else {
            return Err(self.error(at, "G5 needs both `P` and `Q`", "missing P or Q"));
        };
        let pq = [p * f, q * f];
        self.prev_pq = Some(pq);
        Ok(bezier::cubic(self.pos, ij, pq, end))
    }

    pub(crate) fn arc(
        &self,
        b: &Block,
        cw: bool,
        end: Vector3<f64>,
        at: &Word,
    ) -> Result<Arc, Diagnostic> {
        let axes = self.plane.axes();
        let [a, bb, _] = axes;
        let (l1, l2, normal_letter) = match self.plane {
            Plane::Xy => ('I', 'J', 'K'),
            Plane::Zx => ('K', 'I', 'J'),
            Plane::Yz => ('J', 'K', 'I'),
        };
        if let Some(w) = b.word(normal_letter) {
            return Err(self.error(
                &w,
                format!(
                    "`{normal_letter}` word given for an arc in the {} plane",
                    self.plane.name()
                ),
                "offset along the plane normal",
            ));
        }
        let f = self.factor();
        let inch = self.units == LengthUnit::Inch && !self.opts.program_in_stage_units;
        let (radius_tol, spiral_tol) = if inch {
            (
                arc::RADIUS_TOLERANCE_INCH,
                arc::CENTER_ARC_RADIUS_TOLERANCE_INCH,
            )
        } else {
            (
                arc::RADIUS_TOLERANCE_MM,
                arc::CENTER_ARC_RADIUS_TOLERANCE_MM,
            )
        };
        let (radius_tol, spiral_tol) = (radius_tol * f, spiral_tol * f);
        let s = [self.pos[a], self.pos[bb]];
        let e = [end[a], end[bb]];
        let (w1, w2) = (b.word(l1), b.word(l2));
        let center = if let Some(r) = b.word('R') {
            if let Some(w) = w1.or(w2) {
                return Err(self.error(
                    &w,
                    "an arc takes `R` or a centre (I/J/K), not both",
                    "centre word with R",
                ));
            }
            arc::center_from_radius(s, e, r.value * f, cw, radius_tol)
                .map_err(|msg| self.error(&r, msg, "radius"))?
        } else {
            if w1.is_none() && w2.is_none() {
                return Err(self.error(
                    at,
                    format!("arc has no centre: give `{l1}`/`{l2}` or `R`"),
                    "missing arc centre",
                ));
            }
            if self.arc_absolute {
                for (w, l) in [(w1, l1), (w2, l2)] {
                    if w.is_none() {
                        return Err(self.error(
                            at,
                            format!("`{l}` word missing in an absolute-centre arc (G90.1)"),
                            "missing centre coordinate",
                        ));
                    }
                }
                let o = self.offsets.total();
                [w1.unwrap().value * f + o[a], w2.unwrap().value * f + o[bb]]
            } else {
                let o1 = w1.map_or(0.0, |w| w.value * f);
                let o2 = w2.map_or(0.0, |w| w.value * f);
                [s[0] + o1, s[1] + o2]
            }
        };
        let r1 = (s[0] - center[0]).hypot(s[1] - center[1]);
        let r2 = (e[0] - center[0]).hypot(e[1] - center[1]);
        let u = self.program_unit();
        if r1 < radius_tol || r2 < radius_tol {
            return Err(self.error(
                at,
                format!(
                    "zero-radius arc: start radius {} {u}, end radius {} {u}",
                    r1 / f,
                    r2 / f
                ),
                "arc",
            ));
        }
        if b.word('R').is_none() && arc::radii_mismatch(r1, r2, spiral_tol) {
            return Err(self.error(
                at,
                format!(
                    "radius to end of arc differs from radius to start: start radius {:.6} {u}, \
                     end radius {:.6} {u} (difference {:.6} {u}, more than LinuxCNC's tolerance)",
                    r1 / f,
                    r2 / f,
                    (r1 - r2).abs() / f
                ),
                "arc",
            ));
        }
        let turns = self.turns(b)?;
        let theta = |p: [f64; 2]| (p[1] - center[1]).atan2(p[0] - center[0]);
        let sweep = arc::sweep(theta(s), theta(e), if cw { -turns } else { turns });
        let arc = Arc {
            start: self.pos,
            end,
            center,
            axes,
            sweep,
        };
        if !(center.iter().all(|c| c.is_finite()) && arc.shape().length().is_finite()) {
            let w = b.word('R').or(w1).or(w2).unwrap_or(*at);
            return Err(self.error(
                &w,
                "the arc's centre or length is not finite in stage units: the arc is too large",
                "expected an arc of finite size",
            ));
        }
        Ok(arc)
    }

    pub(crate) fn turns(&self, b: &Block) -> Result<i64, Diagnostic> {
        /// `P` must be a whole number of turns; this much off is read as whole.
        const TURNS_INTEGER_TOLERANCE: f64 = 1e-6;
        let Some(p) = b.word('P') else { return Ok(1) };
        let n = p.value.round();
        if (p.value - n).abs() > TURNS_INTEGER_TOLERANCE || n < 1.0 || n > arc::MAX_TURNS as f64 {
            return Err(self.error(
                &p,
                format!(
                    "arc turns `P` must be a whole number from 1 to {}",
                    arc::MAX_TURNS
                ),
                "turns",
            ));
        }
        Ok(n as i64)
    }
}
