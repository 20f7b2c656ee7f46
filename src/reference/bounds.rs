//! Admissible ü at a grid point, the largest admissible x = u̇² there (the maximum-velocity
//! curve, MVC), and the root finder both the MVC and the backward pass use.
//!
//! Constraints of order ≤ 1 that give their speed cap in closed form (`Constraint::ud_max`:
//! velocity, feed, travel) become a cap x ≤ x_cap,i per point; the others (acceleration,
//! piezo, any order ≤ 1 constraint without `ud_max`) give the ü interval [lo(x), hi(x)].
//! When each of those has a second-order form (`Constraint::phase_rows`: no piezo), their
//! rows are tabulated once per point and the interval, the MVC and the backward pass's
//! controllable bound are closed forms (`rows`); otherwise the root finder searches them
//! (faster, the same time to rounding; design log in docs/planner.md). The caps and rows are then all the scan reads, so they are tabulated as the grid
//! makes its points ([`Bounds::along`]) and the path samples are not kept.
//!
//! The searches assume the admissible x at a point form an interval [0, x_max]: true for
//! constraints linear in (x, ü) (the set is the projection of a convex polygon containing
//! x = 0). The piezo damping term c·v = c·P'·√x is not linear in x; see the module docs of
//! `reference`.

use super::grid::{Grid, SampleStore};
use super::rows::RowTable;
use crate::constraints::{Constraint, PhaseRow, UNBOUNDED, intersect};
use crate::kinematics::PathSample;
use crate::path::Toolpath;

/// Relative precision of the searches for x_max and the controllable sets. The searches keep
/// the feasible end of their bracket, so imprecision only makes the reference slightly slower,
/// never infeasible.
pub(crate) const X_REL_TOL: f64 = 1e-12;

/// Upper bracket for x where nothing caps the speed: the search stops there.
pub(crate) const X_UNBOUNDED: f64 = 1e300;

/// Iteration cap of the root finder (every [`BISECT_EVERY`]-th step bisects, so 4·45 steps
/// reach 1e-12 relative even if no Illinois step helps).
const MAX_ROOT_STEPS: usize = 240;

/// A bisection every this many steps guarantees the bracket shrinks whatever f looks like.
const BISECT_EVERY: usize = 4;

/// The order ≤ 2 constraints, evaluated together at grid points.
pub(crate) struct Bounds<'a> {
    /// Give ü intervals.
    interval: Vec<&'a dyn Constraint>,
    /// x_cap,i = min over `capped` and the point's samples of u̇_max².
    x_cap: Vec<f64>,
    /// The `interval` constraints' rows at every point, when each has a second-order form
    /// (velocity, feed, acceleration; not a piezo envelope): the searches in closed form.
    rows: Option<RowTable>,
}

impl<'a> Bounds<'a> {
    /// The bounds of a grid whose samples are kept ([`Grid::new`]); what [`Bounds::along`]
    /// makes in one pass.
    #[cfg(test)]
    pub(crate) fn new(constraints: &'a [Box<dyn Constraint>], grid: &Grid) -> Self {
        Self::build(constraints, grid, true)
    }

    /// Without the closed forms (every search by the root finder): what the rows replace.
    #[cfg(test)]
    pub(crate) fn generic(constraints: &'a [Box<dyn Constraint>], grid: &Grid) -> Self {
        Self::build(constraints, grid, false)
    }

    #[cfg(test)]
    fn build(constraints: &'a [Box<dyn Constraint>], grid: &Grid, closed_forms: bool) -> Self {
        let mut t = Tabulator::new(constraints, &grid.samples(0)[0], closed_forms, grid.len());
        for i in 0..grid.len() {
            t.push(grid.samples(i));
        }
        t.finish()
    }

