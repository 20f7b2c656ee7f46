//! Rerun recordings of nanofeed plans (the only user of the `rerun` crate).
//!
//! [`save`] writes a [`RecordingData`] (plain numbers, no `nanofeed` types) as a `.rrd` file with
//! an embedded blueprint, so `rerun plan.rrd` opens on a readable layout. The file is written
//! atomically: the stream is encoded in memory (its footer is written when the encoder
//! finishes), written to a temporary file beside the target, synced, and renamed over the
//! target only on success; on any error the target is untouched and the temporary file removed.
//!
//! # Timelines
//! - `time`: seconds of motion (duration timeline).
//! - `scan`: scan number of the heuristic planner (sequence timeline).
//!
//! # Entity paths (the recording's API)
//! | path | archetype | timeline | shows |
//! |---|---|---|---|
//! | `summary` | TextDocument | static | title, duration, peak feed, colour scale, scan table |
//! | `toolpath` | ViewCoordinates | static | right-handed, z up |
//! | `toolpath/pieces` | LineStrips3D | static | one strip per piece, coloured by planned feed |
//! | `toolpath/rest_points` | Points3D | static | rest points, labelled by kind |
//! | `toolpath/blends` | Points3D | static | blend joints, labelled |
//! | `toolpath/tool` | Points3D | `time` | the tool moving along the path |
//! | `top_view/{pieces,rest_points,blends,tool}` | 2-D versions | as above | planar programs only; drawn y up (Rerun's 2-D y points down, so −y is logged) |
//! | `position/{x,y,z}` | Scalars | `time` | axis position |
//! | `position/limits/{x,y,z}_{min,max}` | Scalars | `time` | travel range |
//! | `{velocity,acceleration,jerk,jounce}/{x,y,z}` | Scalars | `time` | axis derivatives |
//! | `{velocity,…,jounce}/limits/{x,y,z}_{min,max}` | Scalars | `time` | ±limit (constant lines) |
//! | `feed/planned` | Scalars | `time` | tangential feed |
//! | `feed/cap` | Scalars | `time` | stage feed cap |
//! | `piezo/{x,y,z}/demand` | Scalars | `time` | piezo force demand, N |
//! | `piezo/{x,y,z}/envelope_{min,max}` | Scalars | `time` | ±force envelope, N |
//! | `phase_plane/{final,reference}` | LineStrips2D | static | u–u̇ curves |
//! | `phase_plane/knots` | Points2D | static | knots, labelled (u, u̇) |
//! | `phase_plane/frame` | LineStrips2D + `phase_plane/ticks` Points2D | static | axes and gridline values |
//! | `phase_plane/tool` | Points2D | `time` | current (u, u̇) |
//! | `scan_history/s{k}` | LineStrips2D | static | knot u̇ after scan k (paper Fig. 2), up to `max_scan_curves` |
//! | `scan_history/current` | LineStrips2D | `scan` | knot u̇ after the current scan |
//! | `scans/traverse_time` | Scalars | `scan` | traverse time per scan (paper Table 1) |
//! | `scans/knot_ud` | BarChart | `scan` | u̇ per knot after the current scan, abscissa u |
//! | `warnings` | TextLog | `time` | warnings with level |
//!
//! The phase plane is a 2-D picture in u (horizontal, units) and u̇ (vertical, scaled so the plot
//! is twice as wide as high; gridline labels give the true u̇ in units/s).
//!
//! Axes the stage lacks (`Limits::axes[i] == None`) have no series; orders without a limit have
//! no limit lines.
//!
//! Recordings of `nanofeed simulate` ([`save_simulation`], [`SimulationData`]) have their own
//! entity paths, listed in the `simulation` module.

mod colormap;
mod data;
mod decimate;
mod error;
mod layout;
mod phase;
mod pieces;
mod recorder;
mod series;
mod simulation;
mod text;
mod toolpath;

use std::io::Write as _;
use std::path::Path;

