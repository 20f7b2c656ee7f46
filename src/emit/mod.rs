//! Setpoint files: one row per servo sample, t = k·T, in seconds and the stage's length unit.
//!
//! - `columns`: which quantities a row holds (`t,x,y,z` always first, then optional
//!   `vx,vy,vz,ax,ay,az,jx,jy,jz,feed,u,line`) and how a row is computed from the trajectory
//!   (x = P(u), v = P'u̇, a = P''u̇² + P'ü, j = P'''u̇³ + 3P''u̇ü + P'u⃛).
//! - `csv`: text, header line then shortest round-trip numbers (`ryu`).
//! - [`bin`]: little-endian f64 frames behind a small header, and its reader.
//! - `stream`: the streaming emission loop (bounded memory, interruptible) and its summary.
//! - [`atomic`]: output to a temporary file beside the target, renamed on success.
//! - [`interrupt`]: SIGINT/SIGTERM → a flag the emission loop checks.
//! - [`report`]: the stable JSON report of `nanofeed plan --report`.

pub mod atomic;
pub mod bin;
pub(crate) mod columns;
pub(crate) mod csv;
pub mod interrupt;
pub mod report;
pub(crate) mod stream;

pub use columns::Column;
pub use stream::{Emission, EmitError, EmitSummary, emit, emit_streamed};

/// Output format of a setpoint file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// Text: header `t,x,y,z[,…]`, one row per sample.
    #[default]
    Csv,
    /// Binary: documented header, then little-endian f64 frames (see [`bin`]).
    Bin,
}

/// Receives a setpoint stream: header once, rows, then `finish`.
pub trait RowSink {
    /// `count` is the number of rows that will follow (0 when unknown).
    fn header(&mut self, columns: &[Column], period_s: f64, count: u64) -> std::io::Result<()>;
    /// One row: the values in header column order.
    fn row(&mut self, values: &[f64]) -> std::io::Result<()>;
    /// Flushes everything written so far.
    fn finish(&mut self) -> std::io::Result<()>;
}

/// A sink of the given format over any writer.
pub fn sink<'a, W: std::io::Write + 'a>(format: Format, out: W) -> Box<dyn RowSink + 'a> {
    match format {
        Format::Csv => Box::new(csv::CsvWriter::new(out)),
        Format::Bin => Box::new(bin::BinWriter::new(out)),
    }
}
