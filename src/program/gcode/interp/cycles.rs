//! Canned cycles G73, G81–G89 in any plane (G17: drilling along Z at X Y; G18: along Y at
//! Z X; G19: along X at Y Z), as LinuxCNC 2.9's `convert_cycle_*` run them, with G98
//! (retract to the initial level) / G99 (to R; rs274's default):
//!
//! 1. A series of cycle blocks (until a non-cycle motion mode or G80) remembers its initial
//!    level I: the position along the drilling axis when it starts. Each block: if I is
//!    below R, the tool first traverses (along the drilling axis) up to R, and the block's
//!    old level is R, else I. The clear level is the old level on G98, R on G99.
//! 2. For each of the L repeats (default 1; with G91 the hole position steps incrementally,
//!    R is relative to I and the bottom to R): traverse to the hole at the current level if
//!    this is the first repeat and that is above R, else at the clear level; traverse to R;
//!    run the cycle's strokes (`cycle_strokes.rs`); traverse to the clear level.
//!
//! Words, as LinuxCNC checks them: a block that starts a cycle mode (a different cycle, or
//! after G80 or another motion) must give the bottom (the drilling axis's word) and R, and
//! P for G82 G86 G88 G89, Q for G73 G83, I J K for G87; within the same mode they are
//! sticky. The moves run in exact-path mode (G61, LinuxCNC's rule: no blending inside a
//! cycle). R below the bottom and L < 1 are errors; G84 needs the spindle turning clockwise
//! (M3), G86–G88 turning at all. On a stage without the drilling axis (`--extra-axes
//! ignore|tool`) the strokes are zero-length; each hole is then an exact-stop rest point
//! (and, with `tool`, the tool is on while Z is below the tool height).

use super::state::Interp;
use crate::diag::Diagnostic;
use crate::path::RestKind;
use crate::program::gcode::codes::{Cycle, PathControl, Spindle};
use crate::program::gcode::modal::Block;
use crate::program::gcode::syntax::Word;
use nalgebra::Vector3;

/// The axis words, by axis index.
const AXIS_LETTERS: [char; 3] = ['X', 'Y', 'Z'];
/// G87's offset words, by axis index (LinuxCNC maps I J K to X Y Z in every plane).
const OFFSET_LETTERS: [char; 3] = ['I', 'J', 'K'];

/// The levels of one cycle block along the drilling axis (machine coordinates).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Levels {
    /// The drilling axis (0 x, 1 y, 2 z).
    pub axis: usize,
    pub r: f64,
    pub bottom: f64,
    /// G98: the initial level; G99: R.
    pub clear: f64,
    /// G73 / G83: the peck depth Q (machine units, > 0).
    pub peck: Option<f64>,
}

type Res = Result<(), Diagnostic>;

