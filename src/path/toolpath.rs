//! The toolpath type: segments on one global parameter u, rest points, evaluation.

use super::curve::Curve;
use super::outputs::{OutputEvent, OutputSignals};
use crate::kinematics::PathSample;
use crate::units::LengthUnit;
use nalgebra::Vector3;
use serde::Serialize;

/// Rest points closer than this in u are the same place.
pub(crate) const SAME_POINT_U: f64 = 1e-12;

/// How a block was programmed to move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// G0: as fast as the stage allows.
    Rapid,
    /// G1.
    Linear,
    /// G2/G3: exact arcs, helices and spirals.
    Arc,
    /// G5 / G5.1, exact.
    Bezier,
    /// A spline-path program's interpolating spline (C2 cubic or C4 quintic).
    Spline,
}

/// Path-control mode in force for a block (G61 / G61.1 / G64 P Q).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
#[serde(rename_all = "snake_case", tag = "mode")]
pub enum BlendMode {
    /// G61: exact path.
    #[default]
    ExactPath,
    /// G61.1: exact stop at the end of every block.
    ExactStop,
    /// G64 with optional path tolerance P and naive-CAM tolerance Q (stage units).
    Blend {
        /// P: largest allowed deviation from the path (stage units), if given.
        p_tolerance: Option<f64>,
        /// Q: naive-CAM collinearity tolerance (stage units), if given.
        q_tolerance: Option<f64>,
    },
}

/// Where a piece came from and what caps it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SegmentMeta {
    /// 1-based source line of the block.
    pub line: usize,
    /// G-code motion (or spline) that made the piece.
    pub kind: MotionKind,
    /// Programmed tangential speed cap in stage units per second (∞ for rapids).
    pub feed_cap: f64,
    /// Path-control mode in force.
    pub blend: BlendMode,
}

/// One cubic piece placed on the global parameter u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Global parameter at the segment's start; it spans [u_start, u_start + curve.len].
    pub u_start: f64,
    /// The geometry, in its local parameter s = u − u_start.
    pub curve: Curve,
    /// Source and caps.
    pub meta: SegmentMeta,
}

impl Segment {
    /// Global parameter at the segment's end.
    pub fn u_end(&self) -> f64 {
        self.u_start + self.curve.len
    }
}

/// Why the motion stops at a rest point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum RestKind {
    /// The start of the program.
    Start,
    /// The end of the program.
    End,
    /// A tangent discontinuity between consecutive pieces.
    Corner {
        /// Turn of the tangent (degrees).
        angle_deg: f64,
    },
    /// G4: hold for a time.
    Dwell {
        /// Dwell time (s).
        seconds: f64,
    },
    /// M0 / M1: a stop point (planned as a rest; playback may pause here).
    Pause,
    /// G61.1 exact stop at a block end.
    ExactStop,
    /// The tool switches on or off here, at rest (`--extra-axes tool`, or `switch = "rest"`
    /// in the stage's `[tool]` table); the first one, at u = 0, gives the state at the start.
    Tool {
        /// True when the tool switches on.
        on: bool,
    },
}

impl RestKind {
    /// Short human description, e.g. `corner 90.000°`, `dwell 0.5 s`.
    pub fn describe(&self) -> String {
        match self {
            RestKind::Start => "start".into(),
            RestKind::End => "end".into(),
            RestKind::Corner { angle_deg } => format!("corner {angle_deg:.3}°"),
            RestKind::Dwell { seconds } => format!("dwell {seconds} s"),
            RestKind::Pause => "pause (M0/M1)".into(),
            RestKind::ExactStop => "exact stop (G61.1)".into(),
            RestKind::Tool { on: true } => "tool on".into(),
            RestKind::Tool { on: false } => "tool off".into(),
        }
    }
}

/// A point where the planned motion comes to rest (u̇ = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RestPoint {
    /// Global parameter of the rest.
    pub u: f64,
    /// Why it stops.
    pub kind: RestKind,
    /// 1-based source line that caused it.
    pub line: usize,
}

