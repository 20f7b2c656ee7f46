//! The time table of one move: t(u) = ∫du/u̇ tabulated on pieces of [u₀, u₁], inverted per
//! sample.
//!
//! Each piece maps a local τ ∈ [0, 1] onto its u interval and integrates
//! s(τ) = ∫₀^τ (dt/dτ) dτ with 8-point Gauss–Legendre:
//! - interior pieces: u = u_a + h·τ, dt/dτ = h/u̇(u);
//! - the piece at the start rest: u = u₀ + h·τ^q, dt/dτ = q·h·τ^(q−1)/u̇(u);
//! - the piece at the end rest: u = u₁ − h·τ^q (τ = 0 at u₁), time counted back from the end.
//!
//! Near a rest end the profile behaves as u̇ ∝ (u − u₀)^(1/m) (g = u̇^m linear, m the profile's
//! `rest_exponent`), so with q = m/(m − 1) the factor τ^(q−1)/u̇ = τ^(q−1−q/m) = τ⁰: the
//! integrand is smooth in τ and the singular end costs nothing (m = 2: q = 2; m = 3/2: q = 3;
//! m = 4/3: q = 4; m = 5/4: q = 5).
//!
//! The table starts from the profile's own pieces where it has them ([`Profile::breaks`]: a
//! spline's knots, on whose spans u̇ is smooth), else from a uniform grid graded toward the rest
//! ends. Pieces are halved until the rule on a piece agrees with the rule on its halves and with an
//! end-point (Lobatto) rule to
//! [`PIECE_REL_TOL`]; the table therefore grows with the profile's structure (its knots), never
//! with the number of samples. Inversion per sample: Newton on s(τ) = s* with a bisection
//! safeguard, s(τ) always integrated from the piece's anchor, so errors never accumulate from
//! sample to sample.

use super::Profile;
use crate::kinematics::UMotion;
use crate::quadrature::{gauss8, lobatto8};
use std::sync::Arc;

/// A piece is accepted when the 8-point Gauss rule, two half-rules and the 8-point Lobatto rule
/// agree to this relative error.
pub(crate) const PIECE_REL_TOL: f64 = 1e-13;
/// … or to this absolute time (seconds), for pieces whose own time is negligible.
pub(crate) const PIECE_ABS_TOL_S: f64 = 1e-15;
/// A piece whose relative error is below this and fell by less than [`STAGNATION_RATIO`]
/// from its parent's is accepted: its error is rounding, not the rule's.
const ROUNDING_FLOOR_REL: f64 = 1e-9;
/// A piece is accepted when its time error moves the positions after it by at most this many
/// ulps of u (see `refine`).
const ROUNDING_NOISE_ULPS: f64 = 1.0;
/// A move whose resolution ε·|u|/L is within this factor of [`PIECE_REL_TOL`] is
/// noise-limited: pieces whose error is rounding noise are accepted (see `refine`).
const NOISE_LIMITED_MARGIN: f64 = 64.0;
/// Halving cuts a rule's error on a piece with a kink by at least 4×; an error that fell less
/// is not the rule's (see `refine`).
const KINK_RATIO: f64 = 0.25;
/// See [`ROUNDING_FLOOR_REL`].
const STAGNATION_RATIO: f64 = 0.5;
/// Halvings of an initial piece stop here (2⁻⁴⁰ of the piece): kinks in u̇ (the time-optimal
/// reference's switching points) converge only algebraically.
const MAX_DEPTH: u32 = 40;
/// A piece narrower than this many ulps of its coordinates is not halved further: rounding of
/// u then dominates the rule's error, so refining cannot reach [`PIECE_REL_TOL`] (without this
/// floor the pieces near a rest end refine to [`MAX_DEPTH`] on every short section).
const MIN_PIECE_ULPS: f64 = 1024.0;
/// Distances from a rest end below this many ulps of the coordinates are not resolved; the
/// time integrand is evaluated at that distance instead (see `Piece::rate`).
const REST_RESOLUTION_ULPS: f64 = 64.0;
/// Pieces a move starts with, before adaptive halving.
const INITIAL_PIECES: usize = 32;
/// Geometric halvings of the end pieces toward the rest ends (2⁻³⁰ ≈ 1e-9 of a piece).
const REST_GRADING_LEVELS: i32 = 30;
/// Newton stops when its step in τ is this small: with quadratic convergence the remaining
/// error is ≈ κ·step² (κ = |s''/2s'| on the piece, of order 1 in τ), ~1e-14 of the piece: a
/// position error far below what the setpoints' finite differences can see (1e-10 cost a
/// third Newton iteration, 8 more integrand evaluations, on most samples).
const NEWTON_STEP_TOL: f64 = 1e-7;
/// Bound on Newton/bisection iterations (bisection alone halves [0, 1] to rounding in 60).
const MAX_SOLVE_ITERATIONS: usize = 100;

