//! The pieces of a move's time table: a starting grid (the profile's own pieces, or uniform
//! pieces graded toward the rest ends), each piece halved until its 8-point Gauss rule agrees
//! with the rule on its halves and with the 8-point Lobatto rule to [`PIECE_REL_TOL`] (or the
//! remaining error is shown to be rounding).

use super::Profile;
use super::table::{Piece, PieceMap, REST_RESOLUTION_ULPS};
use crate::quadrature::{gauss8, lobatto8};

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
/// Pieces a move starts with, before adaptive halving.
const INITIAL_PIECES: usize = 32;
/// Geometric halvings of the end pieces toward the rest ends (2⁻³⁰ ≈ 1e-9 of a piece).
const REST_GRADING_LEVELS: i32 = 30;
/// The accepted pieces (u_a, u_b, map, time) of `profile` in order, tiling its range; `q` is
/// the rest substitution's exponent.
pub(super) fn accepted_pieces(profile: &dyn Profile, q: f64) -> Vec<(f64, f64, PieceMap, f64)> {
    let (u0, u1) = profile.u_range();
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
        refine(profile, (u_a, u_b, map), at, &mut raw);
    }
    raw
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

/// Appends accepted pieces (u_a, u_b, map, duration) of [u_a, u_b] in order; `parent_rel` is
/// the relative error of the piece this one was halved from (∞ for an initial piece);
/// `noise_limited`: the move is (see [`NOISE_LIMITED_MARGIN`]).
fn refine(
    profile: &dyn Profile,
    (u_a, u_b, map): (f64, f64, PieceMap),
    (depth, parent_rel, noise_limited): (u32, f64, bool),
    out: &mut Vec<(f64, f64, PieceMap, f64)>,
) {
    let piece = Piece::untimed(u_a, u_b, map);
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
