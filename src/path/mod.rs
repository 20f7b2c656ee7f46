//! The parametric toolpath: a chain of pieces in 3-D (polynomials up to degree 9 and exact
//! arcs, see [`Curve`]) over one global parameter u, approximately arc length, with explicit
//! rest points.
//!
//! Public: the [`Toolpath`] and its [`ToolpathBuilder`], the piece types ([`Curve`], [`Shape`],
//! [`Cubic`]), segment metadata, and [`spline`] (C2 cubic interpolation, for callers that build
//! a path from points). Corner blending, smoothing, fitting and the polynomial kernels are
//! internal.

pub(crate) mod blend;
pub(crate) mod builder;
pub(crate) mod choose;
pub(crate) mod cubic;
pub(crate) mod curve;
pub(crate) mod exact_arc;
pub(crate) mod fit;
pub(crate) mod nearest;
pub(crate) mod outputs;
pub(crate) mod poly;
pub(crate) mod quintic;
pub(crate) mod smooth;
pub mod spline;
mod spline_pieces;
pub(crate) mod toolpath;

pub use blend::BLEND_DEGREE;
pub use builder::{CORNER_ANGLE_RAD, ToolpathBuilder};
pub use cubic::Cubic;
pub use curve::{Curve, Shape};
pub use exact_arc::ArcShape;
pub use outputs::{MAX_OUTPUTS, OutputChange, OutputEvent, OutputSignals};
pub use poly::Poly;
pub use toolpath::{
    BlendMode, BlockDeviation, MotionKind, RestKind, RestPoint, Segment, SegmentMeta, ToolSwitches,
    Toolpath,
};