/// How a piece maps τ ∈ [0, 1] onto [u_a, u_b].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PieceMap {
    Linear,
    RestAtStart { q: f64 },
    RestAtEnd { q: f64 },
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct Piece {
    pub(crate) u_a: f64,
    pub(crate) u_b: f64,
    /// Move-local times at u_a and u_b.
    pub(crate) t_a: f64,
    pub(crate) t_b: f64,
    pub(crate) map: PieceMap,
}

impl Piece {
    fn h(&self) -> f64 {
        self.u_b - self.u_a
    }

    pub(crate) fn u_of(&self, tau: f64) -> f64 {
        match self.map {
            PieceMap::Linear => self.u_a + self.h() * tau,
            PieceMap::RestAtStart { q } => self.u_a + self.h() * tau.powf(q),
            PieceMap::RestAtEnd { q } => self.u_b - self.h() * tau.powf(q),
        }
        .clamp(self.u_a, self.u_b)
    }

    /// ds/dτ = |du/dτ| / u̇(u(τ)).
    ///
    /// Near a rest end u = u₁ − h·τ^q rounds to a float whose distance from the end differs
    /// from h·τ^q by up to an ulp of u₁, a large relative error where the distance is tiny, and
    /// the profile sees the rounded u. So the τ used for the Jacobian is recomputed from the
    /// rounded distance: the rate is then exactly the smooth integrand at a τ' within rounding
    /// of τ. Below [`REST_RESOLUTION_ULPS`] ulps from the end the rate is taken at that
    /// distance (the integrand is smooth, so the constant extension costs O(τ_floor²)).
    fn rate(&self, profile: &dyn Profile, tau: f64) -> f64 {
        let h = self.h();
        if h <= 0.0 {
            // A piece of zero width (a move of a few ulps) takes no time.
            return 0.0;
        }
        let (q, tau) = match self.map {
            PieceMap::Linear => return h / profile.speed(self.u_of(tau)),
            PieceMap::RestAtStart { q } | PieceMap::RestAtEnd { q } => {
                (q, tau.max(self.tau_floor(q)))
            }
        };
        let u = self.u_of(tau);
        let dist = match self.map {
            PieceMap::RestAtEnd { .. } => self.u_b - u,
            _ => u - self.u_a,
        };
        let tau_eff = (dist / h).powf(1.0 / q);
        q * h * tau_eff.powf(q - 1.0) / profile.speed(u)
    }

    /// Smallest τ whose distance from the rest end is resolved by floats near the piece.
    fn tau_floor(&self, q: f64) -> f64 {
        let scale = self.u_a.abs().max(self.u_b.abs()).max(self.h());
        let resolution = REST_RESOLUTION_ULPS * f64::EPSILON * scale;
        (resolution / self.h()).min(1.0).powf(1.0 / q)
    }

    /// s(τ): time from the anchor (u_a, or u_b for `RestAtEnd`) to u(τ).
    fn s(&self, profile: &dyn Profile, tau: f64) -> f64 {
        if tau <= 0.0 {
            return 0.0;
        }
        gauss8(&mut |x| self.rate(profile, x), 0.0, tau)
    }

    /// Target s* of a move-local time t inside the piece.
    fn s_target(&self, t: f64) -> f64 {
        let s = match self.map {
            PieceMap::RestAtEnd { .. } => self.t_b - t,
            _ => t - self.t_a,
        };
        s.clamp(0.0, self.t_b - self.t_a)
    }
}

