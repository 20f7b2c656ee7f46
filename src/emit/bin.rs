//! Binary setpoints for real-time controllers, version 1. All integers and floats are
//! little-endian:
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `NFSETPT\0` |
//! | 8 | 4 | u32 version (= 1) |
//! | 12 | 4 | u32 column count C |
//! | 16 | 8 | f64 sample period T (s) |
//! | 24 | 8 | u64 sample count N (0 = unknown: read frames until the end) |
//! | 32 | 4 | u32 byte length L of the column names |
//! | 36 | L | column names, UTF-8, comma-separated (`t,x,y,z,…`) |
//! | 36 + L | P | zero padding so that the frames start at a multiple of 8 |
//! | … | 8·C each | frames: C f64 values in column order |
//!
//! The output columns are f64 frames like the rest: `tool` and `dout<n>` hold exactly 0.0
//! or 1.0, `power` a value in [0, 1], `aout<n>` the programmed analog value (see
//! `emit::columns`).
//!
//! [`read`] opens such a stream and yields frames one at a time (bounded memory).

use super::RowSink;
use super::columns::Column;
use std::io::{self, Read, Write};

/// First 8 bytes of every binary setpoint file.
pub const MAGIC: [u8; 8] = *b"NFSETPT\0";
/// The format version this build writes and reads.
pub const VERSION: u32 = 1;
/// Bytes collected before one write to the underlying writer.
const FLUSH_BYTES: usize = 1 << 16;
/// Bytes of the header before the column names.
pub const FIXED_HEADER_BYTES: usize = 36;
/// Column names longer than this are not a setpoint header (guards against garbage).
const MAX_NAMES_BYTES: u32 = 1 << 16;

pub(crate) struct BinWriter<W: Write> {
    out: W,
    buf: Vec<u8>,
}

impl<W: Write> BinWriter<W> {
    pub(crate) fn new(out: W) -> Self {
        BinWriter {
            out,
            buf: Vec::with_capacity(FLUSH_BYTES + 1024),
        }
    }

    /// The underlying writer (the tests read the bytes back).
    #[cfg(test)]
    pub(crate) fn into_inner(self) -> W {
        self.out
    }
}

/// Byte offset of the sample count N in the header.
pub const COUNT_OFFSET: u64 = 24;

/// Writes the sample count into the header of a file written with N = 0 ("unknown"), and
/// leaves the file positioned at its end.
pub fn set_count<F: Write + io::Seek>(file: &mut F, count: u64) -> io::Result<()> {
    file.seek(io::SeekFrom::Start(COUNT_OFFSET))?;
    file.write_all(&count.to_le_bytes())?;
    file.seek(io::SeekFrom::End(0))?;
    Ok(())
}

/// The header bytes for the given columns, period and count.
pub fn header_bytes(names: &[&str], period_s: f64, count: u64) -> Vec<u8> {
    let joined = names.join(",");
    let mut h = Vec::with_capacity(64 + joined.len());
    h.extend_from_slice(&MAGIC);
    h.extend_from_slice(&VERSION.to_le_bytes());
    h.extend_from_slice(&(names.len() as u32).to_le_bytes());
    h.extend_from_slice(&period_s.to_le_bytes());
    h.extend_from_slice(&count.to_le_bytes());
    h.extend_from_slice(&(joined.len() as u32).to_le_bytes());
    h.extend_from_slice(joined.as_bytes());
    while h.len() % 8 != 0 {
        h.push(0);
    }
    h
}

impl<W: Write> RowSink for BinWriter<W> {
    fn header(&mut self, columns: &[Column], period_s: f64, count: u64) -> io::Result<()> {
        let names: Vec<_> = columns.iter().map(|c| c.name()).collect();
        let names: Vec<&str> = names.iter().map(|n| n.as_ref()).collect();
        self.buf
            .extend_from_slice(&header_bytes(&names, period_s, count));
        Ok(())
    }

