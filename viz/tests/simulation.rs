//! Recordings of `nanofeed simulate`: a synthetic run saved, read back with rerun's decoder:
//! every entity present, absent axes absent, the contour peak kept by the decimation.

mod common;

use common::read_rrd;
use nanofeed_viz::{RecordingOptions, SimulationData, VizError, save_simulation};

/// A circle of radius 40 µm tracked with a radial error 0.01·(1 + sin 7θ) µm; the largest
/// contour error, 0.02 µm, sits at one sample.
fn run(samples: usize) -> SimulationData {
    let mut d = SimulationData {
        title: "circle".into(),
        summary: "synthetic".into(),
        units: "um".into(),
        axes: [true, true, false],
        planar: true,
        ..Default::default()
    };
    for k in 0..samples {
        let th = std::f64::consts::TAU * k as f64 / samples as f64;
        let e = 0.01 * (1.0 + (7.0 * th).sin());
        let (s, c) = th.sin_cos();
        d.t_s.push(k as f64 * 5e-5);
        d.commanded.push([50.0 + 40.0 * c, 50.0 + 40.0 * s, 0.0]);
        d.simulated
            .push([50.0 + (40.0 + e) * c, 50.0 + (40.0 + e) * s, 0.0]);
        d.contour.push(e);
    }
    d
}

#[test]
fn simulation_recording_has_every_entity_and_keeps_the_contour_peak() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sim.rrd");
    let options = RecordingOptions {
        max_points: 500,
        ..Default::default()
    };
    let data = run(20_000);
    save_simulation(&data, &path, &options).unwrap();
    let rrd = read_rrd(&path);
    assert!(rrd.footers >= 1, "no footer: the stream was not finished");
    for entity in [
        "summary",
        "path",
        "path/commanded",
        "path/simulated",
        "path/stage",
        "top_view/commanded",
        "top_view/simulated",
        "top_view/stage",
        "position/x/commanded",
        "position/y/simulated",
        "following_error/x",
        "following_error/y",
        "contour_error",
    ] {
        assert!(
            rrd.has(entity),
            "missing {entity}; have {:?}",
            rrd.chunks.keys()
        );
    }
    for absent in ["position/z/commanded", "following_error/z"] {
        assert!(!rrd.has(absent), "unexpected {absent}");
    }
    let contour = rrd.scalars("contour_error", "time");
    assert!(contour.len() <= 500);
    let peak = contour.iter().map(|p| p.1).fold(0.0, f64::max);
    let want = data.contour.iter().copied().fold(0.0, f64::max);
    assert_eq!(peak, want);
}

#[test]
fn mismatched_columns_are_refused_and_no_file_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.rrd");
    let mut data = run(100);
    data.contour.pop();
    let err = save_simulation(&data, &path, &RecordingOptions::default()).unwrap_err();
    assert!(matches!(err, VizError::Length { .. }), "{err}");
    assert!(!path.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