/// A parsed program as geometry: pieces, rest points and their sources.
#[derive(Debug, Clone, PartialEq)]
pub struct Toolpath {
    /// Length unit of every coordinate (the stage's unit).
    pub unit: LengthUnit,
    /// Pieces in order of u (contiguous: each starts where the last ends).
    pub segments: Vec<Segment>,
    /// Sorted by u; always starts with `Start` at u = 0 and ends with `End` at the length.
    pub rest_points: Vec<RestPoint>,
    /// Where the tool is before the first move (and all the time if there is none).
    pub origin: Vector3<f64>,
    /// Measured distances of blends and smoothed runs from the programmed path, per block.
    pub deviations: Vec<BlockDeviation>,
    /// What the tool does (M codes, the Z tool rule), sorted by u: see [`OutputSignals`].
    pub outputs: Vec<OutputEvent>,
}

/// How far the toolpath leaves the programmed path because of one blend or smoothed run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BlockDeviation {
    /// 1-based source line of the block whose end was blended (or the run's first line).
    pub line: usize,
    /// Largest measured distance from the programmed geometry (stage units).
    pub deviation: f64,
}

impl Toolpath {
    /// Largest recorded deviation from the programmed path (0 when nothing was blended).
    pub fn max_deviation(&self) -> f64 {
        self.deviations
            .iter()
            .map(|d| d.deviation)
            .fold(0.0, f64::max)
    }

    /// Total parameter length (≈ arc length).
    pub fn length(&self) -> f64 {
        self.segments.last().map_or(0.0, Segment::u_end)
    }

    /// True arc length of the path (u is only approximately arc length: smooth joints are
    /// speed-matched, see [`crate::path::ToolpathBuilder::push`]).
    pub fn arc_length(&self) -> f64 {
        self.segments.iter().map(|s| s.curve.arc_length()).sum()
    }

    /// Index of the segment holding u: u_start ≤ u < u_end, the last one for u ≥ length.
    pub fn locate(&self, u: f64) -> usize {
        let i = self.segments.partition_point(|s| s.u_start <= u);
        i.saturating_sub(1)
            .min(self.segments.len().saturating_sub(1))
    }

    /// Geometry at u (clamped to the path). Panics only on an empty toolpath.
    pub fn sample(&self, u: f64) -> PathSample {
        self.sample_in(self.locate(u), u)
    }

    /// Geometry at u evaluated on segment `index` (one-sided evaluation at joints).
    pub fn sample_in(&self, index: usize, u: f64) -> PathSample {
        let seg = &self.segments[index];
        let s = (u - seg.u_start).clamp(0.0, seg.curve.len);
        PathSample {
            u,
            d: seg.curve.derivatives(s),
            feed_cap: seg.meta.feed_cap,
        }
    }

    /// [`Toolpath::sample_in`] with only the first `count` derivatives P, P', … computed (the
    /// rest zero): for a caller that knows which orders it reads.
    pub fn sample_jet_in(&self, index: usize, u: f64, count: usize) -> PathSample {
        let seg = &self.segments[index];
        let s = (u - seg.u_start).clamp(0.0, seg.curve.len);
        PathSample {
            u,
            d: seg.curve.jet(s, count),
            feed_cap: seg.meta.feed_cap,
        }
    }

    /// The segment [`Toolpath::locate`] gives for u, searched forward from segment `from`
    /// (≤ that segment): O(1) for a march along the path.
    pub fn locate_from(&self, from: usize, u: f64) -> usize {
        let mut i = from.min(self.segments.len().saturating_sub(1));
        while i + 1 < self.segments.len() && self.segments[i + 1].u_start <= u {
            i += 1;
        }
        i
    }

    /// P(u), clamped to the ends (the origin for an empty path).
    pub fn position(&self, u: f64) -> Vector3<f64> {
        if self.segments.is_empty() {
            return self.origin;
        }
        let seg = &self.segments[self.locate(u)];
        seg.curve
            .position((u - seg.u_start).clamp(0.0, seg.curve.len))
    }

    /// Axis-aligned bounding box of the whole path (the origin included).
    pub fn bounding_box(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.segments
            .iter()
            .map(|s| s.curve.bounds())
            .fold((self.origin, self.origin), |(lo, hi), (a, b)| {
                (lo.inf(&a), hi.sup(&b))
            })
    }

