//! The parametric toolpath: a chain of pieces in 3-D (polynomials up to degree 9 and exact
//! arcs, see [`curve`]) over one global parameter u, approximately arc length, with explicit
//! rest points.

pub mod blend;
pub mod builder;
pub mod cubic;
pub mod curve;
pub mod exact_arc;
pub mod fit;
pub mod nearest;
pub mod poly;
pub mod quintic;
pub mod smooth;
pub mod spline;
pub(crate) mod toolpath;

pub use builder::ToolpathBuilder;
pub use cubic::Cubic;
pub use curve::{Curve, Shape};
pub use toolpath::{
    BlendMode, BlockDeviation, MotionKind, RestKind, RestPoint, Segment, SegmentMeta, ToolSwitches,
    Toolpath,
};
