//! Travel: every present axis stays within its travel [min, max] (order 0), and the check
//! that runs before any planning, [`check_travel`]: the whole toolpath inside the travel and
//! not moving along absent axes, from exact per-segment bounding boxes (extrema of each cubic
//! coordinate), with the source line of the first offending segment.

use super::{Constraint, EMPTY, UNBOUNDED};
use crate::kinematics::{PathSample, UMotion};
use crate::path::Toolpath;
use crate::stage::{AXIS_NAMES, Stage};
use thiserror::Error;

/// Relative slack (of the travel span) for positions that touch a travel end: round-off in
/// the cubic's coefficients must not turn `X100` on a 100 µm stage into an error.
pub(crate) const TRAVEL_TOLERANCE_REL: f64 = 1e-9;

/// Absolute extent along an absent axis below which it counts as not moving (stage units,
/// relative to the path's largest coordinate magnitude plus one).
pub(crate) const ABSENT_AXIS_TOLERANCE_REL: f64 = 1e-12;

pub(crate) struct Travel {
    travel: [Option<[f64; 2]>; 3],
}

impl Travel {
    pub(crate) fn new(stage: &Stage) -> Self {
        Travel {
            travel: std::array::from_fn(|k| stage.axes[k].as_ref().map(|a| a.travel)),
        }
    }

    fn utilisation_at(&self, sample: &PathSample) -> f64 {
        let mut worst: f64 = 0.0;
        for k in 0..3 {
            if let Some([lo, hi]) = self.travel[k] {
                let mid = 0.5 * (lo + hi);
                let half = 0.5 * (hi - lo);
                worst =
                    worst.max((sample.d[0][k] - mid).abs() / (half * (1.0 + TRAVEL_TOLERANCE_REL)));
            }
        }
        worst
    }
}

impl Constraint for Travel {
    fn name(&self) -> &'static str {
        "travel"
    }
    fn order(&self) -> usize {
        0
    }
    /// max over present axes of |x_k − mid_k| / half-span_k (≤ 1 inside the travel).
    fn utilisation(&self, sample: &PathSample, _motion: &UMotion) -> f64 {
        self.utilisation_at(sample)
    }
    /// ∞ inside the travel, 0 outside.
    fn ud_max(&self, sample: &PathSample) -> Option<f64> {
        Some(if self.utilisation_at(sample) <= 1.0 {
            f64::INFINITY
        } else {
            0.0
        })
    }
    fn ddu_bounds(&self, sample: &PathSample, _ud: f64) -> Option<(f64, f64)> {
        Some(if self.utilisation_at(sample) <= 1.0 {
            UNBOUNDED
        } else {
            EMPTY
        })
    }
}

/// Why a toolpath cannot run on a stage at all.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TravelError {
    /// A point of the path lies outside an axis's travel.
    #[error(
        "line {line}: the path reaches {axis} = {value} {unit}, outside the stage travel \
         [{}, {}] {unit}", travel[0], travel[1]
    )]
    OutOfTravel {
        /// Axis name (`x`, `y`, `z`).
        axis: &'static str,
        /// The offending coordinate (stage units).
        value: f64,
        /// The axis's travel `[min, max]` (stage units).
        travel: [f64; 2],
        /// The stage's length unit.
        unit: &'static str,
        /// 1-based source line of the first offending block.
        line: usize,
    },
    /// The path moves along an axis the stage does not have.
    #[error(
        "line {line}: the path moves along {axis} (from {from} to {to} {unit}) but the stage \
         has no {axis} axis"
    )]
    AbsentAxisMoves {
        /// Axis name (`x`, `y`, `z`).
        axis: &'static str,
        /// Coordinate at the start of the path (stage units).
        from: f64,
        /// First coordinate that differs from it (stage units).
        to: f64,
        /// The stage's length unit.
        unit: &'static str,
        /// 1-based source line of the first offending block.
        line: usize,
    },
}

impl TravelError {
    /// The 1-based source line of the offending block (for a located diagnostic).
    pub fn line(&self) -> usize {
        match self {
            TravelError::OutOfTravel { line, .. } | TravelError::AbsentAxisMoves { line, .. } => {
                *line
            }
        }
    }
}

/// Checks that the toolpath (origin and every segment) stays within the travel of every
/// present axis and does not move along an absent one. Reports the first offending segment in
/// program order.
pub fn check_travel(toolpath: &Toolpath, stage: &Stage) -> Result<(), TravelError> {
    let unit = stage.units.symbol();
    let start_line = toolpath.rest_points.first().map_or(1, |r| r.line);
    let scale = 1.0
        + toolpath
            .bounding_box()
            .1
            .abs()
            .max()
            .max(toolpath.bounding_box().0.abs().max());
    let boxes = std::iter::once((toolpath.origin, toolpath.origin, start_line)).chain(
        toolpath.segments.iter().map(|s| {
            let (lo, hi) = s.curve.bounds();
            (lo, hi, s.meta.line)
        }),
    );
    for (lo, hi, line) in boxes {
        for k in 0..3 {
            let axis = AXIS_NAMES[k];
            match &stage.axes[k] {
                Some(a) => {
                    let [t0, t1] = a.travel;
                    let slack = TRAVEL_TOLERANCE_REL * (t1 - t0);
                    let value = if lo[k] < t0 - slack {
                        lo[k]
                    } else if hi[k] > t1 + slack {
                        hi[k]
                    } else {
                        continue;
                    };
                    return Err(TravelError::OutOfTravel {
                        axis,
                        value,
                        travel: a.travel,
                        unit,
                        line,
                    });
                }
                None => {
                    let o = toolpath.origin[k];
                    let tol = ABSENT_AXIS_TOLERANCE_REL * scale;
                    if (lo[k] - o).abs() > tol || (hi[k] - o).abs() > tol {
                        let to = if (lo[k] - o).abs() > (hi[k] - o).abs() {
                            lo[k]
                        } else {
                            hi[k]
                        };
                        return Err(TravelError::AbsentAxisMoves {
                            axis,
                            from: o,
                            to,
                            unit,
                            line,
                        });
                    }
                }
            }
        }
    }
    Ok(())
}
