//! Smoothing runs of short G1 moves (G64 Q, LinuxCNC's "naive CAM" tolerance).
//!
//! A run is a maximal chain of consecutive G1 moves in G64 whose joints turn by at most
//! [`RUN_MAX_TURN_RAD`] and carry no rest but a corner (dwells, pauses, exact stops end runs;
//! sharper turns are real corners and are kept, to be blended by P). Its vertices p₀ … pₘ
//! (m ≥ 2 moves) are interpolated by the C4 quintic spline ([`super::quintic`], chord-length
//! knots, clamped to the first and last move's directions), whose pieces replace the moves one
//! for one, each over its knot interval so that the run is C4 in u.
//!
//! The result is measured, not assumed: [`DEVIATION_SAMPLES`] points of every spline piece
//! against the move it replaces and its neighbours, and as many points of every move against
//! its piece (both ways: a Hausdorff distance). In a run whose deviation exceeds Q every piece
//! over it stays a line and the stretches between are tried again; moves that cannot be
//! smoothed stay lines.

use super::curve::{Curve, Shape};
use super::nearest::Nearest;
use super::quintic::QuinticSpline;
use super::spline::{EndCondition, Parametrisation};
use super::toolpath::{BlendMode, MotionKind, Segment};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Joints turning more than this (30°) are real corners: they end a run.
pub(crate) const RUN_MAX_TURN_RAD: f64 = std::f64::consts::PI / 6.0;
/// Points per piece at which the deviation is measured (each way).
pub(crate) const DEVIATION_SAMPLES: usize = 24;
/// Accepted share of the tolerance (headroom for the distance between samples).
pub(crate) const ACCEPT_SHARE: f64 = 0.99;
/// Fewest moves worth smoothing.
const MIN_RUN_MOVES: usize = 2;

/// A smoothed run: moves `first..first + pieces.len()` become `pieces`.
#[derive(Debug, Clone)]
pub(crate) struct SmoothRun {
    /// Index of the first replaced move.
    pub first: usize,
    /// The smooth pieces that replace the run.
    pub pieces: Vec<Curve>,
    /// Measured Hausdorff distance between the pieces and the moves (stage units).
    pub deviation: f64,
}

/// The Q tolerance of a segment (Q, else P as in LinuxCNC, else the default), if it may join
/// a run.
pub(crate) fn q_tolerance(seg: &Segment, default: f64) -> Option<f64> {
    match (seg.meta.kind, seg.meta.blend) {
        (
            MotionKind::Linear,
            BlendMode::Blend {
                p_tolerance,
                q_tolerance,
            },
        ) => {
            // LinuxCNC: Q defaults to P.
            let q = q_tolerance.or(p_tolerance).unwrap_or(default);
            (q > 0.0).then_some(q)
        }
        _ => None,
    }
}

/// Candidate runs: index ranges of consecutive smoothable moves. `joint_ok(k)` tells whether
/// the joint before segment k may lie inside a run (no rest but a corner there).
pub(crate) fn candidate_runs(
    segments: &[Segment],
    default: f64,
    joint_ok: impl Fn(usize) -> bool,
) -> Vec<(usize, usize, f64)> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < segments.len() {
        let Some(mut q) = q_tolerance(&segments[k], default) else {
            k += 1;
            continue;
        };
        let start = k;
        let mut end = k + 1;
        while end < segments.len() {
            let Some(qn) = q_tolerance(&segments[end], default) else {
                break;
            };
            if !joint_ok(end)
                || super::blend::turn(&segments[end - 1], &segments[end]) > RUN_MAX_TURN_RAD
            {
                break;
            }
            q = q.min(qn);
            end += 1;
        }
        if end - start >= MIN_RUN_MOVES {
            out.push((start, end, q));
        }
        k = end;
    }
    out
}

/// Smooths moves `start..end` within `q`, splitting where needed.
pub(crate) fn smooth_run(
    segments: &[Segment],
    start: usize,
    end: usize,
    q: f64,
    out: &mut Vec<SmoothRun>,
) {
    if end - start < MIN_RUN_MOVES {
        return;
    }
    let lines: Vec<&Curve> = segments[start..end].iter().map(|s| &s.curve).collect();
    let mut points: Vec<V3> = lines.iter().map(|c| c.start()).collect();
    points.push(lines[lines.len() - 1].end());
    let dir = |c: &Curve| c.tangent(0.0);
    let ends = EndCondition::Clamped {
        start: dir(lines[0]),
        end: dir(lines[lines.len() - 1]),
    };
    let Ok(spline) = QuinticSpline::interpolate(&points, Parametrisation::ChordLength, ends) else {
        return;
    };
    let pieces: Vec<Curve> = (0..spline.pieces())
        .map(|i| Curve {
            len: spline.knots[i + 1] - spline.knots[i],
            shape: Shape::Poly(spline.piece(i)),
        })
        .collect();
    let limit = ACCEPT_SHARE * q;
    let devs: Vec<f64> = (0..pieces.len())
        .map(|i| piece_deviation(&pieces, &lines, i, limit))
        .collect();
    let deviation = devs.iter().copied().fold(0.0, f64::max);
    if deviation <= limit {
        out.push(SmoothRun {
            first: start,
            pieces,
            deviation,
        });
        return;
    }
    // Every piece over the tolerance stays a line and the stretches between are fitted
    // again: one pass per level keeps long runs linear (splitting only at the worst piece
    // shaved runs one piece at a time when their ends kept failing).
    let mut from = start;
    for (i, _) in devs.iter().enumerate().filter(|(_, d)| **d > limit) {
        smooth_run(segments, from, start + i, q, out);
        from = start + i + 1;
    }
    smooth_run(segments, from, end, q, out);
}

/// Hausdorff-type distance between piece i and move i (with the neighbouring moves as
/// candidates for the nearest point of the piece); once it exceeds `limit` the rest of the
/// samples cannot matter and a lower bound is returned.
fn piece_deviation(pieces: &[Curve], lines: &[&Curve], i: usize, limit: f64) -> f64 {
    let near: Vec<Nearest> = (i.saturating_sub(1)..(i + 2).min(lines.len()))
        .map(|j| Nearest::new(lines[j], 0.0, lines[j].len))
        .collect();
    let mut worst: f64 = 0.0;
    let piece = &pieces[i];
    let near_piece = Nearest::new(piece, 0.0, piece.len);
    for k in 0..=DEVIATION_SAMPLES {
        let f = k as f64 / DEVIATION_SAMPLES as f64;
        let q = piece.position(piece.len * f);
        // A sample that cannot raise `worst` is answered from one grid point (the maximum
        // is the same bit for bit: `Nearest::distance_above`).
        let d = near
            .iter()
            .map(|n| n.distance_above(q, worst, f))
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(d);
        let p = lines[i].position(lines[i].len * f);
        let back = near_piece.distance_above(p, worst, f);
        worst = worst.max(back);
        if worst > limit {
            break;
        }
    }
    worst
}
