//! `nanofeed plan … --rerun FILE.rrd`: turns a plan into nanofeed-viz's plain data and saves it.
//!
//! Everything shown is computed here from the same trajectory the emitter samples, at the servo
//! period, so the recording's peaks are the setpoint file's (decimated by bucket extremes).

use anyhow::{Context, Result};
use nanofeed::kinematics::axis_derivatives;
use nanofeed::path::{MotionKind, Toolpath};
use nanofeed::pipeline::VerifiedPlan;
use nanofeed::stage::Stage;
use nanofeed_viz as viz;

/// Points per toolpath piece in the 3-D view.
const POINTS_PER_PIECE: usize = 12;
/// Largest number of (u, u̇) points of the final curve in the phase plane.
const PHASE_PLANE_POINTS: usize = 4000;

pub(crate) struct Recording<'a> {
    pub(crate) title: String,
    pub(crate) verified: &'a VerifiedPlan,
    pub(crate) stage: &'a Stage,
    pub(crate) max_points: usize,
}

/// The complete bytes of the recording (the caller writes them atomically with its other
/// outputs).
pub(crate) fn encode(rec: &Recording<'_>) -> Result<Vec<u8>> {
    let options = viz::RecordingOptions {
        max_points: rec.max_points,
        ..viz::RecordingOptions::default()
    };
    let (motion, peak_feed_per_segment, curve) = sample_motion(rec);
    let data = viz::RecordingData {
        title: rec.title.clone(),
        units: rec.stage.units.symbol().to_string(),
        toolpath: toolpath_data(rec.verified.toolpath(), &peak_feed_per_segment),
        motion,
        limits: limits(rec.stage),
        phase_plane: viz::PhasePlane {
            curve,
            knots: rec.verified.plan().knots.clone(),
            reference: rec.verified.plan().reference.clone(),
        },
        scans: rec
            .verified
            .plan()
            .scans
            .iter()
            .map(|s| viz::Scan {
                scan: s.scan,
                duration_s: s.duration_s,
                knot_ud: s.knot_ud.clone(),
            })
            .collect(),
        warnings: rec
            .verified
            .warnings()
            .iter()
            .map(|text| viz::Warning {
                level: viz::Level::Warning,
                text: text.clone(),
                t_s: None,
            })
            .collect(),
    };
    viz::encode(&data, &options).context("encoding the Rerun recording")
}

/// Streams the servo-rate samples through the viz recorder (bounded memory), keeping the peak
/// feed of every toolpath segment and a thinned u–u̇ curve.
fn sample_motion(rec: &Recording<'_>) -> (viz::MotionSamples, Vec<f64>, Vec<(f64, f64)>) {
    let period_s = rec.stage.period_s();
    let count = rec.verified.trajectory().sample_count(period_s);
    let stride = (count as usize / PHASE_PLANE_POINTS).max(1);
    let metres_per_unit = rec.stage.metres_per_unit();
    let mut recorder = viz::MotionRecorder::new(count as usize, rec.max_points);
    let mut peak_feed = vec![0.0_f64; rec.verified.toolpath().segments.len()];
    let mut curve = Vec::with_capacity(PHASE_PLANE_POINTS + 2);
    for (k, (t_s, u, m)) in rec.verified.trajectory().samples(period_s).enumerate() {
        let sample = rec.verified.toolpath().sample(u);
        let d = axis_derivatives(&sample, &m);
        let feed = d[1].norm();
        if let Some(peak) = peak_feed.get_mut(rec.verified.toolpath().locate(u)) {
            *peak = peak.max(feed);
        }
        if k % stride == 0 {
            curve.push((u, m.ud()));
        }
        let piezo = std::array::from_fn(|i| {
            let axis = rec.stage.axes[i].as_ref()?;
            let p = axis.piezo.as_ref()?;
            let demand = p.required_force_n(d[0][i], d[1][i], d[2][i], metres_per_unit);
            Some((demand, p.envelope_n(d[0][i], metres_per_unit).1))
        });
        recorder.push(viz::MotionSample {
            t_s,
            u,
            position: d[0].into(),
            velocity: d[1].into(),
            acceleration: d[2].into(),
            jerk: d[3].into(),
            jounce: d[4].into(),
            feed,
            piezo,
        });
    }
    (recorder.finish(), peak_feed, curve)
}