/// How a stored piece maps τ (the exponent q is the table's, one per move).
#[derive(Debug, Clone, Copy, PartialEq)]
enum MapKind {
    Linear,
    RestAtStart,
    RestAtEnd,
}

/// A piece as the table keeps it: its right end and map. Its left end is the previous piece's
/// right end (the move's start, at time 0, for the first): 24 bytes a piece instead of 48,
/// kept for every section of a program until its file is written.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PieceEnd {
    u_b: f64,
    /// Move-local time at u_b.
    pub(crate) t_b: f64,
    kind: MapKind,
}

/// Where the last inversion ended, to start the next one close by.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SolveHint {
    pub(crate) piece: usize,
    pub(crate) tau: f64,
    pub(crate) s: f64,
    pub(crate) rate: f64,
}

/// The tabulated move, played `slowdown` times slower than its profile (u̇ → u̇/λ, every
/// n-th time derivative → /λⁿ, every time → ·λ): a time-scaled copy shares the profile and
/// stretches the table's times, exact because time scaling maps t(u) to λ·t(u).
#[derive(Clone)]
pub(crate) struct MoveTable {
    pub(crate) profile: Arc<dyn Profile>,
    /// λ ≥ 0: 1 plays the profile as planned.
    pub(crate) slowdown: f64,
    /// Pieces with their times already multiplied by `slowdown` (shared by an unscaled copy:
    /// the servo check's rounds play copies of one base trajectory).
    pub(crate) pieces: Arc<[PieceEnd]>,
    /// u₀, the first piece's left end.
    u_start: f64,
    /// The rest substitution's exponent q of the end pieces.
    q: f64,
    pub(crate) duration_s: f64,
}

impl MoveTable {
    /// Tabulates the time of a profile at rest at both ends (precondition: u̇ > 0 inside,
    /// rest_exponent m > 1). A non-finite duration is reported by the caller.
    pub(crate) fn build(profile: Box<dyn Profile>) -> MoveTable {
        let (u0, u1) = profile.u_range();
        let q = rest_substitution_power(profile.rest_exponent());
        let mut raw = Vec::new();
        let breaks = profile.breaks();
        let initial = if breaks.is_empty() {
            initial_pieces(u0, u1, q)
        } else {
            pieces_at_breaks(u0, u1, q, &breaks)
        };
        // The move's own resolution: rounding of u perturbs every time by about ε·|u|/L
        // relative; near the target tolerance, noise must not drive the refinement.
        let resolution_rel = f64::EPSILON * u0.abs().max(u1.abs()) / (u1 - u0);
        let noise_limited = resolution_rel * NOISE_LIMITED_MARGIN > PIECE_REL_TOL;
        for (u_a, u_b, map) in initial {
            let at = (0, f64::INFINITY, noise_limited);
            refine(&*profile, (u_a, u_b, map), at, &mut raw);
        }
        Self::assemble(profile, q, raw)
    }

    /// The table of `profile` on the pieces whose right ends are `ends_u` (as
    /// [`Self::ends_u`] gave them for the same profile): one rule per piece, the refinement
    /// skipped, the same table bit for bit (an accepted piece's time is that same rule).
    pub(crate) fn on_pieces(profile: Box<dyn Profile>, ends_u: &[f64]) -> MoveTable {
        let (u0, _) = profile.u_range();
        let q = rest_substitution_power(profile.rest_exponent());
        let last = ends_u.len().saturating_sub(1);
        let raw = ends_u
            .iter()
            .enumerate()
            .map(|(i, &u_b)| {
                let u_a = if i == 0 { u0 } else { ends_u[i - 1] };
                let map = match i {
                    0 => PieceMap::RestAtStart { q },
                    i if i == last => PieceMap::RestAtEnd { q },
                    _ => PieceMap::Linear,
                };
                let piece = Piece {
                    u_a,
                    u_b,
                    t_a: 0.0,
                    t_b: 0.0,
                    map,
                };
                let dt = gauss8(&mut |tau| piece.rate(&*profile, tau), 0.0, 1.0);
                (u_a, u_b, map, dt)
            })
            .collect();
        Self::assemble(profile, q, raw)
    }

