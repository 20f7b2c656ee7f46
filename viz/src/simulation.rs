//! Recordings of `nanofeed simulate`: commanded against simulated position, the errors over
//! time and the contour error coloured along the path.
//!
//! # Entity paths
//! | path | archetype | timeline | shows |
//! |---|---|---|---|
//! | `summary` | TextDocument | static | title and the caller's summary text |
//! | `path` | ViewCoordinates | static | right-handed, z up |
//! | `path/commanded` | LineStrips3D | static | the setpoint polyline, grey |
//! | `path/simulated` | Points3D | static | simulated positions coloured by contour error (blue 0 → red at the peak) |
//! | `path/stage` | Points3D | `time` | the simulated stage moving |
//! | `top_view/{commanded,simulated,stage}` | 2-D versions | as above | planar motions only; drawn y up |
//! | `position/{x,y,z}/{commanded,simulated}` | Scalars | `time` | axis positions |
//! | `following_error/{x,y,z}` | Scalars | `time` | r − y per axis |
//! | `contour_error` | Scalars | `time` | distance from the path |
//!
//! The caller decimates (the samples here are what is drawn); series are thinned further to
//! `max_points` by min–max buckets.

use rerun::{
    Color, LineStrips2D, LineStrips3D, Points2D, Points3D, Radius, RecordingStream, Scalars,
    TextDocument, TimeColumn, ViewCoordinates,
};
use std::path::Path;

use crate::RecordingOptions;
use crate::colormap::feed_colour;
use crate::decimate::{minmax_indices, pick, stride_indices};
use crate::error::{VizError, check_len};
use crate::series::{AXES, AXIS_COLOURS, TIME, style};

const COMMANDED_COLOUR: [u8; 3] = [150, 150, 150];
const STAGE_COLOUR: [u8; 3] = [20, 20, 20];
const CONTOUR_COLOUR: [u8; 3] = [200, 40, 160];
const PATH_RADIUS_UI: f32 = 1.0;
const POINT_RADIUS_UI: f32 = 2.0;
const STAGE_RADIUS_UI: f32 = 5.0;
const VALUE_WIDTH: f32 = 1.5;

/// A simulated run as plain numbers (one entry per kept sample in each column).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimulationData {
    pub title: String,
    /// Text shown in `summary` (the report's table).
    pub summary: String,
    pub units: String,
    /// Axes the stage has (the others are not drawn).
    pub axes: [bool; 3],
    /// True when every position has the same z (a top view is added).
    pub planar: bool,
    pub t_s: Vec<f64>,
    pub commanded: Vec<[f64; 3]>,
    pub simulated: Vec<[f64; 3]>,
    pub contour: Vec<f64>,
}

/// Writes `data` as a Rerun recording to `path`, atomically (as [`crate::save`]).
pub fn save_simulation(
    data: &SimulationData,
    path: &Path,
    options: &RecordingOptions,
) -> Result<(), VizError> {
    let tmp = crate::temp_beside(path)?;
    let bytes = encode_simulation(data, options)?;
    crate::persist(tmp, path, &bytes)
}

/// Encodes `data` as the complete bytes of an `.rrd` file.
pub fn encode_simulation(
    data: &SimulationData,
    options: &RecordingOptions,
) -> Result<Vec<u8>, VizError> {
    let n = data.t_s.len();
    check_len("commanded", data.commanded.len(), n)?;
    check_len("simulated", data.simulated.len(), n)?;
    check_len("contour", data.contour.len(), n)?;
    let (rec, storage) = rerun::RecordingStreamBuilder::new(crate::APPLICATION_ID)
        .enabled(true)
        .recording_name(data.title.clone())
        .memory()?;
    rec.set_log_time_enabled(false);
    rec.log_static(
        "summary",
        &TextDocument::new(format!("# {}\n\n```\n{}\n```", data.title, data.summary))
            .with_media_type(rerun::MediaType::markdown()),
    )?;
    log_path(&rec, data, options)?;
    log_series(&rec, data, options)?;
    crate::finish(rec, storage)
}

fn to_f32(p: [f64; 3]) -> [f32; 3] {
    p.map(|c| c as f32)
}

/// Rerun's 2-D y axis points down: −y draws the top view y up.
fn top(p: [f64; 3]) -> [f32; 2] {
    [p[0] as f32, -p[1] as f32]
}

fn colour([r, g, b]: [u8; 3]) -> Color {
    Color::from_rgb(r, g, b)
}

