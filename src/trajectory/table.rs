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
//! ends. Pieces are halved (`super::refine`) until the rule on a piece agrees with the rule on
//! its halves and with an end-point (Lobatto) rule to [`super::refine::PIECE_REL_TOL`]; the
//! table therefore grows with the profile's structure (its knots), never with the number of
//! samples. Inversion per sample: Newton on s(τ) = s* with a bisection safeguard, s(τ) always
//! integrated from the piece's anchor, so errors never accumulate from sample to sample.
//!
//! Stored, a piece is its right end (24 bytes); a compact move keeps only the ends' u and
//! rebuilds the times with one rule per piece ([`MoveTable::on_pieces`]).

use super::Profile;
use super::refine::accepted_pieces;
use crate::kinematics::UMotion;
use crate::quadrature::gauss8;
use std::sync::Arc;

/// Distances from a rest end below this many ulps of the coordinates are not resolved; the
/// time integrand is evaluated at that distance instead (see `Piece::rate`).
pub(super) const REST_RESOLUTION_ULPS: f64 = 64.0;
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
    /// The piece [u_a, u_b] before its times are known (for integrating its time).
    pub(super) fn untimed(u_a: f64, u_b: f64, map: PieceMap) -> Piece {
        Piece {
            u_a,
            u_b,
            t_a: 0.0,
            t_b: 0.0,
            map,
        }
    }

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
    pub(super) fn rate(&self, profile: &dyn Profile, tau: f64) -> f64 {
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
        let q = rest_substitution_power(profile.rest_exponent());
        let raw = accepted_pieces(&*profile, q);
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
                let piece = Piece::untimed(u_a, u_b, map);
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
