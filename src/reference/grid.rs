//! The reference's grid over one section: uniform within each segment piece, with every
//! segment joint a grid point. At a joint P'' (and P''') jumps, so a joint point carries the
//! samples of both neighbouring segments and the constraints must hold for both.

use crate::kinematics::PathSample;
use crate::path::Toolpath;

/// Grid points u_0 < … < u_N with their path samples (one, or two at a joint).
pub(crate) struct Grid {
    pub(crate) u: Vec<f64>,
    samples: Vec<PathSample>,
    /// Samples of point i are `samples[first[i]..first[i + 1]]`.
    first: Vec<usize>,
}

/// Pieces shorter than this fraction of the grid step are merged into their neighbour's end
/// point rather than getting their own interval (they carry no geometry worth a step).
const MIN_PIECE_FRACTION: f64 = 1e-9;
/// Path derivatives the reference reads: P, P', P'' (it holds only the constraints of order
/// ≤ 2; computing the higher ones cost a fifth of its time).
const PATH_DERIVATIVES: usize = 3;
/// Points reserved up front at most: the planner's default steps stay below it (at most
/// 2·10⁶ intervals); a finer step asked for grows its grid as it goes.
const MAX_RESERVED_POINTS: f64 = 4.0e6;

impl Grid {
    /// The grid over `section` with at most `step_u` between points (at least one interval per
    /// segment piece).
    pub(crate) fn new(toolpath: &Toolpath, section: (f64, f64), step_u: f64) -> Grid {
        let (u0, u1) = section;
        // Only the segments that overlap the section (a program of many sections would
        // otherwise pay for every segment in every section).
        let first = toolpath.locate(u0).saturating_sub(1);
        // The points: the section's length in steps, plus up to one more per segment (its
        // intervals round up) and its joint's second sample. Growing the vectors instead
        // copied each ~160-byte sample about twice, and an estimate short of the joints
        // doubled the capacity at the end (a 100-lap Lissajous: 434 MB for 1.5·10⁶ samples).
        let segments = toolpath.locate(u1) + 1 - first;
        let points =
            ((u1 - u0) / step_u).ceil().min(MAX_RESERVED_POINTS) as usize + 2 * segments + 2;
        let mut grid = Grid {
            u: Vec::with_capacity(points),
            samples: Vec::with_capacity(points),
            first: Vec::with_capacity(points + 1),
        };
        grid.first.push(0);
        for (idx, seg) in toolpath.segments.iter().enumerate().skip(first) {
            if seg.u_start > u1 {
                break;
            }
            let a = seg.u_start.max(u0);
            let b = seg.u_end().min(u1);
            if b - a <= MIN_PIECE_FRACTION * step_u {
                continue;
            }
            if grid.u.is_empty() {
                grid.push_point(a, toolpath.sample_jet_in(idx, a, PATH_DERIVATIVES));
            } else {
                // The joint: the previous piece ended here; add this segment's one-sided sample.
                let joint = *grid.u.last().unwrap();
                grid.samples
                    .push(toolpath.sample_jet_in(idx, joint, PATH_DERIVATIVES));
                *grid.first.last_mut().unwrap() = grid.samples.len();
            }
            let n = ((b - a) / step_u).ceil().max(1.0) as usize;
            for i in 1..=n {
                let u = if i == n {
                    b
                } else {
                    a + (b - a) * i as f64 / n as f64
                };
                grid.push_point(u, toolpath.sample_jet_in(idx, u, PATH_DERIVATIVES));
            }
        }
        grid
    }

    fn push_point(&mut self, u: f64, s: PathSample) {
        self.u.push(u);
        self.samples.push(s);
        self.first.push(self.samples.len());
    }

    /// Number of grid points.
    pub(crate) fn len(&self) -> usize {
        self.u.len()
    }

    /// The samples at point i (two at a segment joint).
    pub(crate) fn samples(&self, i: usize) -> &[PathSample] {
        &self.samples[self.first[i]..self.first[i + 1]]
    }
}