fn log_path(
    rec: &RecordingStream,
    data: &SimulationData,
    options: &RecordingOptions,
) -> Result<(), VizError> {
    let keep = stride_indices(data.t_s.len(), options.max_points);
    let commanded = pick(&data.commanded, &keep);
    let simulated = pick(&data.simulated, &keep);
    let peak = data.contour.iter().copied().fold(0.0, f64::max);
    let colours: Vec<Color> = pick(&data.contour, &keep)
        .into_iter()
        .map(|c| colour(feed_colour(c, peak)))
        .collect();
    rec.log_static("path", &ViewCoordinates::RIGHT_HAND_Z_UP())?;
    rec.log_static(
        "path/commanded",
        &LineStrips3D::new([commanded.iter().map(|p| to_f32(*p))])
            .with_colors([colour(COMMANDED_COLOUR)])
            .with_radii([Radius::new_ui_points(PATH_RADIUS_UI)]),
    )?;
    rec.log_static(
        "path/simulated",
        &Points3D::new(simulated.iter().map(|p| to_f32(*p)))
            .with_colors(colours.clone())
            .with_radii([Radius::new_ui_points(POINT_RADIUS_UI)]),
    )?;
    let times = || TimeColumn::new_duration_secs(TIME, pick(&data.t_s, &keep));
    let stage = Radius::new_ui_points(STAGE_RADIUS_UI);
    rec.log_static(
        "path/stage",
        &Points3D::update_fields()
            .with_colors([colour(STAGE_COLOUR)])
            .with_radii([stage]),
    )?;
    rec.send_columns(
        "path/stage",
        [times()],
        Points3D::update_fields()
            .with_positions(simulated.iter().map(|p| to_f32(*p)))
            .columns_of_unit_batches()?,
    )?;
    if data.planar {
        rec.log_static(
            "top_view/commanded",
            &LineStrips2D::new([commanded.iter().map(|p| top(*p))])
                .with_colors([colour(COMMANDED_COLOUR)])
                .with_radii([Radius::new_ui_points(PATH_RADIUS_UI)]),
        )?;
        rec.log_static(
            "top_view/simulated",
            &Points2D::new(simulated.iter().map(|p| top(*p)))
                .with_colors(colours)
                .with_radii([Radius::new_ui_points(POINT_RADIUS_UI)]),
        )?;
        rec.log_static(
            "top_view/stage",
            &Points2D::update_fields()
                .with_colors([colour(STAGE_COLOUR)])
                .with_radii([stage]),
        )?;
        rec.send_columns(
            "top_view/stage",
            [times()],
            Points2D::update_fields()
                .with_positions(simulated.iter().map(|p| top(*p)))
                .columns_of_unit_batches()?,
        )?;
    }
    Ok(())
}

fn log_series(
    rec: &RecordingStream,
    data: &SimulationData,
    options: &RecordingOptions,
) -> Result<(), VizError> {
    let u = &data.units;
    for (axis, label) in AXES.iter().enumerate().filter(|(a, _)| data.axes[*a]) {
        let commanded: Vec<f64> = data.commanded.iter().map(|p| p[axis]).collect();
        let simulated: Vec<f64> = data.simulated.iter().map(|p| p[axis]).collect();
        let error: Vec<f64> = commanded
            .iter()
            .zip(&simulated)
            .map(|(r, y)| r - y)
            .collect();
        let series = [
            (
                format!("position/{label}/commanded"),
                format!("{label} commanded [{u}]"),
                &commanded,
                COMMANDED_COLOUR,
            ),
            (
                format!("position/{label}/simulated"),
                format!("{label} simulated [{u}]"),
                &simulated,
                AXIS_COLOURS[axis],
            ),
            (
                format!("following_error/{label}"),
                format!("{label} following error [{u}]"),
                &error,
                AXIS_COLOURS[axis],
            ),
        ];
        for (path, name, values, rgb) in series {
            style(rec, &path, &name, rgb, VALUE_WIDTH)?;
            send(rec, &path, &data.t_s, values, options.max_points)?;
        }
    }
    style(
        rec,
        "contour_error",
        &format!("contour error [{u}]"),
        CONTOUR_COLOUR,
        VALUE_WIDTH,
    )?;
    send(
        rec,
        "contour_error",
        &data.t_s,
        &data.contour,
        options.max_points,
    )
}

fn send(
    rec: &RecordingStream,
    path: &str,
    t_s: &[f64],
    values: &[f64],
    max_points: usize,
) -> Result<(), VizError> {
    let keep = minmax_indices(values, max_points);
    rec.send_columns(
        path,
        [TimeColumn::new_duration_secs(TIME, pick(t_s, &keep))],
        Scalars::new(pick(values, &keep)).columns_of_unit_batches()?,
    )?;
    Ok(())
}