    /// The grid over `section` (step at most `step_u`) and its bounds in one pass: each point's
    /// path samples are tabulated as the grid makes them ([`Grid::walk`]), and kept only where
    /// the root finder needs them (a constraint without a second-order form: the piezo
    /// envelope). With the closed forms the samples were most of the reference's memory and
    /// cost (~160 bytes each, written and read back once: on the Lissajous at 40,000
    /// intervals, fresh pages and copies were a fifth of its time). None for a grid without
    /// points.
    pub(crate) fn along(
        constraints: &'a [Box<dyn Constraint>],
        toolpath: &Toolpath,
        section: (f64, f64),
        step_u: f64,
    ) -> Option<(Grid, Self)> {
        let points = Grid::reserved_points(toolpath, section, step_u);
        let mut tab: Option<Tabulator> = None;
        let mut kept: Option<SampleStore> = None;
        let grid = Grid::walk(toolpath, section, step_u, |s| {
            let t = tab.get_or_insert_with(|| Tabulator::new(constraints, &s[0], true, points));
            t.push(s);
            if t.rows.is_none() {
                kept.get_or_insert_with(|| SampleStore::with_capacity(points))
                    .push(s);
            }
        });
        let bounds = tab?.finish();
        let grid = match kept {
            Some(store) => grid.with_samples(store),
            None => grid,
        };
        Some((grid, bounds))
    }

    /// The largest x ≤ `x_max` at point i from which some admissible ü brakes into
    /// [0, `next`] over the interval of length h without stalling, in closed form when the
    /// constraints have rows (`rows`), else None (the caller searches).
    pub(crate) fn controllable(&self, i: usize, h: f64, next: f64, x_max: f64) -> Option<f64> {
        self.rows
            .as_ref()
            .map(|t| t.controllable(i, h, next, x_max))
    }

    /// The interval of ü admissible at point i with u̇² = x ≤ x_cap,i (empty: lo > hi).
    pub(crate) fn ddu(&self, grid: &Grid, i: usize, x: f64) -> (f64, f64) {
        if let Some(t) = &self.rows {
            return t.ddu(i, x);
        }
        let ud = x.max(0.0).sqrt();
        let mut out = UNBOUNDED;
        for s in grid.samples(i) {
            for c in &self.interval {
                if let Some(b) = c.ddu_bounds(s, ud) {
                    out = intersect(out, b);
                }
            }
        }
        out
    }

    /// hi − lo at point i (≥ 0 iff some ü is admissible), −∞ above the cap.
    pub(crate) fn margin(&self, grid: &Grid, i: usize, x: f64) -> f64 {
        if x > self.x_cap[i] {
            return f64::NEG_INFINITY;
        }
        let (lo, hi) = self.ddu(grid, i, x);
        hi - lo
    }

    /// The MVC at point i: the largest x ≤ x_cap,i with margin ≥ 0.
    pub(crate) fn mvc(&self, grid: &Grid, i: usize, guess: f64) -> f64 {
        let cap = self.x_cap[i];
        if let Some(t) = &self.rows {
            let x = cap.min(t.mvc(i));
            return if x.is_finite() { x } else { X_UNBOUNDED };
        }
        let f = |x: f64| self.margin(grid, i, x);
        if cap.is_finite() {
            if f(cap) >= 0.0 {
                return cap;
            }
            largest_root(f, 0.0, cap)
        } else {
            largest_unbounded(f, guess)
        }
    }
}

/// The caps and rows of [`Bounds`], point by point.
struct Tabulator<'a> {
    capped: Vec<&'a dyn Constraint>,
    interval: Vec<&'a dyn Constraint>,
    x_cap: Vec<f64>,
    /// The `interval` constraints' rows, when each has a second-order form at the probe.
    rows: Option<RowTable>,
    scratch: Vec<PhaseRow>,
}

impl<'a> Tabulator<'a> {
    /// Sorts the order ≤ 2 constraints into caps and ü intervals by what they give at `probe`
    /// (a grid point's sample), with room for `points` points; rows only with `closed_forms`.
    fn new(
        constraints: &'a [Box<dyn Constraint>],
        probe: &PathSample,
        closed_forms: bool,
        points: usize,
    ) -> Self {
        let (capped, interval): (Vec<&dyn Constraint>, Vec<&dyn Constraint>) = constraints
            .iter()
            .map(|c| c.as_ref())
            .filter(|c| c.order() <= 2)
            .partition(|c| c.order() <= 1 && c.ud_max(probe).is_some());
        let mut scratch = Vec::new();
        let rows = (closed_forms && interval.iter().all(|c| c.phase_rows(probe, &mut scratch)))
            .then(|| RowTable::with_capacity(points));
        Tabulator {
            capped,
            interval,
            x_cap: Vec::with_capacity(points),
            rows,
            scratch,
        }
    }

