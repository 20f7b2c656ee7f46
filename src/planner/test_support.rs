//! Shared fixtures of the planner's unit tests: a velocity/acceleration stage, a path with a
//! line, an S-curve and a joint where P'' jumps, and a feasible start on it.

use crate::constraints::{Constraint, for_stage};
use crate::path::{BlendMode, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
use crate::planner::feasibility::checker::Checker;
use crate::planner::feasibility::joint::JointLimits;
use crate::planner::spline::basis::KnotVector;
use crate::stage::Stage;
use crate::units::LengthUnit;
use nalgebra::Vector3;

/// The stage [`STAGE_VA`], its constraints and (inactive) joint check, and [`path`].
pub(crate) struct VaFixture {
    constraints: Vec<Box<dyn Constraint>>,
    joint: JointLimits,
    pub(crate) tp: Toolpath,
}

impl VaFixture {
    pub(crate) fn new() -> Self {
        let stage = Stage::from_toml("va.toml", STAGE_VA).unwrap();
        VaFixture {
            constraints: for_stage(&stage),
            joint: JointLimits::new(stage.period_s(), [[None; 6]; 3]),
            tp: path(),
        }
    }

    /// The stage's constraints.
    pub(crate) fn constraints(&self) -> &[Box<dyn Constraint>] {
        &self.constraints
    }

    /// The checker of g = u̇² on this stage.
    pub(crate) fn checker(&self) -> Checker<'_> {
        Checker::new(
            &self.constraints,
            &self.joint,
            (2.0, crate::planner::types::DEFAULT_TOLERANCE),
        )
    }

    /// A uniform knot vector of `spans` spans over the path's section.
    pub(crate) fn knots(&self, spans: usize) -> KnotVector {
        let (a, b) = self.tp.sections()[0];
        KnotVector::uniform(a, b, spans)
    }
}

const STAGE_VA: &str = "units = \"um\"\nsample_rate_hz = 20000\n\
    [axes.x]\ntravel = [-100.0, 100.0]\nvelocity = 3000.0\nacceleration = 2.0e5\n\
    [axes.y]\ntravel = [-100.0, 100.0]\nvelocity = 2000.0\nacceleration = 1.0e5\n";

/// The segment data of [`path`]'s pieces: source line 1, exact path, a 2500 µm/s feed cap.
pub(crate) fn meta() -> SegmentMeta {
    SegmentMeta {
        line: 1,
        kind: MotionKind::Linear,
        feed_cap: 2500.0,
        blend: BlendMode::ExactPath,
    }
}

/// The point (x, y, 0).
pub(crate) fn v(x: f64, y: f64) -> Vector3<f64> {
    Vector3::new(x, y, 0.0)
}

/// A line into an S-shaped Bézier (curvature of both signs, a joint where P'' jumps).
pub(crate) fn path() -> Toolpath {
    let meta = meta();
    let mut b = ToolpathBuilder::new(LengthUnit::Um, v(0.0, 0.0));
    b.push_line(v(0.0, 0.0), v(20.0, 0.0), meta);
    b.push_bezier(
        [v(20.0, 0.0), v(40.0, 0.0), v(30.0, 30.0), v(60.0, 25.0)],
        meta,
    );
    b.finish(1)
}

/// A feasible smooth start: g = u̇² of a bump well under the limits.
pub(crate) fn start(kv: &KnotVector) -> Vec<f64> {
    let n = kv.controls();
    let (a, b) = (kv.a(), kv.b());
    (0..n)
        .map(|i| {
            let x = (kv.greville(i) - a) / (b - a);
            if i == 0 || i + 1 == n {
                0.0
            } else {
                (300.0 * (std::f64::consts::PI * x).sin()).powi(2)
            }
        })
        .collect()
}
