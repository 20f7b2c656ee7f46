//! The toolpath in 3-D (and a 2-D top view for planar programs), coloured by planned feed, with
//! rest points, blends and the tool moving on the `time` timeline; where the program switches
//! a tool, `toolpath/tool_state` (and `top_view/tool_state`) draws the path again coloured by
//! the tool's state: grey where it is off, red where it is on, brighter with more power.
//!
//! Rerun's 2-D views draw y downwards; the top view logs (x, −y) so the picture is the top view
//! as seen from +z with y up (hover values show −y; the labels give true coordinates).

use rerun::{
    Color, LineStrips2D, LineStrips3D, Points2D, Points3D, Radius, RecordingStream, TimeColumn,
    ViewCoordinates,
};

use crate::RecordingOptions;
use crate::colormap::feed_colour;
use crate::data::{Marker, Piece, RecordingData, ToolStrip};
use crate::decimate::{pick, stride_indices};
use crate::error::VizError;
use crate::series::TIME;

const PATH_RADIUS_UI: f32 = 1.5;
const MARKER_RADIUS_UI: f32 = 5.0;
const TOOL_RADIUS_UI: f32 = 7.0;
const REST_COLOUR: [u8; 3] = [240, 240, 240];
const BLEND_COLOUR: [u8; 3] = [230, 80, 230];
const TOOL_COLOUR: [u8; 3] = [255, 140, 0];
const TOOL_OFF_COLOUR: [u8; 3] = [110, 110, 110];
/// Tool on at power 0 and at power 1 (and without a power level).
const TOOL_ON_DIM: [u8; 3] = [90, 10, 10];
const TOOL_ON_FULL: [u8; 3] = [255, 40, 40];

pub fn log(
    rec: &RecordingStream,
    data: &RecordingData,
    options: &RecordingOptions,
) -> Result<(), VizError> {
    let path = &data.toolpath;
    let strips = thinned_strips(&path.pieces, options.max_points)?;
    let colours = piece_colours(&path.pieces);
    rec.log_static("toolpath", &ViewCoordinates::RIGHT_HAND_Z_UP())?;
    rec.log_static(
        "toolpath/pieces",
        &LineStrips3D::new(strips.iter().map(|s| s.iter().copied()))
            .with_colors(colours.clone())
            .with_radii([Radius::new_ui_points(PATH_RADIUS_UI)]),
    )?;
    log_markers_3d(rec, "toolpath/rest_points", &path.rest_points, REST_COLOUR)?;
    log_markers_3d(rec, "toolpath/blends", &path.blends, BLEND_COLOUR)?;
    if path.planar {
        rec.log_static(
            "top_view/pieces",
            &LineStrips2D::new(strips.iter().map(|s| s.iter().map(top)))
                .with_colors(colours)
                .with_radii([Radius::new_ui_points(PATH_RADIUS_UI)]),
        )?;
        log_markers_2d(rec, "top_view/rest_points", &path.rest_points, REST_COLOUR)?;
        log_markers_2d(rec, "top_view/blends", &path.blends, BLEND_COLOUR)?;
    }
    log_tool_state(rec, &path.tool, path.planar)?;
    log_tool(rec, data, options)
}

/// The colour of a tool state: off grey, on from dim to full red with the power.
pub fn tool_state_colour(strip: &ToolStrip) -> [u8; 3] {
    if !strip.on {
        return TOOL_OFF_COLOUR;
    }
    let level = strip.power.unwrap_or(1.0).clamp(0.0, 1.0);
    std::array::from_fn(|i| {
        let (lo, hi) = (f64::from(TOOL_ON_DIM[i]), f64::from(TOOL_ON_FULL[i]));
        (lo + level * (hi - lo)).round() as u8
    })
}

fn tool_state_label(strip: &ToolStrip) -> String {
    match (strip.on, strip.power) {
        (false, _) => "tool off".into(),
        (true, None) => "tool on".into(),
        (true, Some(p)) => format!("tool on, power {:.0} %", 100.0 * p),
    }
}

/// The path coloured by tool state and power (nothing when the program switches no tool).
fn log_tool_state(
    rec: &RecordingStream,
    strips: &[ToolStrip],
    planar: bool,
) -> Result<(), VizError> {
    if strips.is_empty() {
        return Ok(());
    }
    for (i, s) in strips.iter().enumerate() {
        if let Some(j) = s
            .points
            .iter()
            .position(|p| p.iter().any(|c| !c.is_finite()))
        {
            return Err(VizError::NotFinite {
                what: format!("toolpath.tool[{i}].points"),
                index: j,
            });
        }
    }
    let colours: Vec<Color> = strips
        .iter()
        .map(|s| colour(tool_state_colour(s)))
        .collect();
    let labels: Vec<String> = strips.iter().map(tool_state_label).collect();
    let points = |s: &ToolStrip| s.points.iter().map(|p| to_f32(*p)).collect::<Vec<_>>();
    rec.log_static(
        "toolpath/tool_state",
        &LineStrips3D::new(strips.iter().map(points))
            .with_colors(colours.clone())
            .with_labels(labels.clone())
            .with_radii([Radius::new_ui_points(PATH_RADIUS_UI)]),
    )?;
    if planar {
        rec.log_static(
            "top_view/tool_state",
            &LineStrips2D::new(
                strips
                    .iter()
                    .map(|s| points(s).iter().map(top).collect::<Vec<_>>()),
            )
            .with_colors(colours)
            .with_labels(labels)
            .with_radii([Radius::new_ui_points(PATH_RADIUS_UI)]),
        )?;
    }
    Ok(())
}

