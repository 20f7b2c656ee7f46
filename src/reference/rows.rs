//! The scan's three searches in closed form where every ü-limiting constraint is a set of
//! second-order rows (`Constraint::phase_rows`: velocity, feed, acceleration).
//!
//! A row |α·x + β·ü| ≤ 1 with β ≠ 0 (x = u̇²) admits ü ∈ [−b − a·x, b − a·x] with a = α/β,
//! b = 1/|β|; a row with β = 0 (or a β so small that a or b overflows) is the cap x ≤ 1/|α|. At a point with rows r:
//!
//! - ü interval: lo(x) = maxᵣ(−bᵣ − aᵣ·x), hi(x) = minᵣ(bᵣ − aᵣ·x);
//! - MVC: lo ≤ hi ⇔ for every pair (r, s): (aₛ − aᵣ)·x ≤ bᵣ + bₛ, so
//!   x_max = min over aₛ > aᵣ of (bᵣ + bₛ)/(aₛ − aᵣ);
//! - controllable (backward pass, interval length h, next set c₊): x + 2h·lo(x) ≤ c₊ ⇔
//!   x·(1 − 2h·aᵣ) ≤ c₊ + 2h·bᵣ for every r, and x + 2h·hi(x) ≥ 0 ⇔ x·(2h·aₛ − 1) ≤ 2h·bₛ for
//!   every s: each row with a positive coefficient caps x.
//!
//! Each is the exact solution of the 1-D problem the root finder of `bounds` solves to 10⁻¹²,
//! in one pass over the rows (the grid's points hold two or three axes' rows, doubled at
//! joints).

use crate::constraints::PhaseRow;

/// Normalised rows (a, b) of every grid point: ü ∈ [−b − a·x, b − a·x].
#[cfg_attr(test, derive(Debug, PartialEq))]
pub(crate) struct RowTable {
    rows: Vec<[f64; 2]>,
    /// Rows of point i are `rows[first[i]..first[i + 1]]`.
    first: Vec<usize>,
    /// Caps x ≤ 1/|α| of the rows with β = 0, per point (∞ without any).
    cap: Vec<f64>,
}

impl RowTable {
    /// An empty table, filled point by point with [`RowTable::push_point`].
    pub(crate) fn with_capacity(points: usize) -> Self {
        RowTable {
            rows: Vec::with_capacity(4 * points),
            first: {
                let mut f = Vec::with_capacity(points + 1);
                f.push(0);
                f
            },
            cap: Vec::with_capacity(points),
        }
    }

    /// Appends the next point's phase rows; returns its cap (see [`RowTable::cap`]).
    pub(crate) fn push_point(&mut self, phase_rows: &[PhaseRow]) -> f64 {
        let mut cap = f64::INFINITY;
        for &[alpha, beta] in phase_rows {
            let (a, b) = (alpha / beta, 1.0 / beta.abs());
            if a.is_finite() && b.is_finite() {
                self.rows.push([a, b]);
            } else if alpha != 0.0 {
                // β = 0, or so small that the row overflows: the cap |α|·x ≤ 1 alone (stricter
                // than the row, which a vast ü could meet).
                cap = cap.min(1.0 / alpha.abs());
            }
        }
        self.first.push(self.rows.len());
        self.cap.push(cap);
        cap
    }

    fn at(&self, i: usize) -> &[[f64; 2]] {
        &self.rows[self.first[i]..self.first[i + 1]]
    }

    /// The cap x ≤ 1/|α| of point i's β = 0 rows.
    #[cfg(test)]
    pub(crate) fn cap(&self, i: usize) -> f64 {
        self.cap[i]
    }

    /// [lo(x), hi(x)] at point i (unbounded without rows).
    pub(crate) fn ddu(&self, i: usize, x: f64) -> (f64, f64) {
        self.at(i)
            .iter()
            .fold((f64::NEG_INFINITY, f64::INFINITY), |(lo, hi), &[a, b]| {
                (lo.max(-b - a * x), hi.min(b - a * x))
            })
    }