impl Interp<'_> {
    /// One cycle block. Its moves run in exact-path mode (G61) whatever the mode in force,
    /// as LinuxCNC's cycles do: no corner of a cycle is blended.
    pub(crate) fn canned_cycle(&mut self, b: &Block, c: Cycle, at: &Word) -> Res {
        let mode = std::mem::replace(&mut self.path, PathControl::ExactPath);
        let done = self.cycle_block(b, c, at);
        self.path = mode;
        done
    }

    fn cycle_block(&mut self, b: &Block, c: Cycle, at: &Word) -> Res {
        let [first, second, axis] = self.plane.axes();
        self.require_cycle_words(b, c, at, axis)?;
        self.check_spindle(c, at)?;
        let st = &mut self.cycle;
        st.bottom = b.value(AXIS_LETTERS[axis]).or(st.bottom);
        st.r = b.value('R').or(st.r);
        st.p = b.value('P').or(st.p);
        st.q = b.value('Q').or(st.q);
        for (k, letter) in OFFSET_LETTERS.into_iter().enumerate() {
            st.ijk[k] = b.value(letter).or(st.ijk[k]);
        }
        st.mode = Some(c);
        let repeats = self.repeats(b)?;
        let mut current = self.pos[axis];
        let initial = *self.cycle.initial_level.get_or_insert(current);
        let (r, bottom) = self.r_and_bottom(b, at, axis, initial)?;
        let mut old = initial;
        if old < r {
            self.traverse(b, at, with_axis(self.pos, axis, r))?;
            (old, current) = (r, r);
        }
        let clear = if self.cycle.retract_old_z { old } else { r };
        let peck = self.peck_depth(c, at)?;
        self.check_cycle_size(b, at, repeats, peck.map(|q| (r - bottom) / q))?;
        let levels = Levels {
            axis,
            r,
            bottom,
            clear,
            peck,
        };
        let f = self.factor();
        let start = self.pos;
        for k in 1..=repeats {
            let mut hole = self.pos;
            let offs = self.offsets.total();
            for i in [first, second] {
                if let Some(v) = b.value(AXIS_LETTERS[i]) {
                    hole[i] = if self.absolute {
                        v * f + offs[i]
                    } else {
                        start[i] + v * f * k as f64
                    };
                }
            }
            // The first hole is approached at the current level when that is above R, later
            // ones (and a first one from below R) at the clear level.
            let approach = if k == 1 && current > r {
                current
            } else {
                clear
            };
            self.traverse(b, at, with_axis(hole, axis, approach))?;
            self.traverse(b, at, with_axis(hole, axis, r))?;
            self.cycle_strokes(b, c, at, hole, levels)?;
            if self.dropped[axis] {
                // The strokes took no path: the hole is still a stop.
                self.builder.rest(RestKind::ExactStop, b.line);
            }
            self.traverse(b, at, with_axis(hole, axis, clear))?;
        }
        Ok(())
    }

    /// LinuxCNC's checks of the words a block that starts a cycle mode must give.
    fn require_cycle_words(&self, b: &Block, c: Cycle, at: &Word, axis: usize) -> Res {
        if self.cycle.mode == Some(c) {
            return Ok(());
        }
        let letter = AXIS_LETTERS[axis];
        let mut needed = vec![
            (letter, "the bottom of the hole"),
            ('R', "the retract plane"),
        ];
        match c {
            Cycle::G82 | Cycle::G86 | Cycle::G88 | Cycle::G89 => needed.push(('P', "the dwell")),
            Cycle::G73 | Cycle::G83 => needed.push(('Q', "the peck depth")),
            Cycle::G87 => needed
                .extend(OFFSET_LETTERS.map(|l| (l, "the offsets and the top of the back bore"))),
            Cycle::G81 | Cycle::G84 | Cycle::G85 => {}
        }
        match needed.into_iter().find(|(l, _)| !b.has(*l)) {
            None => Ok(()),
            Some((l, what)) => Err(self.error(
                at,
                format!(
                    "{} needs `{l}` ({what}) on the block that starts it (after G80 or \
                     another motion mode)",
                    cycle_name(c)
                ),
                &format!("no {l}"),
            )),
        }
    }

    /// G84 taps with the spindle turning clockwise; G86–G88 need it turning.
    fn check_spindle(&self, c: Cycle, at: &Word) -> Res {
        let problem = match (c, self.spindle) {
            (Cycle::G84, Spindle::CounterClockwise) => "the spindle turns counter-clockwise (M4)",
            (Cycle::G84 | Cycle::G86 | Cycle::G87 | Cycle::G88, Spindle::Stopped) => {
                "the spindle is not turning (no M3 / M4 in force)"
            }
            _ => return Ok(()),
        };
        let needs = if c == Cycle::G84 { "M3" } else { "M3 or M4" };
        Err(self.error(
            at,
            format!("{} needs {needs}: {problem}", cycle_name(c)),
            "spindle not turning",
        ))
    }

    /// G73 / G83's peck depth Q in stage units: positive.
    fn peck_depth(&self, c: Cycle, at: &Word) -> Result<Option<f64>, Diagnostic> {
        match (c, self.cycle.q) {
            (Cycle::G73 | Cycle::G83, Some(q)) if q > 0.0 => Ok(Some(q * self.factor())),
            (Cycle::G73 | Cycle::G83, _) => {
                Err(self.error(at, "G73 / G83 need a positive peck depth `Q`", "Q"))
            }
            _ => Ok(None),
        }
    }

    /// The block's holes × pecks must stay within the loop cap (`max_loop_iterations`): a
    /// tiny Q or a huge L would otherwise generate moves without bound.
    fn check_cycle_size(
        &self,
        b: &Block,
        at: &Word,
        repeats: usize,
        pecks: Option<f64>,
    ) -> Result<(), Diagnostic> {
        let cap = self.opts.max_loop_iterations as f64;
        let total = repeats as f64 * pecks.map_or(1.0, |p| p.ceil().max(1.0));
        if total <= cap {
            return Ok(());
        }
        let (w, what) = match pecks {
            Some(p) => (
                b.word('Q').unwrap_or(*at),
                format!("{repeats} × {:.0} pecks", p.ceil()),
            ),
            None => (b.word('L').unwrap_or(*at), format!("{repeats} repeats")),
        };
        Err(self.error(
            &w,
            format!(
                "this canned cycle would run {what}, more than the loop cap of {cap:.0} \
                 (`max_loop_iterations`)"
            ),
            "too many",
        ))
    }

    fn repeats(&self, b: &Block) -> Result<usize, Diagnostic> {
        match b.word('L') {
            Some(l) if l.value.round() < 1.0 => {
                Err(self.error(&l, "canned cycle repeats `L` must be at least 1", "L"))
            }
            // Saturating: an absurd L is caught by the loop cap, not wrapped.
            Some(l) => Ok(l.value.round().min(u32::MAX as f64) as usize),
            None => Ok(1),
        }
    }

    /// R and the bottom in machine coordinates along the drilling axis: absolute (G90), or
    /// R relative to the series' initial level and the bottom relative to R (G91).
    fn r_and_bottom(
        &self,
        b: &Block,
        at: &Word,
        axis: usize,
        initial: f64,
    ) -> Result<(f64, f64), Diagnostic> {
        let letter = AXIS_LETTERS[axis];
        // Required on the first block of a mode and sticky after, so always present.
        let (Some(bottom), Some(r)) = (self.cycle.bottom, self.cycle.r) else {
            return Err(self.error(at, format!("a canned cycle needs `{letter}` and `R`"), ""));
        };
        let f = self.factor();
        let (r, bottom) = if self.absolute {
            let off = self.offsets.total()[axis];
            (r * f + off, bottom * f + off)
        } else {
            (initial + r * f, initial + r * f + bottom * f)
        };
        if r < bottom {
            let w = b.word('R').unwrap_or(*at);
            return Err(self.error(
                &w,
                format!("the retract plane `R` is below the bottom `{letter}` of the cycle"),
                &format!("R < {letter}"),
            ));
        }
        Ok((r, bottom))
    }
}

fn cycle_name(c: Cycle) -> &'static str {
    match c {
        Cycle::G73 => "G73",
        Cycle::G81 => "G81",
        Cycle::G82 => "G82",
        Cycle::G83 => "G83",
        Cycle::G84 => "G84",
        Cycle::G85 => "G85",
        Cycle::G86 => "G86",
        Cycle::G87 => "G87",
        Cycle::G88 => "G88",
        Cycle::G89 => "G89",
    }
}

pub(crate) fn with_axis(mut p: Vector3<f64>, axis: usize, v: f64) -> Vector3<f64> {
    p[axis] = v;
    p
}