/// One marker at the middle of every corner blend.
fn blend_markers(tp: &Toolpath) -> Vec<viz::Marker> {
    tp.segments
        .iter()
        .filter(|s| s.curve.degree() == Some(nanofeed::path::BLEND_DEGREE))
        .map(|s| viz::Marker {
            position: s.curve.position(0.5 * s.curve.len).into(),
            label: format!("blend (line {})", s.meta.line),
        })
        .collect()
}

fn toolpath_data(tp: &Toolpath, peak_feed: &[f64]) -> viz::ToolpathData {
    let pieces = tp
        .segments
        .iter()
        .zip(peak_feed)
        .map(|(seg, &feed)| viz::Piece {
            points: (0..=POINTS_PER_PIECE)
                .map(|k| {
                    let s = seg.curve.len * k as f64 / POINTS_PER_PIECE as f64;
                    seg.curve.position(s).into()
                })
                .collect(),
            feed,
        })
        .collect();
    let (lo, hi) = tp.bounding_box();
    let rest_points = tp
        .rest_points
        .iter()
        .map(|r| viz::Marker {
            position: tp.position(r.u).into(),
            label: format!("{} (line {})", r.kind.describe(), r.line),
        })
        .collect();
    viz::ToolpathData {
        pieces,
        planar: lo.z == hi.z,
        rest_points,
        blends: blend_markers(tp),
        tool: tool_strips(tp, peak_feed),
    }
}

/// The path split where the tool state or power changes: each piece at
/// [`POINTS_PER_PIECE`] points plus every switch inside it. M4's dynamic power is shown at the
/// piece's peak planned feed.
fn tool_strips(tp: &Toolpath, peak_feed: &[f64]) -> Vec<viz::ToolStrip> {
    let signals = tp.output_signals();
    if !signals.has_tool() {
        return Vec::new();
    }
    let has_power = tp
        .outputs
        .iter()
        .any(|e| matches!(e.change, nanofeed::path::OutputChange::Power { .. }));
    let mut switches: Vec<f64> = tp
        .outputs
        .iter()
        .map(|e| e.u)
        .chain(signals.tool_switches().iter().map(|s| s.0))
        .collect();
    switches.sort_by(f64::total_cmp);
    let mut strips: Vec<viz::ToolStrip> = Vec::new();
    for (seg, &feed) in tp.segments.iter().zip(peak_feed) {
        let (a, len) = (seg.u_start, seg.curve.len);
        let mut us: Vec<f64> = (0..=POINTS_PER_PIECE)
            .map(|k| a + len * k as f64 / POINTS_PER_PIECE as f64)
            .collect();
        us.extend(switches.iter().copied().filter(|&u| u > a && u < a + len));
        us.sort_by(f64::total_cmp);
        for u in us {
            let on = signals.tool_at(u).unwrap_or(false);
            let power = has_power.then(|| {
                signals.power_at(
                    u,
                    seg.meta.kind == MotionKind::Rapid,
                    seg.meta.feed_cap,
                    feed,
                )
            });
            let p: [f64; 3] = seg.curve.position(u - a).into();
            match strips.last_mut() {
                Some(s) if s.on == on && s.power == power => s.points.push(p),
                last => {
                    if let Some(s) = last {
                        s.points.push(p);
                    }
                    strips.push(viz::ToolStrip {
                        points: vec![p],
                        on,
                        power,
                    });
                }
            }
        }
    }
    strips
}

fn limits(stage: &Stage) -> viz::Limits {
    viz::Limits {
        axes: std::array::from_fn(|i| {
            stage.axes[i].as_ref().map(|a| viz::AxisLimits {
                travel: Some(a.travel),
                velocity: Some(a.velocity),
                acceleration: Some(a.acceleration),
                jerk: a.jerk,
                jounce: a.jounce,
            })
        }),
        feed_cap: stage.feed,
    }
}