pub use colormap::feed_colour;
pub use data::{
    AxisLimits, Level, Limits, Marker, MotionSamples, PhasePlane, Piece, PiezoSamples,
    RecordingData, Scan, ToolStrip, ToolpathData, Warning,
};
pub use decimate::{minmax_indices, stride_indices};
pub use error::VizError;
pub use pieces::pieces_along;
pub use recorder::{MotionRecorder, MotionSample};
pub use simulation::{SimulationData, encode_simulation, save_simulation};
pub use toolpath::tool_state_colour;

/// Application id under which the viewer groups nanofeed recordings (and their blueprint).
pub const APPLICATION_ID: &str = "nanofeed";

/// How much a recording holds.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingOptions {
    /// Point budget per logged series (time series, tool trace, phase curves, path polyline).
    pub max_points: usize,
    /// Most scans drawn as overlaid curves in `scan_history` (first and last always included).
    pub max_scan_curves: usize,
}

impl Default for RecordingOptions {
    fn default() -> Self {
        Self {
            max_points: 20_000,
            max_scan_curves: 12,
        }
    }
}

/// Writes `data` as a Rerun recording to `path`, atomically (see the crate docs).
pub fn save(data: &RecordingData, path: &Path, options: &RecordingOptions) -> Result<(), VizError> {
    // Created first so an unwritable directory fails before any encoding work.
    let tmp = temp_beside(path)?;
    let bytes = encode(data, options)?;
    persist(tmp, path, &bytes)
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> VizError + '_ {
    move |source| VizError::Io {
        path: path.to_owned(),
        source,
    }
}

/// A temporary file in the directory of `path`.
pub(crate) fn temp_beside(path: &Path) -> Result<tempfile::NamedTempFile, VizError> {
    let dir = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    tempfile::Builder::new()
        .prefix(".nanofeed-")
        .suffix(".rrd.tmp")
        .tempfile_in(dir)
        .map_err(io_error(path))
}

/// Writes `bytes` to `tmp`, syncs it and renames it over `path`.
pub(crate) fn persist(
    mut tmp: tempfile::NamedTempFile,
    path: &Path,
    bytes: &[u8],
) -> Result<(), VizError> {
    tmp.write_all(bytes).map_err(io_error(path))?;
    tmp.as_file().sync_all().map_err(io_error(path))?;
    // Temporary files are created owner-only; a recording is an ordinary file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .map_err(io_error(path))?;
    }
    tmp.persist(path).map_err(|err| io_error(path)(err.error))?;
    Ok(())
}

/// Encodes `data` as the complete bytes of an `.rrd` file (blueprint, data, footer).
///
/// For callers with their own atomic writer; [`save`] uses it.
pub fn encode(data: &RecordingData, options: &RecordingOptions) -> Result<Vec<u8>, VizError> {
    let (rec, storage) = rerun::RecordingStreamBuilder::new(APPLICATION_ID)
        // Ignore a `RERUN=off` in the environment: the user asked for this file.
        .enabled(true)
        .recording_name(data.title.clone())
        .with_blueprint(layout::blueprint(data))
        .memory()?;
    // Wall-clock log times would make every file differ and clutter the timeline list.
    rec.set_log_time_enabled(false);
    log_all(&rec, data, options)?;
    finish(rec, storage)
}

/// The complete recording: the memory sink holds everything once the batcher is flushed;
/// encoding finishes the stream (end marker and footer) before the bytes are returned.
pub(crate) fn finish(
    rec: rerun::RecordingStream,
    storage: rerun::sink::MemorySinkStorage,
) -> Result<Vec<u8>, VizError> {
    rec.flush_blocking()
        .map_err(|err| VizError::Rerun(err.to_string()))?;
    let bytes = storage
        .drain_as_bytes()
        .map_err(|err| VizError::Rerun(err.to_string()))?;
    rec.disconnect();
    Ok(bytes)
}

/// Logs every part; each part checks its own columns, so a bad column fails mid-way.
fn log_all(
    rec: &rerun::RecordingStream,
    data: &RecordingData,
    options: &RecordingOptions,
) -> Result<(), VizError> {
    text::log_summary(rec, data)?;
    toolpath::log(rec, data, options)?;
    series::log(rec, data, options)?;
    phase::log(rec, data, options)?;
    text::log_warnings(rec, &data.warnings)?;
    Ok(())
}
