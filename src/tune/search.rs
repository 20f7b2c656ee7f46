//! The search: a parallel grid over log τ for each family, trisection of the bracket around
//! the first τ that meets the budget, then a refinement that raises one order at a time.
//!
//! Every evaluation is kept; the choice is the fastest feasible evaluation of all, so a
//! non-monotone point (a faster plan that happens to meet the budget) is used, not assumed
//! away, and is listed among the [`Break`]s.

use super::evaluate::{Candidate, Evaluation, Family, evaluate_all};
use super::limits::Limits;
use super::{Program, TauRange, TuneError, TuneOptions};
use crate::stage::Stage;
use serde::Serialize;

/// Grid points over [τ_min, τ_max] per family (geometric).
pub const GRID_POINTS: usize = 7;
/// Trisection rounds per family (two evaluations each).
pub const BISECT_ROUNDS: usize = 4;
/// A bracket narrower than this ratio τ_hi/τ_lo is not split further.
const BISECT_RATIO_TOL: f64 = 1.02;
/// Factors one order of the best time-constant candidate is raised by in the refinement.
pub const RAISE_FACTORS: [f64; 2] = [2.0, 8.0];
/// Relative change below which neighbouring evaluations count as equal in the monotonicity
/// check (the simulation is deterministic: this only absorbs rounding).
const MONOTONE_REL_TOL: f64 = 1e-6;
/// The most evaluations a search makes.
pub const MAX_EVALUATIONS: usize =
    1 + 2 * GRID_POINTS + 2 * 2 * BISECT_ROUNDS + 3 * RAISE_FACTORS.len();

/// Neighbours along τ (sorted) that break the expected monotone structure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Break {
    /// The family.
    pub family: Family,
    /// The smaller time constant (higher limits) (s).
    pub tau_lo_s: f64,
    /// The larger one (s).
    pub tau_hi_s: f64,
    /// `"contour_peak"` (rose with lower limits) or `"duration_s"` (fell with lower limits).
    pub quantity: &'static str,
    /// The value at `tau_lo_s`.
    pub at_lo: f64,
    /// The value at `tau_hi_s`.
    pub at_hi: f64,
}

/// The evaluations made so far.
pub(super) struct Search<'a> {
    pub(super) programs: &'a [Program],
    pub(super) stage: &'a Stage,
    pub(super) options: &'a TuneOptions,
    pub(super) progress: &'a (dyn Fn() + Sync),
    pub(super) evaluations: Vec<Evaluation>,
}

impl Search<'_> {
    /// Runs `candidates` in parallel and keeps them all (failures as infeasible
    /// evaluations); `fatal` makes a failure end the search instead.
    pub(super) fn run(&mut self, candidates: &[Candidate], fatal: bool) -> Result<(), TuneError> {
        let results = evaluate_all(
            candidates,
            self.programs,
            self.stage,
            self.options,
            self.progress,
        );
        for (c, r) in candidates.iter().zip(results) {
            match r {
                Ok(e) => self.evaluations.push(e),
                Err(e) if fatal => return Err(e),
                Err(e) => self.evaluations.push(Evaluation::failed(c, &e)),
            }
        }
        Ok(())
    }

    /// The grid and trisection of both time-constant families.
    pub(super) fn time_constants(&mut self, range: &TauRange) -> Result<(), TuneError> {
        let families = [(Family::TimeConstant, 5), (Family::JerkOnly, 3)];
        let mut grid = Vec::new();
        for &(family, orders) in &families {
            for tau in range.grid(GRID_POINTS) {
                grid.push(self.candidate(family, orders, tau));
            }
        }
        self.run(&grid, false)?;
        for _ in 0..BISECT_ROUNDS {
            let mut next = Vec::new();
            for &(family, orders) in &families {
                let Some((lo, hi)) = self.bracket(family) else {
                    continue;
                };
                if hi / lo <= BISECT_RATIO_TOL {
                    continue;
                }
                let step = (hi / lo).cbrt();
                for tau in [lo * step, lo * step * step] {
                    next.push(self.candidate(family, orders, tau));
                }
            }
            if next.is_empty() {
                break;
            }
            self.run(&next, false)?;
        }
        Ok(())
    }

    /// Raises each order of the fastest feasible time-constant candidate by each factor.
    pub(super) fn refine(&mut self) -> Result<(), TuneError> {
        let Some(best) = self.fastest(|e| e.family == Family::TimeConstant) else {
            return Ok(());
        };
        let base = self.evaluations[best].clone();
        let candidates: Vec<Candidate> = (3..=5)
            .flat_map(|order| RAISE_FACTORS.map(|f| (order, f)))
            .map(|(order, factor)| Candidate {
                family: Family::Refined,
                tau_s: base.tau_s,
                raised: Some((order, factor)),
                limits: base.limits.raised(order, factor),
            })
            .collect();
        self.run(&candidates, false)
    }

    fn candidate(&self, family: Family, orders: usize, tau_s: f64) -> Candidate {
        Candidate {
            family,
            tau_s: Some(tau_s),
            raised: None,
            limits: Limits::time_constant(self.stage, tau_s, orders),
        }
    }

    /// (largest infeasible τ below the smallest feasible one, that feasible τ); `None` when
    /// no τ of the family is feasible or the smallest one is.
    fn bracket(&self, family: Family) -> Option<(f64, f64)> {
        let along = self.along(family);
        let first = along.iter().position(|e| e.feasible)?;
        let hi = along[first].tau_s?;
        let lo = along[..first].last()?.tau_s?;
        Some((lo, hi))
    }

    /// The family's evaluations sorted by τ.
    fn along(&self, family: Family) -> Vec<&Evaluation> {
        let mut out: Vec<&Evaluation> = self
            .evaluations
            .iter()
            .filter(|e| e.family == family && e.tau_s.is_some())
            .collect();
        out.sort_by(|a, b| {
            a.tau_s
                .partial_cmp(&b.tau_s)
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        out
    }

    /// Index of the feasible evaluation with the shortest total time among those `keep`
    /// selects (ties: the smaller contour error).
    pub(super) fn fastest(&self, keep: impl Fn(&Evaluation) -> bool) -> Option<usize> {
        self.evaluations
            .iter()
            .enumerate()
            .filter(|(_, e)| e.feasible && keep(e))
            .min_by(|(_, a), (_, b)| {
                (a.duration_s, a.contour_peak)
                    .partial_cmp(&(b.duration_s, b.contour_peak))
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
            .map(|(i, _)| i)
    }

    /// Neighbours along τ where lower limits gave a larger contour error or a shorter plan.
    pub(super) fn breaks(&self) -> Vec<Break> {
        let mut out = Vec::new();
        for family in [Family::TimeConstant, Family::JerkOnly] {
            let along = self.along(family);
            for pair in along.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                let (Some(tau_lo_s), Some(tau_hi_s)) = (a.tau_s, b.tau_s) else {
                    continue;
                };
                let checks = [
                    ("contour_peak", a.contour_peak, b.contour_peak, true),
                    ("duration_s", a.duration_s, b.duration_s, false),
                ];
                for (quantity, at_lo, at_hi, should_fall) in checks {
                    let (from, to) = if should_fall {
                        (at_hi, at_lo)
                    } else {
                        (at_lo, at_hi)
                    };
                    if from > to * (1.0 + MONOTONE_REL_TOL) {
                        out.push(Break {
                            family,
                            tau_lo_s,
                            tau_hi_s,
                            quantity,
                            at_lo,
                            at_hi,
                        });
                    }
                }
            }
        }
        out
    }
}