    /// The largest x with lo(x) ≤ hi(x) at point i (∞ when no pair of rows bounds it).
    pub(crate) fn mvc(&self, i: usize) -> f64 {
        let rows = self.at(i);
        let mut best = f64::INFINITY;
        for &[ar, br] in rows {
            for &[as_, bs] in rows {
                if as_ > ar {
                    best = best.min((br + bs) / (as_ - ar));
                }
            }
        }
        best
    }

    /// The largest x ≤ `x_max` at point i from which an admissible ü over an interval of
    /// length h reaches [0, `next`] (0 when none).
    pub(crate) fn controllable(&self, i: usize, h: f64, next: f64, x_max: f64) -> f64 {
        let mut best = x_max;
        for &[a, b] in self.at(i) {
            let braking = 1.0 - 2.0 * h * a;
            if braking > 0.0 {
                best = best.min((next + 2.0 * h * b) / braking);
            }
            let stalling = 2.0 * h * a - 1.0;
            if stalling > 0.0 {
                best = best.min(2.0 * h * b / stalling);
            }
        }
        best.max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Two axes of a curve: rows from |P''ₖ·x + P'ₖ·ü| ≤ Aₖ and a velocity cap. The closed forms
    /// agree with brute force over x: the interval, the MVC (where it closes) and the
    /// controllable bound (the largest x whose best braking reaches `next` and whose best
    /// acceleration does not stall).
    #[test]
    fn closed_forms_agree_with_a_brute_force_scan() {
        let rows: Vec<PhaseRow> = vec![
            [0.3 / 2.0, 0.8 / 2.0],
            [-0.5 / 3.0, 0.6 / 3.0],
            [0.04, 0.0],
            [0.0, 0.0],
        ];
        let mut t = RowTable::with_capacity(1);
        t.push_point(&rows);
        assert_relative_eq!(t.cap(0), 25.0);
        let ok = |x: f64, ddu: f64| {
            rows.iter()
                .all(|[a, b]| (a * x + b * ddu).abs() <= 1.0 + 1e-12)
        };
        let (lo, hi) = t.ddu(0, 4.0);
        assert!(ok(4.0, lo) && ok(4.0, hi) && !ok(4.0, lo - 1e-6) && !ok(4.0, hi + 1e-6));
        let mvc = t.mvc(0);
        let (lo, hi) = t.ddu(0, mvc);
        assert_relative_eq!(lo, hi, epsilon = 1e-9);
        let (lo, hi) = t.ddu(0, mvc * (1.0 + 1e-9));
        assert!(lo > hi);
        for (h, next) in [(0.5, 1.0), (2.0, 0.0), (0.05, 30.0), (10.0, 3.0)] {
            let got = t.controllable(0, h, next, mvc);
            let reaches = |x: f64| {
                let (lo, hi) = t.ddu(0, x);
                lo <= hi && x + 2.0 * h * lo <= next + 1e-9 && x + 2.0 * h * hi >= -1e-9
            };
            assert!(reaches(got), "h {h} next {next}: {got}");
            if got < mvc {
                assert!(
                    !reaches(got * (1.0 + 1e-6) + 1e-12),
                    "h {h} next {next}: {got}"
                );
            }
        }
    }

    /// A β that overflows a = α/β is the cap of its α alone, never a row that limits nothing.
    #[test]
    fn an_overflowing_row_becomes_a_cap() {
        let mut t = RowTable::with_capacity(1);
        t.push_point(&[[2.0, 1e-320], [4.0, 0.0]]);
        assert_eq!(t.cap(0), 0.25);
        assert_eq!(t.ddu(0, 0.1), (f64::NEG_INFINITY, f64::INFINITY));
        let mut t = RowTable::with_capacity(1);
        t.push_point(&[[8.0, 1e-320]]);
        assert_eq!(t.cap(0), 0.125);
    }

    /// Without rows nothing bounds ü or x.
    #[test]
    fn a_point_without_rows_is_unbounded() {
        let mut t = RowTable::with_capacity(1);
        t.push_point(&[]);
        assert_eq!(t.ddu(0, 1.0), (f64::NEG_INFINITY, f64::INFINITY));
        assert_eq!(t.mvc(0), f64::INFINITY);
        assert_eq!(t.cap(0), f64::INFINITY);
        assert_eq!(t.controllable(0, 1.0, 2.0, 7.0), 7.0);
    }
}
