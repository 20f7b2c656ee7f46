//! The reference's grid over one section: uniform within each segment piece, with every
//! segment joint a grid point. At a joint P'' (and P''') jumps, so a joint point carries the
//! samples of both neighbouring segments and the constraints must hold for both. The samples
//! are handed out point by point ([`Grid::walk`]) and kept only where the constraints are
//! searched at them later (a piezo envelope).

use crate::kinematics::PathSample;
use crate::path::Toolpath;

/// Grid points u_0 < … < u_N with their path samples (one, or two at a joint) when kept.
pub(crate) struct Grid {
    pub(crate) u: Vec<f64>,
    samples: Vec<PathSample>,
    /// Samples of point i are `samples[first[i]..first[i + 1]]`; both vectors are empty when
    /// the samples are not kept.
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

/// A point's samples: its own and, at a segment joint, the next segment's one-sided sample.
/// Reused from point to point: each sample is written once.
struct PointSamples {
    samples: [PathSample; 2],
    len: usize,
}

impl PointSamples {
    fn new(s: PathSample) -> Self {
        PointSamples {
            samples: [s; 2],
            len: 1,
        }
    }

    /// The next point's own sample.
    fn start(&mut self, s: PathSample) {
        self.samples[0] = s;
        self.len = 1;
    }

    fn add(&mut self, s: PathSample) {
        self.samples[1] = s;
        self.len = 2;
    }

    fn get(&self) -> &[PathSample] {
        &self.samples[..self.len]
    }
}

/// The samples of every point, in order (what [`Grid::samples`] reads).
pub(crate) struct SampleStore {
    samples: Vec<PathSample>,
    first: Vec<usize>,
}

impl SampleStore {
    pub(crate) fn with_capacity(points: usize) -> Self {
        let mut first = Vec::with_capacity(points + 1);
        first.push(0);
        SampleStore {
            samples: Vec::with_capacity(points),
            first,
        }
    }

    /// Appends the next point's samples.
    pub(crate) fn push(&mut self, samples: &[PathSample]) {
        self.samples.extend_from_slice(samples);
        self.first.push(self.samples.len());
    }
}

impl Grid {
    /// The grid over `section` with at most `step_u` between points (at least one interval per
    /// segment piece), every point's samples kept (the reference itself keeps them only where
    /// it needs them: [`super::bounds::Bounds::along`]).
    #[cfg(test)]
    pub(crate) fn new(toolpath: &Toolpath, section: (f64, f64), step_u: f64) -> Grid {
        let mut store =
            SampleStore::with_capacity(Grid::reserved_points(toolpath, section, step_u));
        Grid::walk(toolpath, section, step_u, |s| store.push(s)).with_samples(store)
    }

    /// The points a grid over `section` makes (a bound: the section's length in steps, plus up
    /// to one more per segment, whose intervals round up, and its joint's second sample), at
    /// most [`MAX_RESERVED_POINTS`]. Growing the vectors instead copied each ~160-byte sample about
    /// twice, and an estimate short of the joints doubled the capacity at the end (a 100-lap
    /// Lissajous: 434 MB for 1.5·10⁶ samples).
    pub(crate) fn reserved_points(toolpath: &Toolpath, (u0, u1): (f64, f64), step_u: f64) -> usize {
        let first = toolpath.locate(u0).saturating_sub(1);
        let segments = toolpath.locate(u1) + 1 - first;
        ((u1 - u0) / step_u).ceil().min(MAX_RESERVED_POINTS) as usize + 2 * segments + 2
    }

    /// The grid's points without their samples: each point's samples, complete (both at a
    /// joint), are handed to `visit` in order instead, so that a caller that tabulates what
    /// it needs from them does not hold ~160 bytes a sample for the whole section.
    pub(crate) fn walk(
        toolpath: &Toolpath,
        section: (f64, f64),
        step_u: f64,
        mut visit: impl FnMut(&[PathSample]),
    ) -> Grid {
        let (u0, u1) = section;
        // Only the segments that overlap the section (a program of many sections would
        // otherwise pay for every segment in every section).
        let first = toolpath.locate(u0).saturating_sub(1);
        let mut u = Vec::with_capacity(Grid::reserved_points(toolpath, section, step_u));
        // The last point's samples: complete once the next piece has added its one-sided
        // sample at their joint, or there is no next piece.
        let mut last: Option<PointSamples> = None;
        for (idx, seg) in toolpath.segments.iter().enumerate().skip(first) {
            if seg.u_start > u1 {
                break;
            }
            let a = seg.u_start.max(u0);
            let b = seg.u_end().min(u1);
            if b - a <= MIN_PIECE_FRACTION * step_u {
                continue;
            }
            let joint = u.last().copied();
            if let (Some(p), Some(joint)) = (last.as_mut(), joint) {
                // The joint: the previous piece ended here; add this segment's one-sided sample.
                p.add(toolpath.sample_jet_in(idx, joint, PATH_DERIVATIVES));
            } else {
                u.push(a);
                last = Some(PointSamples::new(toolpath.sample_jet_in(
                    idx,
                    a,
                    PATH_DERIVATIVES,
                )));
            }
            let n = ((b - a) / step_u).ceil().max(1.0) as usize;
            for i in 1..=n {
                let ui = if i == n {
                    b
                } else {
                    a + (b - a) * i as f64 / n as f64
                };
                // `last` is set: this piece pushed its start above, or ended a joint.
                if let Some(p) = &mut last {
                    visit(p.get());
                    u.push(ui);
                    p.start(toolpath.sample_jet_in(idx, ui, PATH_DERIVATIVES));
                }
            }
        }
        if let Some(p) = &last {
            visit(p.get());
        }
        Grid {
            u,
            samples: Vec::new(),
            first: Vec::new(),
        }
    }

    /// This grid's points with `store`'s samples (one entry per point).
    pub(crate) fn with_samples(self, store: SampleStore) -> Grid {
        debug_assert_eq!(store.first.len(), self.u.len() + 1);
        Grid {
            samples: store.samples,
            first: store.first,
            ..self
        }
    }

    /// Number of grid points.
    pub(crate) fn len(&self) -> usize {
        self.u.len()
    }

    /// The samples at point i (two at a segment joint). Only for a grid whose samples are kept
    /// ([`Grid::with_samples`]): [`super::bounds::Bounds`] reads them only then.
    pub(crate) fn samples(&self, i: usize) -> &[PathSample] {
        debug_assert!(self.holds_samples(), "the grid's samples were not kept");
        &self.samples[self.first[i]..self.first[i + 1]]
    }

    /// Whether the points' samples are kept.
    pub(crate) fn holds_samples(&self) -> bool {
        !self.first.is_empty()
    }
}