    fn row(&mut self, values: &[f64]) -> io::Result<()> {
        for v in values {
            self.buf.extend_from_slice(&v.to_le_bytes());
        }
        if self.buf.len() >= FLUSH_BYTES {
            self.out.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    fn finish(&mut self) -> io::Result<()> {
        self.out.write_all(&self.buf)?;
        self.buf.clear();
        self.out.flush()
    }
}

/// What is wrong with a binary setpoint stream.
#[derive(Debug, thiserror::Error)]
pub enum BinError {
    /// The first 8 bytes are not [`MAGIC`].
    #[error("not a nanofeed binary setpoint file (bad magic)")]
    BadMagic,
    /// A version other than [`VERSION`].
    #[error("unsupported binary setpoint version {0} (this build reads version {VERSION})")]
    Version(u32),
    /// The header is inconsistent (column count, names, period).
    #[error("header: {0}")]
    Header(String),
    /// The stream ends inside a frame.
    #[error("truncated frame {frame}: {bytes} of {frame_bytes} bytes")]
    Truncated {
        /// Index of the truncated frame (from 0).
        frame: u64,
        /// Bytes of it present.
        bytes: usize,
        /// Bytes of a whole frame (8 × columns).
        frame_bytes: usize,
    },
    /// The header announces N > 0 samples and the file holds another number.
    #[error("header announces {announced} samples, the file holds {found}")]
    CountMismatch {
        /// Sample count N in the header.
        announced: u64,
        /// Frames actually read.
        found: u64,
    },
    /// The underlying reader failed.
    #[error("reading binary setpoints: {0}")]
    Io(#[from] io::Error),
}

/// The decoded header.
#[derive(Debug, Clone, PartialEq)]
pub struct BinHeader {
    /// Format version (1).
    pub version: u32,
    /// Column names in frame order (`t,x,y,z,…`).
    pub columns: Vec<String>,
    /// Sample period T (s).
    pub period_s: f64,
    /// 0 when unknown.
    pub count: u64,
}

/// A frame-by-frame reader.
pub struct BinReader<R: Read> {
    input: R,
    /// The header, decoded when the reader was opened.
    pub header: BinHeader,
    frames_read: u64,
    bytes: Vec<u8>,
}

/// Opens a binary setpoint stream and decodes its header.
pub fn read<R: Read>(mut input: R) -> Result<BinReader<R>, BinError> {
    let mut fixed = [0u8; FIXED_HEADER_BYTES];
    read_header_part(&mut input, &mut fixed)?;
    if fixed[..8] != MAGIC {
        return Err(BinError::BadMagic);
    }
    let u32_at = |o: usize| u32::from_le_bytes(fixed[o..o + 4].try_into().expect("4 bytes"));
    let version = u32_at(8);
    if version != VERSION {
        return Err(BinError::Version(version));
    }
    let ncols = u32_at(12) as usize;
    let period_s = f64::from_le_bytes(fixed[16..24].try_into().expect("8 bytes"));
    let count = u64::from_le_bytes(fixed[24..32].try_into().expect("8 bytes"));
    let names_len = u32_at(32);
    if names_len > MAX_NAMES_BYTES {
        return Err(BinError::Header(format!(
            "column names of {names_len} bytes"
        )));
    }
    let padded = (FIXED_HEADER_BYTES + names_len as usize).next_multiple_of(8) - FIXED_HEADER_BYTES;
    let mut names = vec![0u8; padded];
    read_header_part(&mut input, &mut names)?;
    // The padding is zero: anything else is not a file this format wrote (a wrong name
    // length, a corrupted header).
    if let Some(k) = names[names_len as usize..].iter().position(|&b| b != 0) {
        let at = FIXED_HEADER_BYTES + names_len as usize + k;
        return Err(BinError::Header(format!(
            "padding byte at offset {at} is {:#04x}, expected 0 (the {padded}-byte names \
             field holds {names_len} bytes of names, then zeros)",
            names[names_len as usize + k]
        )));
    }
    let text = std::str::from_utf8(&names[..names_len as usize])
        .map_err(|_| BinError::Header("column names are not UTF-8".into()))?;
    let columns: Vec<String> = text.split(',').map(str::to_string).collect();
    if columns.len() != ncols || ncols == 0 {
        return Err(BinError::Header(format!(
            "{ncols} columns announced, {} names given",
            columns.len()
        )));
    }
    Ok(BinReader {
        input,
        header: BinHeader {
            version,
            columns,
            period_s,
            count,
        },
        frames_read: 0,
        bytes: vec![0u8; 8 * ncols],
    })
}

fn read_header_part(input: &mut impl Read, buf: &mut [u8]) -> Result<(), BinError> {
    input.read_exact(buf).map_err(|e| match e.kind() {
        io::ErrorKind::UnexpectedEof => BinError::Header("file ends inside the header".into()),
        _ => BinError::Io(e),
    })
}

impl<R: Read> BinReader<R> {
    /// Reads the next frame into `out` (length = column count); `Ok(false)` at the end.
    pub fn next_frame(&mut self, out: &mut [f64]) -> Result<bool, BinError> {
        let frame_bytes = self.bytes.len();
        let mut filled = 0;
        while filled < frame_bytes {
            match self.input.read(&mut self.bytes[filled..]) {
                Ok(0) => break,
                Ok(n) => filled += n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e.into()),
            }
        }
        if filled == 0 {
            let announced = self.header.count;
            if announced != 0 && announced != self.frames_read {
                return Err(BinError::CountMismatch {
                    announced,
                    found: self.frames_read,
                });
            }
            return Ok(false);
        }
        if filled < frame_bytes {
            return Err(BinError::Truncated {
                frame: self.frames_read,
                bytes: filled,
                frame_bytes,
            });
        }
        for (slot, chunk) in out.iter_mut().zip(self.bytes.chunks_exact(8)) {
            *slot = f64::from_le_bytes(chunk.try_into().expect("8 bytes"));
        }
        self.frames_read += 1;
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_then_read_back() {
        let mut w = BinWriter::new(Vec::new());
        let cols = [Column::T, Column::X, Column::Y, Column::Z, Column::Feed];
        w.header(&cols, 5e-5, 3).unwrap();
        let rows = [
            [0.0, 1.0, 2.0, 3.0, 0.0],
            [5e-5, 1.5, 2.5, -3.0, 7.0],
            [1e-4, 0.1, 0.2, 0.3, 0.0],
        ];
        for r in &rows {
            w.row(r).unwrap();
        }
        w.finish().unwrap();
        let bytes = w.into_inner();
        assert_eq!(&bytes[..8], b"NFSETPT\0");
        let mut r = read(bytes.as_slice()).unwrap();
        assert_eq!(r.header.columns, ["t", "x", "y", "z", "feed"]);
        assert_eq!((r.header.period_s, r.header.count), (5e-5, 3));
        let mut frame = [0.0; 5];
        for want in &rows {
            assert!(r.next_frame(&mut frame).unwrap());
            assert_eq!(&frame, want);
        }
        assert!(!r.next_frame(&mut frame).unwrap());
    }

    #[test]
    fn a_count_set_afterwards_is_read_back() {
        let mut file = std::io::Cursor::new(Vec::new());
        let mut w = BinWriter::new(&mut file);
        w.header(&[Column::T, Column::X], 1e-3, 0).unwrap();
        for k in 0..3 {
            w.row(&[k as f64, 2.0 * k as f64]).unwrap();
        }
        w.finish().unwrap();
        set_count(&mut file, 3).unwrap();
        assert_eq!(
            file.position(),
            file.get_ref().len() as u64,
            "left at the end"
        );
        let mut r = read(file.get_ref().as_slice()).unwrap();
        assert_eq!(r.header.count, 3);
        let mut frame = [0.0; 2];
        for k in 0..3 {
            assert!(r.next_frame(&mut frame).unwrap());
            assert_eq!(frame, [k as f64, 2.0 * k as f64]);
        }
        assert!(!r.next_frame(&mut frame).unwrap());
    }

    #[test]
    fn truncation_and_count_are_detected() {
        let mut bytes = header_bytes(&["t", "x"], 1e-3, 2);
        bytes.extend_from_slice(&1.0f64.to_le_bytes());
        bytes.extend_from_slice(&2.0f64.to_le_bytes());
        let mut frame = [0.0; 2];
        let mut short = bytes.clone();
        short.extend_from_slice(&[0u8; 5]);
        let mut r = read(short.as_slice()).unwrap();
        assert!(r.next_frame(&mut frame).unwrap());
        assert!(matches!(
            r.next_frame(&mut frame),
            Err(BinError::Truncated { .. })
        ));
        let mut r = read(bytes.as_slice()).unwrap();
        assert!(r.next_frame(&mut frame).unwrap());
        assert!(matches!(
            r.next_frame(&mut frame),
            Err(BinError::CountMismatch { .. })
        ));
        assert!(matches!(
            read(&b"t,x,y,z\n0,0,0,0\n"[..]),
            Err(BinError::BadMagic) | Err(BinError::Header(_))
        ));
    }
}