    /// The pieces' right ends, when [`Self::on_pieces`] can rebuild the table from them: the
    /// rest substitution on the first piece and on the last only (`None` otherwise).
    pub(crate) fn ends_u(&self) -> Option<Vec<f64>> {
        let last = self.pieces.len().checked_sub(1)?;
        let by_position = self.pieces.iter().enumerate().all(|(i, p)| {
            p.kind
                == match i {
                    0 => MapKind::RestAtStart,
                    i if i == last => MapKind::RestAtEnd,
                    _ => MapKind::Linear,
                }
        });
        (by_position && last > 0).then(|| self.pieces.iter().map(|p| p.u_b).collect())
    }

    /// The table from accepted pieces (u_a, u_b, map, time) in order.
    fn assemble(
        profile: Box<dyn Profile>,
        q: f64,
        raw: Vec<(f64, f64, PieceMap, f64)>,
    ) -> MoveTable {
        let (u0, _) = profile.u_range();
        let mut t = 0.0;
        let mut u = u0;
        let pieces = raw
            .into_iter()
            .map(|(u_a, u_b, map, dt)| {
                // Pieces tile [u₀, u₁]: each starts where the previous one ends.
                debug_assert_eq!(u_a, u);
                u = u_b;
                t += dt;
                let kind = match map {
                    PieceMap::Linear => MapKind::Linear,
                    PieceMap::RestAtStart { .. } => MapKind::RestAtStart,
                    PieceMap::RestAtEnd { .. } => MapKind::RestAtEnd,
                };
                PieceEnd { u_b, t_b: t, kind }
            })
            .collect();
        MoveTable {
            profile: Arc::from(profile),
            slowdown: 1.0,
            pieces,
            u_start: u0,
            q,
            duration_s: t,
        }
    }

    /// Piece `index` with both its ends (see [`PieceEnd`]).
    pub(crate) fn piece(&self, index: usize) -> Piece {
        let (u_a, t_a) = match index.checked_sub(1) {
            Some(i) => (self.pieces[i].u_b, self.pieces[i].t_b),
            None => (self.u_start, 0.0),
        };
        let end = self.pieces[index];
        let q = self.q;
        let map = match end.kind {
            MapKind::Linear => PieceMap::Linear,
            MapKind::RestAtStart => PieceMap::RestAtStart { q },
            MapKind::RestAtEnd => PieceMap::RestAtEnd { q },
        };
        Piece {
            u_a,
            u_b: end.u_b,
            t_a,
            t_b: end.t_b,
            map,
        }
    }

    /// The same move played `factor` times slower again (no re-integration).
    pub(crate) fn stretched(&self, factor: f64) -> MoveTable {
        let pieces = self
            .pieces
            .iter()
            .map(|p| PieceEnd {
                t_b: p.t_b * factor,
                ..*p
            })
            .collect();
        MoveTable {
            profile: Arc::clone(&self.profile),
            slowdown: self.slowdown * factor,
            pieces,
            u_start: self.u_start,
            q: self.q,
            duration_s: self.duration_s * factor,
        }
    }

    /// `[u̇, ü, …]` at u as played (the profile's, time-scaled).
    pub(crate) fn motion(&self, u: f64) -> UMotion {
        let mut m = self.profile.motion(u);
        if self.slowdown != 1.0 {
            let mut scale = 1.0;
            for d in m.0.iter_mut() {
                scale /= self.slowdown;
                *d *= scale;
            }
        }
        m
    }

    /// Index of the piece holding move-local time t (the last for t ≥ duration).
    pub(crate) fn locate(&self, t: f64) -> usize {
        let i = self.pieces.partition_point(|p| p.t_b <= t);
        i.min(self.pieces.len() - 1)
    }

