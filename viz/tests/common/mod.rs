//! Shared by the integration tests: a synthetic plan and a reader of saved `.rrd` files.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::Path;

use nanofeed_viz::{
    AxisLimits, Level, Limits, Marker, MotionSamples, PhasePlane, Piece, PiezoSamples,
    RecordingData, Scan, ToolpathData, Warning,
};
use re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

pub const RADIUS_UM: f64 = 100.0;
pub const PEAK_FEED: f64 = 2_000.0;
pub const PIECES: usize = 16;
pub const SCANS: usize = 7;
pub const KNOTS: usize = 9;

/// One circle of radius R in z = 0 at feed u̇(t) = F·sin²(πt/T), so u(t) = F(t/2 − T sin(2πt/T)/4π),
/// L = 2πR = FT/2. Axis derivatives are those of (R cos(u/R), R sin(u/R), 0), by the chain rule
/// up to acceleration; jerk and jounce are made-up scaled copies (only their plumbing is tested).
pub fn circle(samples: usize) -> RecordingData {
    let length = 2.0 * PI * RADIUS_UM;
    let period = 2.0 * length / PEAK_FEED;
    let mut m = MotionSamples::default();
    for k in 0..samples {
        let t = period * k as f64 / (samples - 1) as f64;
        let w = PI * t / period;
        let ud = PEAK_FEED * w.sin().powi(2);
        let udd = PEAK_FEED * PI / period * (2.0 * w).sin();
        let u = PEAK_FEED * (t / 2.0 - period * (2.0 * w).sin() / (4.0 * PI));
        let th = u / RADIUS_UM;
        let (s, c) = th.sin_cos();
        m.t_s.push(t);
        m.u.push(u);
        m.position.push([RADIUS_UM * c, RADIUS_UM * s, 0.0]);
        m.velocity.push([-s * ud, c * ud, 0.0]);
        let acc = [
            -c * ud * ud / RADIUS_UM - s * udd,
            -s * ud * ud / RADIUS_UM + c * udd,
            0.0,
        ];
        m.acceleration.push(acc);
        m.jerk.push(acc.map(|a| a * 10.0));
        m.jounce.push(acc.map(|a| a * 100.0));
        m.feed.push(ud);
    }
    let demand: Vec<f64> = m.acceleration.iter().map(|a| 1e-6 * a[0]).collect();
    let envelope = vec![0.5; samples];
    m.piezo[0] = Some(PiezoSamples { demand, envelope });

    let pieces = (0..PIECES)
        .map(|p| {
            let points = (0..=8)
                .map(|j| {
                    let th = 2.0 * PI * (p as f64 + j as f64 / 8.0) / PIECES as f64;
                    [RADIUS_UM * th.cos(), RADIUS_UM * th.sin(), 0.0]
                })
                .collect();
            let mid = (p as f64 + 0.5) / PIECES as f64;
            Piece {
                points,
                feed: PEAK_FEED * (PI * mid).sin().powi(2),
            }
        })
        .collect();
    let knots: Vec<(f64, f64)> = (0..KNOTS)
        .map(|i| {
            let u = length * i as f64 / (KNOTS - 1) as f64;
            (
                u,
                PEAK_FEED * (PI * i as f64 / (KNOTS - 1) as f64).sin().powi(2),
            )
        })
        .collect();
    let scans = (0..SCANS)
        .map(|s| {
            let f = (s + 1) as f64 / SCANS as f64;
            Scan {
                scan: s,
                duration_s: period * (1.0 + 1.0 / (s + 1) as f64),
                knot_ud: knots.iter().map(|k| k.1 * f).collect(),
            }
        })
        .collect();
    let curve = m.u.iter().zip(&m.feed).map(|(&u, &f)| (u, f)).collect();
    let reference = knots.iter().map(|&(u, ud)| (u, ud * 1.1)).collect();
    let axis = AxisLimits {
        travel: Some([-150.0, 150.0]),
        velocity: Some(2_500.0),
        acceleration: Some(1e5),
        jerk: Some(1e8),
        jounce: None,
    };
    RecordingData {
        title: "circle.nc".into(),
        units: "um".into(),
        toolpath: ToolpathData {
            pieces,
            planar: true,
            rest_points: vec![Marker {
                position: [RADIUS_UM, 0.0, 0.0],
                label: "start".into(),
            }],
            blends: vec![Marker {
                position: [0.0, RADIUS_UM, 0.0],
                label: "blend 1 um".into(),
            }],
            tool: Vec::new(),
        },
        motion: m,
        limits: Limits {
            axes: [Some(axis.clone()), Some(axis), None],
            feed_cap: Some(3_000.0),
        },
        phase_plane: PhasePlane {
            curve,
            knots,
            reference,
        },
        scans,
        warnings: vec![
            Warning {
                level: Level::Warning,
                text: "line 3: ignored word M8".into(),
                t_s: None,
            },
            Warning {
                level: Level::Info,
                text: "feed clipped to 3000 um/s".into(),
                t_s: Some(0.1),
            },
        ],
    }
}

/// What a saved file decodes to.
pub struct Decoded {
    /// Recording-store chunks by entity path.
    pub chunks: BTreeMap<String, Vec<Chunk>>,
    /// Chunks of the blueprint store.
    pub blueprint_chunks: usize,
    /// Footers (RRD manifests) found: written only when the stream was finished.
    pub footers: usize,
}

/// Decodes every message of an `.rrd` file; panics on any decoding error.
pub fn read_rrd(path: &Path) -> Decoded {
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("open rrd"));
    let mut messages = DecoderApp::decode_lazy(file);
    let mut decoded = Decoded {
        chunks: BTreeMap::new(),
        blueprint_chunks: 0,
        footers: 0,
    };
    for msg in &mut messages {
        let LogMsg::ArrowMsg(store, arrow) = msg.expect("message decodes") else {
            continue;
        };
        let chunk = Chunk::from_arrow_msg(&arrow).expect("chunk decodes");
        if store.is_blueprint() {
            decoded.blueprint_chunks += 1;
        } else {
            let path = chunk
                .entity_path()
                .to_string()
                .trim_start_matches('/')
                .to_owned();
            decoded.chunks.entry(path).or_default().push(chunk);
        }
    }
    decoded.footers = messages.rrd_manifests().expect("footer decodes").len();
    decoded
}

impl Decoded {
    /// All `Scalars` values logged to `path`, with their `timeline` values (raw i64).
    pub fn scalars(&self, path: &str, timeline: &'static str) -> Vec<(i64, f64)> {
        let component = rerun::Scalars::descriptor_scalars().component;
        let mut out = Vec::new();
        for chunk in self.chunks.get(path).map(Vec::as_slice).unwrap_or_default() {
            let Some(times) = chunk.timelines().get(&rerun::TimelineName::from(timeline)) else {
                continue;
            };
            let values = chunk.iter_slices::<f64>(component);
            for (t, v) in times.times_raw().iter().zip(values) {
                out.extend(v.iter().map(|&v| (*t, v)));
            }
        }
        out.sort_by_key(|p| p.0);
        out
    }

    pub fn has(&self, path: &str) -> bool {
        self.chunks.contains_key(path)
    }
}
