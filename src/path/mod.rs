//! The parametric toolpath: a chain of cubic segments in 3-D over one global parameter u,
//! approximately arc length, with explicit rest points.

pub mod builder;
pub(crate) mod cubic;
pub(crate) mod fit;
pub mod spline;
pub(crate) mod toolpath;

pub use builder::ToolpathBuilder;
pub use cubic::Cubic;
pub use toolpath::{BlendMode, MotionKind, RestKind, RestPoint, Segment, SegmentMeta, Toolpath};