    /// u at move-local time t ∈ [0, duration], inside piece `index`; `hint` from the previous
    /// sample (same piece) speeds Newton up but never changes the answer beyond rounding.
    pub(crate) fn solve(&self, index: usize, t: f64, hint: Option<SolveHint>) -> (f64, SolveHint) {
        let piece = &self.piece(index);
        let profile = &*self.profile;
        // Newton works in the profile's own time (the pieces' times divided by the slowdown).
        let target = piece.s_target(t) / self.slowdown;
        let total = (piece.t_b - piece.t_a) / self.slowdown;
        if target <= 0.0 || target >= total {
            let tau = if target <= 0.0 { 0.0 } else { 1.0 };
            let hint = SolveHint {
                piece: index,
                tau,
                s: target,
                rate: f64::NAN,
            };
            return (piece.u_of(tau), hint);
        }
        let mut tau = match hint {
            Some(h) if h.piece == index && h.rate.is_finite() && h.rate > 0.0 => {
                h.tau + (target - h.s) / h.rate
            }
            _ if total > 0.0 => target / total,
            _ => 0.0,
        };
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        let mut last = SolveHint {
            piece: index,
            tau: 0.0,
            s: 0.0,
            rate: f64::NAN,
        };
        for _ in 0..MAX_SOLVE_ITERATIONS {
            if !(tau > lo && tau < hi) {
                tau = 0.5 * (lo + hi);
            }
            let s = piece.s(profile, tau);
            let rate = piece.rate(profile, tau);
            last = SolveHint {
                piece: index,
                tau,
                s,
                rate,
            };
            if s < target {
                lo = tau;
            } else {
                hi = tau;
            }
            let step = (target - s) / rate;
            let next = tau + step;
            if step.is_finite() && step.abs() <= NEWTON_STEP_TOL && (0.0..=1.0).contains(&next) {
                tau = next;
                last.s = target;
                break;
            }
            if hi - lo <= f64::EPSILON {
                break;
            }
            tau = if step.is_finite() { next } else { f64::NAN };
        }
        last.tau = tau.clamp(0.0, 1.0);
        (piece.u_of(last.tau), last)
    }
}

/// The starting grid: [`INITIAL_PIECES`] uniform pieces, the two end pieces graded
/// geometrically toward the rest ends ([`REST_GRADING_LEVELS`] halvings) so that a short ramp
/// near a rest end, narrower than the Gauss nodes of a uniform piece, still gets a piece of
/// its own scale; the innermost piece at each end carries the rest substitution.
fn initial_pieces(u0: f64, u1: f64, q: f64) -> Vec<(f64, f64, PieceMap)> {
    let n = INITIAL_PIECES;
    let at = |i: usize| {
        if i == n {
            u1
        } else {
            u0 + (u1 - u0) * i as f64 / n as f64
        }
    };
    let w = at(1) - u0;
    let grade = |k: i32| w * 2f64.powi(-k);
    // No graded piece narrower than the float spacing near the move resolves (a move of a few
    // thousand ulps would otherwise get pieces of zero width).
    let resolution = REST_RESOLUTION_ULPS * f64::EPSILON * u0.abs().max(u1.abs());
    let levels = if w > resolution {
        ((w / resolution).log2().floor() as i32).clamp(0, REST_GRADING_LEVELS)
    } else {
        0
    };
    let mut out = vec![(u0, u0 + grade(levels), PieceMap::RestAtStart { q })];
    for k in (1..=levels).rev() {
        out.push((u0 + grade(k), u0 + grade(k - 1), PieceMap::Linear));
    }
    let last = out.len() - 1;
    out[last].1 = at(1);
    for i in 1..n - 1 {
        out.push((at(i), at(i + 1), PieceMap::Linear));
    }
    let w_end = u1 - at(n - 1);
    let grade_end = |k: i32| w_end * 2f64.powi(-k);
    for k in 0..levels {
        out.push((u1 - grade_end(k), u1 - grade_end(k + 1), PieceMap::Linear));
    }
    if levels > 0 {
        out[n - 1 + levels as usize].0 = at(n - 1);
    }
    out.push((u1 - grade_end(levels), u1, PieceMap::RestAtEnd { q }));
    out
}

/// The starting grid of a profile made of pieces: one table piece per profile piece (u̇ is
/// smooth on each), the first and last with the rest substitution. Breaks outside (u₀, u₁) or
/// not increasing are skipped.
fn pieces_at_breaks(u0: f64, u1: f64, q: f64, breaks: &[f64]) -> Vec<(f64, f64, PieceMap)> {
    let mut points = vec![u0];
    for &b in breaks {
        if b > *points.last().expect("non-empty") && b < u1 {
            points.push(b);
        }
    }
    points.push(u1);
    if points.len() < 3 {
        return initial_pieces(u0, u1, q);
    }
    let last = points.len() - 2;
    (0..=last)
        .map(|i| {
            let map = if i == 0 {
                PieceMap::RestAtStart { q }
            } else if i == last {
                PieceMap::RestAtEnd { q }
            } else {
                PieceMap::Linear
            };
            (points[i], points[i + 1], map)
        })
        .collect()
}