    /// The next point, from its samples: x_cap,i = min over `capped` and the samples of
    /// u̇_max², and of the rows' caps.
    fn push(&mut self, samples: &[PathSample]) {
        let mut cap = f64::INFINITY;
        for s in samples {
            for c in &self.capped {
                let ud = c.ud_max(s).unwrap_or(0.0);
                cap = cap.min(ud * ud);
            }
        }
        if let Some(t) = &mut self.rows {
            self.scratch.clear();
            for s in samples {
                for c in &self.interval {
                    c.phase_rows(s, &mut self.scratch);
                }
            }
            cap = cap.min(t.push_point(&self.scratch));
        }
        self.x_cap.push(cap);
    }

    fn finish(self) -> Bounds<'a> {
        Bounds {
            interval: self.interval,
            x_cap: self.x_cap,
            rows: self.rows,
        }
    }
}

/// The largest x in [lo, hi] with f(x) ≥ 0, assuming {f ≥ 0} ∩ [lo, hi] = [lo, x*] (f may be
/// ±∞ where infeasible). Illinois steps (regula falsi whose retained end has its value halved
/// each time it is retained again, so concave f — where plain regula falsi stalls — converges
/// superlinearly) where f is finite at both ends, and a bisection every [`BISECT_EVERY`] steps
/// or where it is not; returns the feasible end of the final bracket, 0 when f(lo) < 0.
///
/// After each Illinois step a probe half a tolerance beyond it, toward the other end, closes
/// the bracket when the step landed within tolerance of the root: on the (nearly) linear f of
/// straight moves the step is exact and the bracket's other end would otherwise creep in for
/// dozens of steps (history: docs/planner.md, design log).
pub(crate) fn largest_root(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let f_lo = f(lo);
    // NaN counts as infeasible.
    if f_lo.is_nan() || f_lo < 0.0 {
        return 0.0;
    }
    let f_hi = f(hi);
    if f_hi >= 0.0 {
        return hi;
    }
    let mut b = Bracket {
        lo,
        hi,
        f_lo,
        f_hi,
        last_moved: 0,
    };
    for step in 0..MAX_ROOT_STEPS {
        let tol = X_REL_TOL * b.hi.abs().max(f64::MIN_POSITIVE);
        if b.hi - b.lo <= tol {
            break;
        }
        let mid = 0.5 * (b.lo + b.hi);
        let falsi =
            b.f_lo.is_finite() && b.f_hi.is_finite() && step % BISECT_EVERY != BISECT_EVERY - 1;
        let mut x = if falsi {
            b.lo + (b.hi - b.lo) * b.f_lo / (b.f_lo - b.f_hi)
        } else {
            mid
        };
        if !(x > b.lo && x < b.hi) {
            x = mid;
        }
        let feasible = b.update(x, f(x));
        if falsi {
            let y = if feasible {
                x + 0.5 * tol
            } else {
                x - 0.5 * tol
            };
            if y > b.lo && y < b.hi {
                b.update(y, f(y));
            }
        }
    }
    b.lo
}

/// The bracket of [`largest_root`]: f(lo) ≥ 0 > f(hi).
struct Bracket {
    lo: f64,
    hi: f64,
    f_lo: f64,
    f_hi: f64,
    /// Which end the last step moved: +1 lo, −1 hi, 0 none yet.
    last_moved: i8,
}

impl Bracket {
    /// Moves the end that x replaces (Illinois: the retained end's value is halved when it is
    /// retained twice in a row); true when x is feasible.
    fn update(&mut self, x: f64, fx: f64) -> bool {
        if fx >= 0.0 {
            self.lo = x;
            self.f_lo = fx;
            if self.last_moved == 1 {
                self.f_hi *= 0.5;
            }
            self.last_moved = 1;
            true
        } else {
            self.hi = x;
            self.f_hi = fx;
            if self.last_moved == -1 {
                self.f_lo *= 0.5;
            }
            self.last_moved = -1;
            false
        }
    }
}

