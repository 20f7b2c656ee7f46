//! [`Trajectory`]: the planned sections in timeline order, evaluated at any time and sampled at
//! the servo period.
//!
//! Sampling: sample k is at t = k·T exactly (T the period). Sample 0 is the start at rest; the
//! last sample has index N = ⌈D/T⌉ (D the duration; D/T within [`LAST_SAMPLE_SNAP_REL`] of an
//! integer n gives N = n) and holds the end point at rest. When D is not a multiple of T the
//! end is therefore reached during the last period and held at sample N. Holds (dwells) are
//! samples at their point at rest for as long as they last; zero-length holds (pauses) produce
//! nothing.

use super::Section;
use super::part::{BuiltTable, Part, build_part};
use super::table::{MoveTable, SolveHint};
use crate::kinematics::UMotion;

/// D/T this close (relatively) to an integer n puts the last sample at n·T rather than one
/// period later: a duration that is a multiple of T up to rounding gives ⌈D/T⌉ + 1 samples
/// of the exact multiple.
pub const LAST_SAMPLE_SNAP_REL: f64 = 1e-9;

/// Why a list of sections is not a trajectory.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// A move's ∫du/u̇ is not finite.
    #[error("section {index}: its time ∫du/u̇ is not finite (u̇ vanishes inside or is not a number)")]
    InfiniteTime {
        /// Index of the section (from 0).
        index: usize,
    },
    /// A hold's duration is negative or not a number.
    #[error("section {index}: hold duration {duration_s} s is negative or not a number")]
    BadHold {
        /// Index of the section (from 0).
        index: usize,
        /// The hold's duration (s).
        duration_s: f64,
    },
    /// A move's parameter range is empty, reversed or not finite.
    #[error("section {index}: parameter range [{u0}, {u1}] is empty, reversed or not finite")]
    BadRange {
        /// Index of the section (from 0).
        index: usize,
        /// Start of the profile's range.
        u0: f64,
        /// End of the profile's range.
        u1: f64,
    },
    /// A sample period that is not positive and finite (s).
    #[error("sample period {0} s is not positive and finite")]
    BadPeriod(f64),
}

/// The planned motion as a function of time.
pub struct Trajectory {
    parts: Vec<Part>,
    /// Start time of each part; `starts[i + 1] = starts[i] + duration of part i`.
    starts: Vec<f64>,
    duration_s: f64,
    u_start: f64,
    u_end: f64,
}

impl Trajectory {
    /// Builds the time tables. Panics on sections [`Trajectory::try_new`] rejects (a planner
    /// bug, never user input).
    pub fn new(sections: Vec<Section>) -> Trajectory {
        match Self::try_new(sections) {
            Ok(t) => t,
            Err(e) => panic!("invalid trajectory sections: {e}"),
        }
    }

    /// Builds the time tables; rejects non-finite times and malformed sections.
    pub fn try_new(sections: Vec<Section>) -> Result<Trajectory, TrajectoryError> {
        use rayon::prelude::*;
        // Tables are built in parallel; errors are reported for the first bad section.
        let built: Vec<Result<(Part, f64), TrajectoryError>> = sections
            .into_par_iter()
            .enumerate()
            .map(|(index, section)| build_part(index, section))
            .collect();
        let mut parts = Vec::with_capacity(built.len());
        let mut starts = Vec::with_capacity(built.len() + 1);
        let mut t = 0.0;
        for b in built {
            let (part, dt) = b?;
            starts.push(t);
            parts.push(part);
            t += dt;
        }
        starts.push(t);
        let u_start = parts.first().map_or(0.0, |p| p.u_range().0);
        let u_end = parts.last().map_or(0.0, |p| p.u_range().1);
        Ok(Trajectory {
            parts,
            starts,
            duration_s: t,
            u_start,
            u_end,
        })
    }