    /// The tool state at u: that of the last [`RestKind::Tool`] rest point at or before u
    /// (a switch takes effect at its rest point); `None` when the path has no tool states.
    /// O(rest points) per call: for many calls use [`Self::tool_switches`] once.
    pub fn tool_on(&self, u: f64) -> Option<bool> {
        self.tool_switches().on_at(u)
    }

    /// The tool switches of the path, for [`ToolSwitches::on_at`] in O(log switches).
    pub fn tool_switches(&self) -> ToolSwitches {
        ToolSwitches(self.output_signals().tool_switches().to_vec())
    }

    /// The output signals (`tool`, `power`, `dout<n>`, `aout<n>`) of [`Toolpath::outputs`];
    /// the tool switches of [`RestKind::Tool`] rest points where the events have none.
    pub fn output_signals(&self) -> OutputSignals {
        OutputSignals::new(&self.outputs).with_tool_rests(self.rest_points.iter().filter_map(|r| {
            match r.kind {
                RestKind::Tool { on } => Some((r.u, on)),
                _ => None,
            }
        }))
    }

    /// The independent motion sections: parameter intervals between consecutive distinct rest
    /// points, each starting and ending at rest.
    pub fn sections(&self) -> Vec<(f64, f64)> {
        let mut cuts: Vec<f64> = self.rest_points.iter().map(|r| r.u).collect();
        cuts.dedup_by(|a, b| (*a - *b).abs() <= SAME_POINT_U);
        cuts.windows(2)
            .filter(|w| w[1] > w[0])
            .map(|w| (w[0], w[1]))
            .collect()
    }
}

/// A path's tool switches (u, on) in path order (see [`Toolpath::tool_on`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ToolSwitches(Vec<(f64, bool)>);

impl ToolSwitches {
    /// The state of the last switch at or before u (off before the first one); `None` when
    /// there are no switches.
    pub fn on_at(&self, u: f64) -> Option<bool> {
        self.0.first()?;
        let upto = self.0.partition_point(|s| s.0 <= u);
        Some(upto.checked_sub(1).is_some_and(|i| self.0[i].1))
    }
}

#[cfg(test)]
mod tests {
    use super::ToolSwitches;
    use crate::path::{BlendMode, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
    use crate::units::LengthUnit;
    use nalgebra::Vector3;

    /// Eight lines of lengths 1 … 8 µm, alternating in direction.
    fn zigzag() -> Toolpath {
        let meta = SegmentMeta {
            line: 1,
            kind: MotionKind::Linear,
            feed_cap: 100.0,
            blend: BlendMode::ExactPath,
        };
        let mut b = ToolpathBuilder::new(LengthUnit::Um, Vector3::zeros());
        let mut p = Vector3::zeros();
        for k in 1..=8 {
            let q = p + Vector3::new(k as f64, if k % 2 == 0 { 1.0 } else { -1.0 }, 0.0);
            b.push_line(p, q, meta);
            p = q;
        }
        b.finish(1)
    }

    /// The forward segment search of a march gives `locate`'s segment, joints and ends
    /// included (and past the end).
    #[test]
    fn forward_locate_matches_locate() {
        let tp = zigzag();
        let len = tp.length();
        let mut us: Vec<f64> = (0..=500).map(|k| len * 1.01 * k as f64 / 500.0).collect();
        us.extend(tp.segments.iter().map(|s| s.u_start));
        us.sort_by(f64::total_cmp);
        let mut i = 0;
        for u in us {
            i = tp.locate_from(i, u);
            assert_eq!(i, tp.locate(u), "u = {u}");
        }
    }

    #[test]
    fn tool_switches_take_effect_at_their_rest_point() {
        assert_eq!(ToolSwitches::default().on_at(1.0), None);
        let s = ToolSwitches(vec![(1.0, true), (3.0, false), (3.0, true)]);
        let table = [
            (0.5, false), // before the first switch: off
            (1.0, true),  // a switch holds from its own rest point on
            (2.9, true),
            (3.0, true), // the last of two switches at one point wins
            (9.0, true),
        ];
        for (u, on) in table {
            assert_eq!(s.on_at(u), Some(on), "u = {u}");
        }
    }
}