/// q = m/(m − 1) makes the rest-end integrand smooth (see the module docs). m ≤ 1 would mean
/// the profile never reaches rest in finite time; it is clamped so the table stays finite and
/// the caller's duration check reports the problem.
pub(crate) fn rest_substitution_power(m: f64) -> f64 {
    const MAX_Q: f64 = 16.0;
    if m.is_finite() && m > 1.0 {
        (m / (m - 1.0)).min(MAX_Q)
    } else {
        MAX_Q
    }
}

/// Appends accepted pieces (u_a, u_b, map, duration) of [u_a, u_b] in order; `parent_rel` is
/// the relative error of the piece this one was halved from (∞ for an initial piece);
/// `noise_limited`: the move is (see [`NOISE_LIMITED_MARGIN`]).
fn refine(
    profile: &dyn Profile,
    (u_a, u_b, map): (f64, f64, PieceMap),
    (depth, parent_rel, noise_limited): (u32, f64, bool),
    out: &mut Vec<(f64, f64, PieceMap, f64)>,
) {
    let piece = Piece {
        u_a,
        u_b,
        t_a: 0.0,
        t_b: 0.0,
        map,
    };
    let mut f = |tau: f64| piece.rate(profile, tau);
    let whole = gauss8(&mut f, 0.0, 1.0);
    let halves = gauss8(&mut f, 0.0, 0.5) + gauss8(&mut f, 0.5, 1.0);
    // A kink of u̇ close to a piece end hides from every Gauss node (whole and halves then
    // agree on the wrong value); the Lobatto rule's end nodes see it.
    let lobatto = lobatto8(&mut f, 0.0, 1.0);
    let err = (whole - halves).abs().max((lobatto - halves).abs());
    let rel = err / halves.abs();
    // Halving a smooth piece cuts the 8-point rule's error by ~2¹⁶ and a kink's by ≥ 4; an
    // error near the rounding floor that halving no longer reduces is rounding (of u next to
    // a rest end far from the origin), which no refinement removes.
    let stagnant = rel <= ROUNDING_FLOOR_REL && rel >= STAGNATION_RATIO * parent_rel;
    // A piece's time error e moves the positions after it by about v·e = (h/T)·e = h·rel (v its
    // mean speed, h its width, T its time): below an ulp of u when rel ≤ ε·|u|/h. An error
    // there that halving did not cut by the factor a rule's error (≥ 4, a kink's) falls by is
    // rounding noise (on 0.06 µm moves near u = 100 µm: 1e-9…3e-8 on the 4e-8 µm end pieces,
    // where the halving chased it to ~560 pieces per move instead of ~60).
    let scale = u_a.abs().max(u_b.abs());
    let noise_rel = ROUNDING_NOISE_ULPS * f64::EPSILON * scale / (u_b - u_a);
    let noisy = noise_limited && rel <= noise_rel && rel >= KINK_RATIO * parent_rel;
    let accepted =
        err <= PIECE_REL_TOL * halves.abs() || err <= PIECE_ABS_TOL_S || stagnant || noisy;
    let resolution = MIN_PIECE_ULPS * f64::EPSILON * scale;
    if accepted || depth >= MAX_DEPTH || !err.is_finite() || u_b - u_a <= resolution {
        out.push((u_a, u_b, map, whole));
        return;
    }
    let u_m = 0.5 * (u_a + u_b);
    let (left, right) = match map {
        PieceMap::Linear => (PieceMap::Linear, PieceMap::Linear),
        PieceMap::RestAtStart { .. } => (map, PieceMap::Linear),
        PieceMap::RestAtEnd { .. } => (PieceMap::Linear, map),
    };
    refine(
        profile,
        (u_a, u_m, left),
        (depth + 1, rel, noise_limited),
        out,
    );
    refine(
        profile,
        (u_m, u_b, right),
        (depth + 1, rel, noise_limited),
        out,
    );
}