/// Like [`largest_root`] on [0, ∞): brackets by doubling from `guess` first.
fn largest_unbounded(f: impl Fn(f64) -> f64, guess: f64) -> f64 {
    let f0 = f(0.0);
    if f0.is_nan() || f0 < 0.0 {
        return 0.0;
    }
    let mut lo = 0.0;
    let mut hi = if guess > 0.0 && guess.is_finite() {
        guess
    } else {
        1.0
    };
    while f(hi) >= 0.0 {
        if hi >= X_UNBOUNDED {
            return X_UNBOUNDED;
        }
        lo = hi;
        hi *= 2.0;
    }
    largest_root(f, lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::test_support::VaFixture;
    use approx::assert_relative_eq;

    /// On a line, an S-curve and a joint under per-axis velocity, acceleration and a feed cap,
    /// the rows' closed forms give the root finder's ü intervals, MVC and reference time.
    #[test]
    fn closed_forms_match_the_searches() {
        let fx = VaFixture::new();
        let section = fx.tp.sections()[0];
        let grid = Grid::new(&fx.tp, section, (section.1 - section.0) / 700.0);
        let rows = Bounds::new(fx.constraints(), &grid);
        let searched = Bounds::generic(fx.constraints(), &grid);
        assert!(rows.rows.is_some() && searched.rows.is_none());
        for i in 0..grid.len() {
            let mvc = rows.mvc(&grid, i, 1.0);
            assert_relative_eq!(mvc, searched.mvc(&grid, i, 1.0), max_relative = 1e-10);
            for x in [0.0, 0.3 * mvc, 0.9 * mvc] {
                let (a, b) = (rows.ddu(&grid, i, x), searched.ddu(&grid, i, x));
                assert_relative_eq!(a.0, b.0, max_relative = 1e-12, epsilon = 1e-9);
                assert_relative_eq!(a.1, b.1, max_relative = 1e-12, epsilon = 1e-9);
            }
        }
        let time = |b: &Bounds| {
            let r = super::super::scan::scan(&grid, b);
            super::super::ReferenceProfile::new(grid.u.clone(), r.x, r.mvc).duration_s()
        };
        let (t_rows, t_searched) = (time(&rows), time(&searched));
        assert!(t_rows.is_finite() && t_rows > 0.0);
        assert_relative_eq!(t_rows, t_searched, max_relative = 1e-9);
    }

    /// One pass ([`Bounds::along`]) tabulates what the grid with its samples kept and
    /// [`Bounds::new`] give, on a velocity/acceleration stage (closed forms: no samples kept)
    /// and on the built-in piezo stage (searches: the samples kept); the path has a joint,
    /// whose point carries a one-sided sample of each segment.
    #[test]
    fn one_pass_tabulates_what_the_kept_samples_give() {
        let fx = VaFixture::new();
        let piezo = crate::constraints::for_stage(&crate::stage::Stage::builtin_default());
        let section = fx.tp.sections()[0];
        let step = (section.1 - section.0) / 700.0;
        for (constraints, closed) in [(fx.constraints(), true), (&piezo[..], false)] {
            let grid = Grid::new(&fx.tp, section, step);
            let want = Bounds::new(constraints, &grid);
            let (got_grid, got) = Bounds::along(constraints, &fx.tp, section, step).unwrap();
            assert_eq!(got_grid.u, grid.u);
            assert_eq!(got.x_cap, want.x_cap);
            assert_eq!(got.rows, want.rows);
            assert_eq!(got.rows.is_some(), closed);
            assert_eq!(got_grid.holds_samples(), !closed);
            if !closed {
                for i in 0..grid.len() {
                    assert_eq!(got_grid.samples(i), grid.samples(i), "point {i}");
                }
            }
        }
        // The joint (where the line ends) is the one point with two samples, whose P'' differ
        // (0 on the line); every point has its own u.
        let grid = Grid::new(&fx.tp, section, step);
        let two: Vec<usize> = (0..grid.len())
            .filter(|&i| grid.samples(i).len() == 2)
            .collect();
        assert_eq!(two.len(), 1);
        let joint = grid.samples(two[0]);
        assert_eq!(grid.u[two[0]], fx.tp.segments[1].u_start);
        assert_eq!(joint[0].d[2].norm(), 0.0);
        assert!(joint[1].d[2].norm() > 0.0);
        assert!(grid.u.windows(2).all(|w| w[0] < w[1]));
        assert_eq!((grid.u[0], *grid.u.last().unwrap()), section);
        assert!((0..grid.len()).all(|i| grid.samples(i).iter().all(|s| s.u == grid.u[i])));
    }

    /// Pieces far shorter than the step (a first one, and one between a line and a curve) get
    /// no interval of their own: the grid steps over them (starting at the second piece), and
    /// the point where the line ends carries the curve's one-sided sample, taken at the curve's
    /// start.
    #[test]
    fn the_grid_steps_over_pieces_shorter_than_a_step() {
        use crate::path::ToolpathBuilder;
        use crate::planner::test_support::{meta, v};
        use crate::units::LengthUnit;
        let meta = meta();
        let tiny = 1e-13;
        let mut b = ToolpathBuilder::new(LengthUnit::Um, v(0.0, 0.0));
        b.push_line(v(0.0, 0.0), v(tiny, 0.0), meta);
        b.push_line(v(tiny, 0.0), v(20.0, 0.0), meta);
        b.push_line(v(20.0, 0.0), v(20.0 + tiny, 0.0), meta);
        let p = v(20.0 + tiny, 0.0);
        b.push_bezier([p, v(40.0, 0.0), v(30.0, 30.0), v(60.0, 25.0)], meta);
        let tp = b.finish(1);
        assert_eq!(
            tp.segments.len(),
            4,
            "the tiny pieces are kept by the builder"
        );
        let section = tp.sections()[0];
        let step = (section.1 - section.0) / 700.0;
        let grid = Grid::new(&tp, section, step);
        assert!(grid.u.windows(2).all(|w| w[1] - w[0] > 0.5 * step));
        // The grid starts where the first piece it does not step over starts.
        let start = tp.segments[1].u_start;
        assert!(start > section.0 && start - section.0 < 1e-9 * step);
        assert_eq!((grid.u[0], *grid.u.last().unwrap()), (start, section.1));
        let two: Vec<usize> = (0..grid.len())
            .filter(|&i| grid.samples(i).len() == 2)
            .collect();
        assert_eq!(two.len(), 1);
        let joint = grid.samples(two[0]);
        assert_eq!(grid.u[two[0]], tp.segments[2].u_start);
        assert_eq!(joint[0].d[2].norm(), 0.0);
        let curve_start = tp.sample_jet_in(3, tp.segments[3].u_start, 3);
        assert_eq!(joint[1].d, curve_start.d);
        assert_eq!(grid.samples(0), [tp.sample_jet_in(1, start, 3)]);
    }

    /// (f, lo, hi, root)
    type RootCase<'a> = (&'a dyn Fn(f64) -> f64, f64, f64, f64);

    #[test]
    fn finds_the_largest_root_of_concave_and_step_functions() {
        let cases: [RootCase; 4] = [
            (&|x| 3.0 - x, 0.0, 10.0, 3.0),
            (&|x| (2.0 - x).min(0.5 * (5.0 - x)), 0.0, 10.0, 2.0),
            (
                &|x| if x <= 7.0 { 1.0 } else { f64::NEG_INFINITY },
                0.0,
                10.0,
                7.0,
            ),
            (&|x| 1.0 - x * x, 0.0, 4.0, 1.0),
        ];
        for (f, lo, hi, want) in cases {
            let got = largest_root(f, lo, hi);
            assert!(f(got) >= 0.0);
            assert_relative_eq!(got, want, max_relative = 1e-11);
        }
        assert_eq!(largest_root(|x| -1.0 - x, 0.0, 1.0), 0.0);
        assert_relative_eq!(
            largest_unbounded(|x| 1e6 - x, 1.0),
            1e6,
            max_relative = 1e-11
        );
    }
}