    /// The same trajectory with move i played `factors[i]` times slower (u̇ → u̇/λ, an n-th
    /// time derivative → /λⁿ; holds keep their time), without re-integrating: time scaling
    /// maps each move's t(u) to λ·t(u) exactly. Factors must be positive and finite; a
    /// missing factor is 1.
    pub fn time_scaled(&self, factors: &[f64]) -> Trajectory {
        let mut starts = Vec::with_capacity(self.parts.len() + 1);
        let mut t = 0.0;
        let parts = self
            .parts
            .iter()
            .enumerate()
            .map(|(i, part)| {
                starts.push(t);
                let f = factors.get(i).copied().unwrap_or(1.0);
                let scaled = part.scaled(f);
                t += scaled
                    .move_duration_s()
                    .unwrap_or(self.section_duration_s(i));
                scaled
            })
            .collect();
        starts.push(t);
        Trajectory {
            parts,
            starts,
            duration_s: t,
            u_start: self.u_start,
            u_end: self.u_end,
        }
    }

    /// Total time from the start at rest to the end at rest (seconds).
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Path parameter at the start and at the end.
    pub fn u_range(&self) -> (f64, f64) {
        (self.u_start, self.u_end)
    }

    /// Number of samples at `period_s`: ⌈D/T⌉ + 1 (see the module docs).
    pub fn sample_count(&self, period_s: f64) -> u64 {
        last_index(self.duration_s, period_s) + 1
    }

    /// u and its time derivatives at time t; before 0 the start at rest, from D on the end at
    /// rest, inside a hold its point at rest.
    pub fn at_time(&self, t: f64) -> (f64, UMotion) {
        if self.parts.is_empty() || t >= self.duration_s {
            return (self.u_end, UMotion::at_rest());
        }
        let t = t.max(0.0);
        let index = self.part_at(t);
        self.eval_part(index, t, None, &mut None).0
    }

    /// Samples (t, u, motion) at t = k·period_s, k = 0 ..= ⌈D/T⌉, streaming (O(1) memory,
    /// O(1) amortised time per sample). Panics on a period that is not positive and finite.
    pub fn samples(&self, period_s: f64) -> Samples<'_> {
        assert!(
            period_s > 0.0 && period_s.is_finite(),
            "{}",
            TrajectoryError::BadPeriod(period_s)
        );
        Samples {
            trajectory: self,
            period_s,
            k: 0,
            last: last_index(self.duration_s, period_s),
            part: 0,
            hint: None,
            built: None,
        }
    }

    /// Samples k = k0, k0 + 1, … (t = k·period_s) to the end, streaming like [`Self::samples`]
    /// but starting inside the timeline. Every k that is a multiple of [`SAMPLE_RUN`] starts
    /// its Newton solve without a hint, so a sample's value does not depend on where the
    /// iteration began when it began at such a k.
    pub fn samples_from(&self, period_s: f64, k0: u64) -> Samples<'_> {
        let mut samples = self.samples(period_s);
        samples.k = k0;
        if !self.parts.is_empty() {
            samples.part = self.part_at((k0 as f64 * period_s).clamp(0.0, self.duration_s));
        }
        samples
    }

    /// `f(t, u, motion)` for the samples `range` (t = k·period_s), in order, computed in
    /// parallel on runs of [`SAMPLE_RUN`] samples that start at multiples of it: the values do
    /// not depend on the range or on the number of threads, so the servo check and the emitter
    /// see the same samples.
    pub fn sample_batch<T: Send>(
        &self,
        period_s: f64,
        range: std::ops::Range<u64>,
        f: impl Fn(f64, f64, &UMotion) -> T + Sync,
    ) -> Vec<T> {
        use rayon::prelude::*;
        let first_run = range.start / SAMPLE_RUN;
        let runs: Vec<u64> = (first_run..range.end.div_ceil(SAMPLE_RUN)).collect();
        let per_run: Vec<Vec<T>> = runs
            .par_iter()
            .map(|&run| {
                let (a, b) = (run * SAMPLE_RUN, ((run + 1) * SAMPLE_RUN).min(range.end));
                self.samples_from(period_s, a)
                    .enumerate()
                    .take((b - a) as usize)
                    .filter(|(i, _)| a + *i as u64 >= range.start)
                    .map(|(_, (t, u, m))| f(t, u, &m))
                    .collect()
            })
            .collect();
        per_run.into_iter().flatten().collect()
    }

    /// Index of the section (move or hold, in the order given) playing at time t (clamped).
    pub fn section_at(&self, t: f64) -> usize {
        if self.parts.is_empty() {
            return 0;
        }
        self.part_at(t.clamp(0.0, self.duration_s))
    }

    /// Duration of section `index` (seconds).
    pub fn section_duration_s(&self, index: usize) -> f64 {
        self.starts[index + 1] - self.starts[index]
    }

    fn part_at(&self, t: f64) -> usize {
        let i = self.starts[1..].partition_point(|&s| s <= t);
        i.min(self.parts.len() - 1)
    }

    /// u and its motion at t inside part `index`; a compact part's table is built into
    /// `built` (kept there for the next call on the same part).
    fn eval_part(
        &self,
        index: usize,
        t: f64,
        hint: Option<SolveHint>,
        built: &mut BuiltTable,
    ) -> ((f64, UMotion), Option<SolveHint>) {
        let Some(table) = self.parts[index].table(index, built) else {
            return ((self.parts[index].u_range().0, UMotion::at_rest()), None);
        };
        let local = (t - self.starts[index]).clamp(0.0, table.duration_s);
        let piece = match hint {
            Some(h) => advance_piece(table, h.piece, local),
            None => table.locate(local),
        };
        let (u, h) = table.solve(piece, local, hint);
        ((u, table.motion(u)), Some(h))
    }
}

