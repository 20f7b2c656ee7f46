//! The order in which a scan visits its knots, and running distant parts of it in parallel.
//!
//! A search at control i (single knot, or a window over i ± h) reads the controls within
//! h + 5 of i (the samples of spans i − h − 5 … i + h) and writes i − h … i + h. So searches
//! more than 2h + 10 controls apart are independent. A sweep over a long section (at least
//! `PARALLEL_MIN_CONTROLS`) is cut into chunks of at least `CHUNK_CONTROLS` consecutive
//! controls; the even-numbered chunks run in parallel, each sequentially in the scan's
//! direction on its own copy of the controls, then the odd-numbered ones. Each chunk logs its
//! outcomes, which are applied to the state in chunk order, so the result does not depend on
//! the number of threads. A short section is one chunk: the paper's sequential sweep.

use crate::planner::search::slope_cache::{SlopeCache, fresh_slopes};
use crate::planner::search::state::State;
use crate::planner::spline::basis::DEGREE;
use crate::planner::spline::rest_power::RestPower;
use rayon::prelude::*;

/// Search kind of the single-knot search (window widths are kinds 1, 2, …).
pub(crate) const SINGLE: usize = 0;
/// Window half-widths (in knots) of the window moves, narrow to wide; search kinds 1, 2.
pub(crate) const WINDOW_HALF_WIDTHS: [usize; 2] = [2, 6];
/// Controls per chunk at least: more than twice the reach of the widest window plus the
/// B-spline's support (2·6 + 10), with room.
pub(crate) const CHUNK_CONTROLS: usize = 64;
/// Sections with fewer controls are swept sequentially.
pub(crate) const PARALLEL_MIN_CONTROLS: usize = 4 * CHUNK_CONTROLS;
/// A sweep is cut into at most about this many chunks (each copies the controls).
const MAX_CHUNKS: usize = 32;
/// Controls a search reads on either side of its centre at most: the widest window's
/// half-width and the B-spline's support (a search outside the slope table evaluates afresh).
const SEARCH_REACH: usize = WINDOW_HALF_WIDTHS[WINDOW_HALF_WIDTHS.len() - 1] + DEGREE;

/// What one search did, applied to the state in search order.
enum Outcome {
    Raised {
        kind: usize,
        centre: usize,
        lo: usize,
        values: Vec<f64>,
        /// The raise found (relative), remembered for the next search's first step.
        found: f64,
        culprit: usize,
    },
    Stuck {
        kind: usize,
        centre: usize,
        culprit: usize,
    },
}

/// A sequential run of searches on a private copy of the controls.
pub(crate) struct Sweep<'s, 'a> {
    st: &'s State<'a>,
    /// The controls as this run sees them.
    pub(crate) c: Vec<f64>,
    /// Controls this run has changed (their searches' memo no longer holds).
    touched: Vec<bool>,
    log: Vec<Outcome>,
    trials: usize,
    /// The sample that failed the last trial of the current search (checked first; starts
    /// from the one that failed this search last time, [`State::culprit`]).
    culprit: usize,
    /// A window trial's values swapped in and out (no allocation per trial).
    scratch: Vec<f64>,
    /// (g, g') at the samples this run's searches read, where raises are in closed form.
    slopes: Option<SlopeCache>,
}

impl<'s, 'a> Sweep<'s, 'a> {
    /// A run of the searches at `centres` (their slope table covers what they read).
    fn new(st: &'s State<'a>, centres: &[usize]) -> Self {
        let first = centres.iter().min();
        let last = centres.iter().max();
        let slopes = match (first, last) {
            (Some(&first), Some(&last)) if st.set.has_phase_rows() => {
                let spans = st.kv.spans();
                let lo = first.saturating_sub(SEARCH_REACH).min(spans - 1);
                let hi = (last + SEARCH_REACH).min(spans - 1);
                Some(SlopeCache::new(&st.set, (lo, hi)))
            }
            _ => None,
        };
        Sweep {
            st,
            c: st.c.clone(),
            touched: vec![false; st.c.len()],
            log: Vec::new(),
            trials: 0,
            culprit: usize::MAX,
            scratch: Vec::new(),
            slopes,
        }
    }

    /// u̇ = g^(1/m).
    pub(crate) fn speed_of(&self, g: f64) -> f64 {
        self.st.chk.speed_of(g)
    }

    /// g = u̇^m.
    pub(crate) fn g_of(&self, speed: f64) -> f64 {
        self.st.chk.g_of(speed)
    }

    /// How g = u̇^m is evaluated (a copy, for closures that also borrow the sweep).
    pub(crate) fn g_power(&self) -> RestPower {
        self.st.chk.g_power()
    }

    /// The relative raise search `kind` found at `centre` last time (NaN: none yet).
    pub(crate) fn last(&self, kind: usize, centre: usize) -> f64 {
        self.st.last_found(kind, centre)
    }

    /// Would search `kind` at `centre` (moving lo..=hi) fail again? (See `State::known_stuck`;
    /// also false once this run changed a control it reads.)
    pub(crate) fn known_stuck(&self, kind: usize, centre: usize, (lo, hi): (usize, usize)) -> bool {
        let reach = crate::planner::spline::basis::DEGREE;
        let a = lo.saturating_sub(reach);
        let b = (hi + reach).min(self.c.len() - 1);
        self.st.known_stuck(kind, centre, (lo, hi)) && !self.touched[a..=b].iter().any(|&t| t)
    }