/// The tool position on `time`, thinned uniformly in time.
fn log_tool(
    rec: &RecordingStream,
    data: &RecordingData,
    options: &RecordingOptions,
) -> Result<(), VizError> {
    let motion = &data.motion;
    crate::series::check_motion(motion)?;
    let keep = stride_indices(motion.t_s.len(), options.max_points);
    if keep.is_empty() {
        return Ok(());
    }
    let times = || TimeColumn::new_duration_secs(TIME, pick(&motion.t_s, &keep));
    let positions = pick(&motion.position, &keep);
    let style = |r| (colour(TOOL_COLOUR), Radius::new_ui_points(r));
    let (c, r) = style(TOOL_RADIUS_UI);
    rec.log_static(
        "toolpath/tool",
        &Points3D::update_fields().with_colors([c]).with_radii([r]),
    )?;
    rec.send_columns(
        "toolpath/tool",
        [times()],
        Points3D::update_fields()
            .with_positions(positions.iter().map(|p| to_f32(*p)))
            .columns_of_unit_batches()?,
    )?;
    if data.toolpath.planar {
        let (c, r) = style(TOOL_RADIUS_UI);
        rec.log_static(
            "top_view/tool",
            &Points2D::update_fields().with_colors([c]).with_radii([r]),
        )?;
        rec.send_columns(
            "top_view/tool",
            [times()],
            Points2D::update_fields()
                .with_positions(positions.iter().map(|p| top(&to_f32(*p))))
                .columns_of_unit_batches()?,
        )?;
    }
    Ok(())
}

/// Polylines as f32, each piece thinned so the whole path keeps about `max_points` points
/// (every piece keeps its two end points).
fn thinned_strips(pieces: &[Piece], max_points: usize) -> Result<Vec<Vec<[f32; 3]>>, VizError> {
    let total: usize = pieces.iter().map(|p| p.points.len()).sum();
    let mut strips = Vec::with_capacity(pieces.len());
    for (i, piece) in pieces.iter().enumerate() {
        if let Some(j) = piece
            .points
            .iter()
            .position(|p| p.iter().any(|c| !c.is_finite()))
        {
            return Err(VizError::NotFinite {
                what: format!("toolpath.pieces[{i}].points"),
                index: j,
            });
        }
        let n = piece.points.len();
        let budget = if total <= max_points {
            n
        } else {
            (n * max_points / total).max(2)
        };
        let keep = stride_indices(n, budget);
        strips.push(keep.iter().map(|&k| to_f32(piece.points[k])).collect());
    }
    Ok(strips)
}

/// One colour per piece on a scale topped by the fastest finite piece feed.
fn piece_colours(pieces: &[Piece]) -> Vec<Color> {
    let feed_max = max_piece_feed(pieces);
    pieces
        .iter()
        .map(|p| colour(feed_colour(p.feed, feed_max)))
        .collect()
}

/// Top of the colour scale: the fastest finite piece feed (0 if none).
pub fn max_piece_feed(pieces: &[Piece]) -> f64 {
    pieces
        .iter()
        .map(|p| p.feed)
        .filter(|f| f.is_finite())
        .fold(0.0, f64::max)
}

fn log_markers_3d(
    rec: &RecordingStream,
    path: &str,
    markers: &[Marker],
    rgb: [u8; 3],
) -> Result<(), VizError> {
    if markers.is_empty() {
        return Ok(());
    }
    rec.log_static(
        path,
        &Points3D::new(markers.iter().map(|m| to_f32(m.position)))
            .with_labels(markers.iter().map(|m| m.label.clone()))
            .with_colors([colour(rgb)])
            .with_radii([Radius::new_ui_points(MARKER_RADIUS_UI)]),
    )?;
    Ok(())
}

fn log_markers_2d(
    rec: &RecordingStream,
    path: &str,
    markers: &[Marker],
    rgb: [u8; 3],
) -> Result<(), VizError> {
    if markers.is_empty() {
        return Ok(());
    }
    rec.log_static(
        path,
        &Points2D::new(markers.iter().map(|m| top(&to_f32(m.position))))
            .with_labels(markers.iter().map(|m| m.label.clone()))
            .with_colors([colour(rgb)])
            .with_radii([Radius::new_ui_points(MARKER_RADIUS_UI)]),
    )?;
    Ok(())
}

/// Top-view point: x right, y up on Rerun's y-down 2-D canvas.
fn top(p: &[f32; 3]) -> [f32; 2] {
    [p[0], -p[1]]
}

fn to_f32(p: [f64; 3]) -> [f32; 3] {
    p.map(|c| c as f32)
}

pub fn colour([r, g, b]: [u8; 3]) -> Color {
    Color::from_rgb(r, g, b)
}
