//! Cutter (kerf) radius compensation, G40 / G41 / G42 / G41.1 / G42.1, as LinuxCNC's
//! interpreter does it (`convert_cutter_compensation_on/off`, `convert_straight_comp1/2`,
//! `convert_arc_comp1/2`, and the queue of `interp_queue.cc`), in the XY plane (G17).
//!
//! - G41 (left) / G42 (right) `D n` take the radius from tool n's diameter in the tool
//!   table (no D: the loaded tool, none here, so radius 0: no compensation); G41.1 / G42.1
//!   `D d` take the diameter d itself (program units; `L`, a lathe orientation, is ignored).
//!   A negative diameter swaps the sides.
//! - The entry (the first move after G41/G42) ends at the programmed end moved by r
//!   perpendicular to the entry line (an entry arc: outward or inward at its end, with the
//!   centre moved so that the arc still starts at the uncompensated start); its length must
//!   exceed r.
//! - Later moves are offset by r to their side. At each joint ([`corner`]): an outside corner
//!   gets an arc of radius r around the programmed corner (a straight traverse for G0), an
//!   inside corner cuts the previous compensated move back to the intersection with the next
//!   — a move that would have to run backwards for that (a gouge) is an error; an arc the
//!   tool runs inside of must be larger than r.
//! - Moves stay queued until the next XY move decides their end (Z-only moves and dwells
//!   after them wait with them); G40, M2 and the end of the program flush the queue. The
//!   exit move after G40 runs from the compensated point to the programmed one and must be
//!   straight.
//!
//! The compensated moves are the interpreter's moves: the builder blends them like any other
//! (so G64 tolerances hold about the compensated path).

pub(crate) mod corner;
pub(crate) mod queue;

use super::state::Interp;
use crate::diag::Diagnostic;
use crate::path::{MotionKind, RestKind, SegmentMeta};
use crate::program::gcode::arc::{self, Arc};
use crate::program::gcode::codes::Plane;
use crate::program::gcode::modal::Block;
use crate::program::gcode::syntax::Word;
use corner::{Corner, Element, Side, direction, toward};
use nalgebra::Vector3;
use queue::Queued;
use std::f64::consts::FRAC_PI_2;

type Res = Result<(), Diagnostic>;

/// A compensated arc whose end moves by less than this (radians of sweep) is not a gouge.
const GOUGE_SWEEP_TOLERANCE_RAD: f64 = 1e-9;
/// |cos| of the entry arc's triangle angle below this: the entry arc has no centre.
const ENTRY_ARC_DEGENERATE: f64 = 1e-9;

