//! Appending an interpolating spline's pieces to a toolpath: kept apart from the splines so
//! that they do not depend on the builder (which smooths corners with them).

use super::builder::ToolpathBuilder;
use super::curve::Curve;
use super::quintic::QuinticSpline;
use super::spline::CubicSpline;

impl CubicSpline {
    /// Appends every piece to `builder` as a [`MotionKind::Spline`](crate::path::MotionKind::Spline) Bézier; piece i carries
    /// source line `lines[i]` (the line of its start point) and the tangential speed cap.
    pub fn push_to(&self, builder: &mut ToolpathBuilder, lines: &[usize], feed_cap: f64) {
        builder.push_spline(self.pieces(), lines, feed_cap, |i| {
            Curve::bezier(self.bezier(i))
        });
    }
}

impl QuinticSpline {
    /// Appends every piece to `builder` as a [`MotionKind::Spline`](crate::path::MotionKind::Spline) piece; piece i carries
    /// source line `lines[i]` and the tangential speed cap.
    pub(crate) fn push_to(&self, builder: &mut ToolpathBuilder, lines: &[usize], feed_cap: f64) {
        builder.push_spline(self.pieces(), lines, feed_cap, |i| {
            Curve::poly(self.piece(i))
        });
    }
}