/// Moves a piece cursor forward to the piece holding local time t (samples only go forward).
fn advance_piece(table: &MoveTable, mut piece: usize, t: f64) -> usize {
    while piece + 1 < table.pieces.len() && table.pieces[piece].t_b <= t {
        piece += 1;
    }
    piece
}

/// Samples per independently started run of [`Trajectory::sample_batch`] (a run's first
/// Newton solve starts without a hint; longer runs amortise that).
pub const SAMPLE_RUN: u64 = 4096;

/// Samples the servo check and the emitter compute per call of [`Trajectory::sample_batch`]
/// (eight runs: a few MB, memory O(1) in the number of samples).
pub const SAMPLE_BATCH: u64 = 8 * SAMPLE_RUN;

fn last_index(duration_s: f64, period_s: f64) -> u64 {
    let r = duration_s / period_s;
    let n = r.round();
    if (r - n).abs() <= LAST_SAMPLE_SNAP_REL * n.max(1.0) {
        n as u64
    } else {
        r.ceil() as u64
    }
}

/// Streaming sampler, see [`Trajectory::samples`].
pub struct Samples<'a> {
    trajectory: &'a Trajectory,
    period_s: f64,
    k: u64,
    last: u64,
    part: usize,
    hint: Option<SolveHint>,
    built: BuiltTable,
}

impl Samples<'_> {
    /// Samples still to come.
    pub fn remaining(&self) -> u64 {
        (self.last + 1).saturating_sub(self.k)
    }
}

impl Iterator for Samples<'_> {
    type Item = (f64, f64, UMotion);

    fn next(&mut self) -> Option<Self::Item> {
        if self.k > self.last {
            return None;
        }
        let traj = self.trajectory;
        let t = self.k as f64 * self.period_s;
        let is_last = self.k == self.last;
        self.k += 1;
        if is_last || traj.parts.is_empty() || t >= traj.duration_s {
            return Some((t, traj.u_end, UMotion::at_rest()));
        }
        let before = self.part;
        while self.part + 1 < traj.parts.len() && traj.starts[self.part + 1] <= t {
            self.part += 1;
        }
        // A new run starts without a hint, as in `sample_batch`: both give the same samples.
        if self.part != before || (self.k - 1).is_multiple_of(SAMPLE_RUN) {
            self.hint = None;
        }
        let ((u, motion), hint) = traj.eval_part(self.part, t, self.hint, &mut self.built);
        self.hint = hint;
        Some((t, u, motion))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = usize::try_from(self.remaining()).unwrap_or(usize::MAX);
        (n, Some(n))
    }
}