    /// Starts search `kind` at `centre`: its trials check first the sample that failed its
    /// last trial in an earlier scan.
    pub(crate) fn begin(&mut self, kind: usize, centre: usize) {
        self.culprit = self.st.culprit(kind, centre);
    }

    /// Is control i at value x feasible (one trial)?
    pub(crate) fn feasible_single(&mut self, i: usize, x: f64) -> bool {
        self.trials += 1;
        let old = std::mem::replace(&mut self.c[i], x);
        let ok = self.st.within_c(
            &self.c,
            (i, i),
            self.st.chk.search_feasible(),
            &mut self.culprit,
        );
        self.c[i] = old;
        ok
    }

    /// Whether [`Self::exact_step`] answers (the limits have the closed form).
    pub(crate) fn exact_available(&self) -> bool {
        self.st.set.has_phase_rows()
    }

    /// The largest step along `dir` (on controls first…) a trial accepts, in closed form
    /// where the limits allow (counted as one trial; None elsewhere: search it).
    pub(crate) fn exact_step(&mut self, first: usize, dir: &[f64]) -> Option<f64> {
        if dir.is_empty() {
            return None;
        }
        let st = self.st;
        let spans = st.spans_of(first, first + dir.len() - 1);
        let fresh;
        let slopes = match self.slopes.as_mut() {
            Some(table) if table.covers(spans) => table.slopes(&st.set, &self.c, spans),
            Some(_) => {
                fresh = fresh_slopes(&st.set, &self.c, spans);
                &fresh
            }
            None => return None,
        };
        let t = st.largest_step_with(slopes, (first, dir), spans)?;
        self.trials += 1;
        Some(t)
    }

    /// Are controls lo.. at `values` feasible (one trial)?
    pub(crate) fn feasible_values(&mut self, lo: usize, values: &[f64]) -> bool {
        self.trials += 1;
        let hi = lo + values.len() - 1;
        self.scratch.clear();
        self.scratch.extend_from_slice(values);
        self.c[lo..=hi].swap_with_slice(&mut self.scratch);
        let ok = self.st.within_c(
            &self.c,
            (lo, hi),
            self.st.chk.search_feasible(),
            &mut self.culprit,
        );
        self.c[lo..=hi].swap_with_slice(&mut self.scratch);
        ok
    }

    /// Records a move: controls lo.. become `values`.
    pub(crate) fn raise(
        &mut self,
        kind: usize,
        centre: usize,
        lo: usize,
        values: &[f64],
        found: f64,
    ) {
        if let Some(table) = self.slopes.as_mut() {
            for (k, &v) in values.iter().enumerate() {
                table.moved(&self.st.set, lo + k, v - self.c[lo + k]);
            }
        }
        self.c[lo..lo + values.len()].copy_from_slice(values);
        self.touched[lo..lo + values.len()].fill(true);
        self.log.push(Outcome::Raised {
            kind,
            centre,
            lo,
            values: values.to_vec(),
            found,
            culprit: self.culprit,
        });
    }

    /// Records a search that found no raise.
    pub(crate) fn stuck(&mut self, kind: usize, centre: usize) {
        self.log.push(Outcome::Stuck {
            kind,
            centre,
            culprit: self.culprit,
        });
    }
}

/// Runs `search` at every centre (in the given order; in parallel chunks on a long section)
/// and applies the outcomes. Returns the trials made.
pub(crate) fn sweep(
    st: &mut State,
    centres: &[usize],
    search: impl Fn(&mut Sweep, usize) + Sync,
) -> usize {
    let n = st.controls();
    let runs: Vec<(Vec<Outcome>, usize)> = if n < PARALLEL_MIN_CONTROLS {
        let mut sw = Sweep::new(st, centres);
        for &i in centres {
            search(&mut sw, i);
        }
        vec![(sw.log, sw.trials)]
    } else {
        let chunk = CHUNK_CONTROLS.max(n.div_ceil(MAX_CHUNKS));
        let mut groups: Vec<(usize, Vec<usize>)> = Vec::new();
        for &i in centres {
            let id = i / chunk;
            match groups.last_mut() {
                Some((g, members)) if *g == id => members.push(i),
                _ => groups.push((id, vec![i])),
            }
        }
        let mut trials = 0;
        for parity in [0, 1] {
            let phase: Vec<(Vec<Outcome>, usize)> = groups
                .par_iter()
                .filter(|(id, _)| id % 2 == parity)
                .map(|(_, members)| {
                    let mut sw = Sweep::new(st, members);
                    for &i in members {
                        search(&mut sw, i);
                    }
                    (sw.log, sw.trials)
                })
                .collect();
            for (log, t) in phase {
                trials += t;
                apply(st, log);
            }
        }
        return trials;
    };
    let mut trials = 0;
    for (log, t) in runs {
        trials += t;
        apply(st, log);
    }
    trials
}

/// Applies a run's outcomes in the order they happened (so the memo's clock stays exact).
fn apply(st: &mut State, log: Vec<Outcome>) {
    for o in log {
        match o {
            Outcome::Raised {
                kind,
                centre,
                lo,
                values,
                found,
                culprit,
            } => {
                st.set_last_found(kind, centre, found);
                st.set_culprit(kind, centre, culprit);
                st.assign(lo, &values);
            }
            Outcome::Stuck {
                kind,
                centre,
                culprit,
            } => {
                st.set_last_found(kind, centre, 0.0);
                st.set_culprit(kind, centre, culprit);
                st.mark_stuck(kind, centre);
            }
        }
    }
}