impl Interp<'_> {
    /// Whether motion is compensated now.
    pub(crate) fn comp_active(&self) -> bool {
        self.comp.side.is_some()
    }

    /// G40, G41, G41.1, G42, G42.1 on block `b`.
    pub(crate) fn cutter_comp_codes(&mut self, b: &Block) -> Res {
        let Some(&(w, t, _)) =
            b.g.iter()
                .find(|(_, t, _)| matches!(t, 400 | 410 | 411 | 420 | 421))
        else {
            return Ok(());
        };
        if t == 400 {
            if self.comp_active() && !self.comp.first_move {
                self.comp_flush()?;
                self.comp.arc_not_allowed = true;
            }
            self.comp.side = None;
            self.comp.first_move = true;
            return Ok(());
        }
        if self.comp_active() {
            return Err(self.error(&w, "Cannot turn cutter radius comp on when on", "G40 first"));
        }
        if self.plane != Plane::Xy {
            return Err(self.error(
                &w,
                format!(
                    "cutter radius compensation in the {} plane is not supported (G17 only)",
                    self.plane.name()
                ),
                "not in G17",
            ));
        }
        let code = if t < 420 { "G41" } else { "G42" };
        let diameter = if t % 10 == 1 {
            let Some(d) = b.word('D') else {
                return Err(self.error(&w, format!("{code}.1 with no D word"), "no D"));
            };
            d.value * self.factor()
        } else {
            match b.word('D') {
                None => 0.0,
                Some(d) => {
                    let n = self.whole_tool_number(
                        &d,
                        &format!("{code} requires D word to be a whole number"),
                    )?;
                    let tool = self.tool(n, &d)?;
                    tool.diameter * self.tools.unit.factor_to(self.opts.stage_unit)
                }
            }
        };
        let side = if t < 420 { Side::Left } else { Side::Right };
        let side = if diameter < 0.0 { side.flipped() } else { side };
        self.comp.radius = diameter.abs() / 2.0;
        self.comp.side = (self.comp.radius > 0.0).then_some(side);
        self.comp.first_move = true;
        self.comp.programmed = None;
        Ok(())
    }

    /// Refuses `what` while compensation is on (canned cycles, G28/G30, G53, G5, planes).
    pub(crate) fn refuse_with_comp(&self, w: &Word, message: &str) -> Res {
        if self.comp_active() {
            return Err(self.error(w, message, "cutter compensation is on (G40 first)"));
        }
        Ok(())
    }

    /// Before a non-compensated move: the exit after G40 must be straight.
    pub(crate) fn comp_exit_check(&mut self, at: &Word, is_arc: bool) -> Res {
        if std::mem::take(&mut self.comp.arc_not_allowed) && is_arc {
            return Err(self.error(
                at,
                "The move just after exiting cutter compensation mode must be straight, not an arc",
                "an arc right after G40",
            ));
        }
        Ok(())
    }

    /// A straight move (G0 when `rapid`, else G1) to the programmed `end`, compensated.
    pub(crate) fn comp_straight(&mut self, at: &Word, end: Vector3<f64>, meta: SegmentMeta) -> Res {
        let (side, r) = (self.comp.side.expect("compensation on"), self.comp.radius);
        let s = side.sign();
        let c = [self.pos.x, self.pos.y];
        let p = [end.x, end.y];
        if self.comp.first_move {
            if (p[0] - c[0]).hypot(p[1] - c[1]) <= r {
                return Err(self.error(
                    at,
                    "Length of cutter compensation entry move is not greater than the tool radius",
                    "entry move",
                ));
            }
            let e = toward(p, r, direction(c, p) + s * FRAC_PI_2);
            self.comp.first_move = false;
            self.comp.endpoint = self.pos;
            let dir = [p[0] - c[0], p[1] - c[1]];
            self.enqueue_line(Vector3::new(e[0], e[1], end.z), dir, meta);
            self.comp.programmed = Some(end);
            return Ok(());
        }
        let op = self.comp.programmed.expect("a compensated move before");
        let o = [op.x, op.y];
        if p == o {
            self.enqueue_line(Vector3::new(c[0], c[1], end.z), [0.0, 0.0], meta);
            self.comp.programmed = Some(end);
            return Ok(());
        }
        let theta = direction(o, c);
        let alpha = direction(o, p);
        let dir = [p[0] - o[0], p[1] - o[1]];
        let normal = alpha + s * FRAC_PI_2;
        let mid = toward(o, r, normal);
        let e = toward(p, r, normal);
        let beta = corner::turn(side, theta, alpha);
        let start = match corner::classify(beta, self.front_h_shape(side)) {
            Corner::Convex => {
                self.comp_flush()?;
                if meta.kind == MotionKind::Rapid {
                    let to_mid = [mid[0] - c[0], mid[1] - c[1]];
                    self.enqueue_line(Vector3::new(mid[0], mid[1], self.pos.z), to_mid, meta);
                } else {
                    self.enqueue_corner_arc(side, o, mid, meta, at);
                }
                self.comp_flush()?;
                mid
            }
            Corner::Concave(beta) => {
                let cut = match self.front_element(side) {
                    Some(Element::Circle(cc, cr)) => {
                        corner::intersect(Element::Circle(cc, cr), Element::Line(mid, alpha), c)
                    }
                    _ => corner::retreat(beta, r).map(|d| toward(c, d, theta + s * FRAC_PI_2)),
                };
                let Some(cut) = cut else {
                    return Err(self.gouge(at, meta.kind));
                };
                self.move_endpoint_and_flush(cut, at)?;
                cut
            }
            Corner::Tangent => {
                self.comp_flush()?;
                c
            }
        };
        debug_assert!((start[0] - self.pos.x).hypot(start[1] - self.pos.y) < 1e-6 * (1.0 + r));
        self.pos.x = start[0];
        self.pos.y = start[1];
        self.comp.endpoint = self.pos;
        self.enqueue_line(Vector3::new(e[0], e[1], end.z), dir, meta);
        self.comp.programmed = Some(end);
        Ok(())
    }

    /// An arc (G2 when `cw`) to the programmed `end`, compensated.
    pub(crate) fn comp_arc(
        &mut self,
        b: &Block,
        cw: bool,
        end: Vector3<f64>,
        at: &Word,
        meta: SegmentMeta,
    ) -> Res {
        let (side, r) = (self.comp.side.expect("compensation on"), self.comp.radius);
        let ccw = !cw;
        let inside = side.inside(ccw);
        let turns = self.turns(b)?;
        let start_prog = self
            .comp
            .programmed
            .filter(|_| !self.comp.first_move)
            .unwrap_or(self.pos);
        let physical = self.pos;
        self.pos = start_prog;
        let programmed = self.arc(b, cw, end, at);
        self.pos = physical;
        let programmed = programmed?;
        let center = programmed.center;
        let (s0, p) = ([start_prog.x, start_prog.y], [end.x, end.y]);
        let arc_r = (center[0] - p[0]).hypot(center[1] - p[1]);
        let too_small = || {
            self.error(
                at,
                "Tool radius not less than arc radius with comp",
                "the tool runs inside this arc",
            )
        };
        if inside && arc_r <= r {
            return Err(too_small());
        }
        let out = |q: [f64; 2]| {
            if inside {
                direction(q, center)
            } else {
                direction(center, q)
            }
        };
        let e = toward(p, r, out(p));
        if self.comp.first_move {
            if (p[0] - s0[0]).hypot(p[1] - s0[1]) <= r {
                return Err(self.error(
                    at,
                    "Radius of cutter compensation entry arc is not greater than the tool radius",
                    "entry arc",
                ));
            }
            // The compensated arc keeps its start: its centre moves along end → centre so
            // that both ends are equally far from it.
            let half_chord = (s0[0] - e[0]).hypot(s0[1] - e[1]) / 2.0;
            let ab = direction(e, center);
            let a = direction(e, s0) - ab;
            if a.cos().abs() < ENTRY_ARC_DEGENERATE {
                return Err(too_small());
            }
            let c = toward(e, half_chord / a.cos(), ab);
            self.comp.first_move = false;
            self.comp.endpoint = self.pos;
            self.enqueue_arc(c, Vector3::new(e[0], e[1], end.z), ccw, turns, meta, at);
            self.comp.programmed = Some(end);
            return Ok(());
        }
        let c = [self.pos.x, self.pos.y];
        let o = s0;
        let mid = toward(o, r, out(o));
        let theta = direction(o, c);
        let to_center = direction(o, center);
        let alpha = if ccw {
            to_center - FRAC_PI_2
        } else {
            to_center + FRAC_PI_2
        };
        let beta = corner::turn(side, theta, alpha);
        let comp_r = if inside { arc_r - r } else { arc_r + r };
        let start = match corner::classify(beta, self.front_h_shape(side)) {
            Corner::Convex => {
                self.comp_flush()?;
                self.enqueue_corner_arc(side, o, mid, meta, at);
                self.comp_flush()?;
                mid
            }
            Corner::Concave(_) => {
                let previous = self
                    .front_element(side)
                    .unwrap_or(Element::Line(c, theta - side.sign() * FRAC_PI_2));
                let Some(cut) = corner::intersect(previous, Element::Circle(center, comp_r), c)
                else {
                    return Err(self.gouge(at, MotionKind::Arc));
                };
                self.move_endpoint_and_flush(cut, at)?;
                cut
            }
            Corner::Tangent => {
                self.comp_flush()?;
                c
            }
        };
        self.pos.x = start[0];
        self.pos.y = start[1];
        self.comp.endpoint = self.pos;
        self.enqueue_arc(
            center,
            Vector3::new(e[0], e[1], end.z),
            ccw,
            turns,
            meta,
            at,
        );
        self.comp.programmed = Some(end);
        Ok(())
    }

    /// LinuxCNC's gouge messages by the kind of move that cannot reach the corner.
    fn gouge(&self, at: &Word, kind: MotionKind) -> Diagnostic {
        let what = match kind {
            MotionKind::Rapid => "Straight traverse",
            MotionKind::Arc => "Arc move",
            _ => "Straight feed",
        };
        self.error(
            at,
            format!("{what} in concave corner cannot be reached by the tool without gouging"),
            "the compensated path would run backwards here",
        )
    }

    /// The previous XY move's compensated element, seen from its end.
    fn front_element(&self, side: Side) -> Option<Element> {
        let o = self.comp.programmed?;
        let c = [self.pos.x, self.pos.y];
        let tangent = direction([o.x, o.y], c) - side.sign() * FRAC_PI_2;
        self.comp.queue.iter().find_map(|q| match q {
            Queued::Line { dir, .. } if *dir != [0.0, 0.0] => Some(Element::Line(c, tangent)),
            Queued::Arc { arc, .. } => Some(Element::Circle(
                arc.center,
                (c[0] - arc.center[0]).hypot(c[1] - arc.center[1]),
            )),
            _ => None,
        })
    }

    /// LinuxCNC's "h" case: the previous move is an arc turning away from the tool's side.
    fn front_h_shape(&self, side: Side) -> bool {
        self.comp
            .queue
            .iter()
            .find_map(|q| match q {
                Queued::Arc { arc, .. } => Some(arc.sweep),
                Queued::Line { dir, .. } if *dir != [0.0, 0.0] => Some(0.0),
                _ => None,
            })
            .is_some_and(|sweep| {
                (side == Side::Right && sweep > 0.0) || (side == Side::Left && sweep < 0.0)
            })
    }

    /// Queues a straight move from here to `end`; `dir`: its programmed XY direction.
    fn enqueue_line(&mut self, end: Vector3<f64>, dir: [f64; 2], meta: SegmentMeta) {
        self.comp.queue.push(Queued::Line { end, dir, meta });
        self.pos = end;
    }

    fn enqueue_arc(
        &mut self,
        center: [f64; 2],
        end: Vector3<f64>,
        ccw: bool,
        turns: i64,
        meta: SegmentMeta,
        at: &Word,
    ) {
        let theta = |q: &Vector3<f64>| (q.y - center[1]).atan2(q.x - center[0]);
        let signed = if ccw { turns } else { -turns };
        let arc = Arc {
            start: self.pos,
            end,
            center,
            axes: [0, 1, 2],
            sweep: arc::sweep(theta(&self.pos), theta(&end), signed),
        };
        self.comp.queue.push(Queued::Arc {
            arc,
            turns: signed,
            meta: SegmentMeta {
                kind: MotionKind::Arc,
                ..meta
            },
            at: *at,
        });
        self.pos = end;
    }

    /// The arc of radius r around the programmed corner `o` from here to `mid`.
    fn enqueue_corner_arc(
        &mut self,
        side: Side,
        o: [f64; 2],
        mid: [f64; 2],
        meta: SegmentMeta,
        at: &Word,
    ) {
        let end = Vector3::new(mid[0], mid[1], self.pos.z);
        self.enqueue_arc(o, end, side == Side::Right, 1, meta, at);
    }

    /// A dwell or stop while moves wait: it waits with them.
    pub(crate) fn comp_rest(&mut self, kind: RestKind, line: usize) {
        if self.comp.queue.is_empty() {
            self.builder.rest(kind, line);
        } else {
            self.comp.queue.push(Queued::Rest(kind, line));
        }
    }

    /// Moves the XY end of every queued move to `p` (LinuxCNC's `move_endpoint_and_flush`):
    /// a line that would run against its programmed direction, or an arc that would sweep
    /// further than programmed, gouges.
    fn move_endpoint_and_flush(&mut self, p: [f64; 2], at: &Word) -> Res {
        let from = [self.comp.endpoint.x, self.comp.endpoint.y];
        for k in 0..self.comp.queue.len() {
            match &mut self.comp.queue[k] {
                Queued::Line { end, dir, meta } => {
                    let moved = [p[0] - from[0], p[1] - from[1]];
                    if dir[0] * moved[0] + dir[1] * moved[1] < 0.0 {
                        let kind = meta.kind;
                        return Err(self.gouge(at, kind));
                    }
                    end.x = p[0];
                    end.y = p[1];
                }
                Queued::Arc { arc, turns, .. } => {
                    let c = arc.center;
                    let theta = |q: [f64; 2]| (q[1] - c[1]).atan2(q[0] - c[0]);
                    let sweep = arc::sweep(theta(from), theta(p), *turns);
                    if sweep.abs() > arc.sweep.abs() + GOUGE_SWEEP_TOLERANCE_RAD {
                        return Err(self.gouge(at, MotionKind::Arc));
                    }
                    arc.sweep = sweep;
                    arc.end.x = p[0];
                    arc.end.y = p[1];
                }
                Queued::Rest(..) => {}
            }
        }
        self.pos.x = p[0];
        self.pos.y = p[1];
        self.comp_flush()
    }

    /// Sends the queued moves to the builder as they are.
    pub(crate) fn comp_flush(&mut self) -> Res {
        let queue = std::mem::take(&mut self.comp.queue);
        if queue.is_empty() {
            return Ok(());
        }
        let current = self.pos;
        self.pos = self.comp.endpoint;
        for q in queue {
            match q {
                Queued::Line { end, meta, .. } => self.straight_to(meta.line, end, meta),
                Queued::Arc {
                    arc, meta, at: w, ..
                } => {
                    let arc = Arc {
                        start: self.pos,
                        ..arc
                    };
                    self.push_arc_move(&arc, meta, &w)?;
                    self.pos = arc.end;
                    self.update_tool(meta.line);
                }
                Queued::Rest(kind, line) => self.builder.rest(kind, line),
            }
        }
        self.pos = current;
        self.comp.endpoint = current;
        Ok(())
    }

    /// At M2 / M30 or the end of the file: the waiting moves run.
    pub(crate) fn end_of_program(&mut self) -> Res {
        self.comp_flush()
    }

    /// `D` or `H` as a tool number.
    pub(crate) fn whole_tool_number(&self, w: &Word, message: &str) -> Result<u32, Diagnostic> {
        let n = w.value.round();
        if (w.value - n).abs() > super::values::INTEGER_TOLERANCE {
            return Err(self.error(w, message, "not a whole number"));
        }
        if n < 0.0 || n > f64::from(u32::MAX) {
            return Err(self.error(w, "negative tool number", "a tool number is ≥ 0"));
        }
        Ok(n as u32)
    }

    /// Tool `n` of the table; LinuxCNC's error when it is missing from a given table. With no
    /// `--tool-table` every tool has no diameter and no offsets (warned once), as before
    /// tool tables were read.
    pub(crate) fn tool(
        &mut self,
        n: u32,
        w: &Word,
    ) -> Result<crate::program::tool_table::Tool, Diagnostic> {
        if let Some(t) = self.tools.get(n) {
            return Ok(*t);
        }
        if self.opts.tool_table.is_none() {
            self.warn_once_labelled(
                "no tool table".into(),
                w,
                format!(
                    "no tool table (--tool-table FILE): tool {n} is taken as diameter 0 and \
                     no length offset, so compensation and length offsets do nothing"
                ),
                "tool taken as zero-sized (warned once)",
            );
            return Ok(crate::program::tool_table::Tool::new(n));
        }
        Err(self.error(
            w,
            format!("Requested tool {n} not found in the tool table"),
            "not in the tool table",
        ))
    }
}
