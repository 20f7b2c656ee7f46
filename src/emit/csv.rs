//! CSV setpoints: a header line `t,x,y,z[,…]`, then one line per sample, values separated by
//! `,`, lines ended by `\n`. Numbers are the shortest decimal strings that read back to the
//! same f64 (`ryu`; e.g. `0.00005`, `1.25e-7`, `42.0`), so finite differences of the file
//! reproduce the planned values bit for bit; the `line` column is written as an integer.

use super::RowSink;
use super::columns::Column;
use std::io::{self, Write};

/// Bytes collected before one write to the underlying writer.
const FLUSH_BYTES: usize = 1 << 16;

pub(crate) struct CsvWriter<W: Write> {
    out: W,
    buf: Vec<u8>,
    integer: Vec<bool>,
    number: ryu::Buffer,
}

impl<W: Write> CsvWriter<W> {
    pub(crate) fn new(out: W) -> Self {
        CsvWriter {
            out,
            buf: Vec::with_capacity(FLUSH_BYTES + 1024),
            integer: Vec::new(),
            number: ryu::Buffer::new(),
        }
    }

    /// The underlying writer (after `finish`; the tests read the text back).
    #[cfg(test)]
    pub(crate) fn into_inner(self) -> W {
        self.out
    }

    fn spill(&mut self) -> io::Result<()> {
        self.out.write_all(&self.buf)?;
        self.buf.clear();
        Ok(())
    }
}

impl<W: Write> RowSink for CsvWriter<W> {
    fn header(&mut self, columns: &[Column], _period_s: f64, _count: u64) -> io::Result<()> {
        self.integer = columns
            .iter()
            .map(|&c| matches!(c, Column::Line | Column::Tool | Column::Dout(_)))
            .collect();
        let names: Vec<_> = columns.iter().map(|c| c.name()).collect();
        self.buf.extend_from_slice(names.join(",").as_bytes());
        self.buf.push(b'\n');
        Ok(())
    }

    fn row(&mut self, values: &[f64]) -> io::Result<()> {
        for (i, &v) in values.iter().enumerate() {
            if i > 0 {
                self.buf.push(b',');
            }
            if self.integer.get(i).copied().unwrap_or(false) && v.fract() == 0.0 {
                write!(self.buf, "{}", v as i64)?;
            } else if v.to_bits() == 0 {
                // +0.0 (held axes, absent z) is common; skip the formatter.
                self.buf.extend_from_slice(b"0.0");
            } else if v.is_finite() {
                self.buf
                    .extend_from_slice(self.number.format_finite(v).as_bytes());
            } else {
                self.buf.extend_from_slice(self.number.format(v).as_bytes());
            }
        }
        self.buf.push(b'\n');
        if self.buf.len() >= FLUSH_BYTES {
            self.spill()?;
        }
        Ok(())
    }

    fn finish(&mut self) -> io::Result<()> {
        self.spill()?;
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_shortest_round_trip_rows() {
        let mut w = CsvWriter::new(Vec::new());
        let cols = [Column::T, Column::X, Column::Y, Column::Z, Column::Line];
        w.header(&cols, 5e-5, 2).unwrap();
        w.row(&[0.0, 0.1, 1.0 / 3.0, -2.5e-9, 12.0]).unwrap();
        w.row(&[5e-5, 100.0, 0.3, 0.0, 7.0]).unwrap();
        w.finish().unwrap();
        let text = String::from_utf8(w.into_inner()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "t,x,y,z,line");
        assert_eq!(lines[2], "0.00005,100.0,0.3,0.0,7");
        let back: Vec<f64> = lines[1].split(',').map(|s| s.parse().unwrap()).collect();
        assert_eq!(back, vec![0.0, 0.1, 1.0 / 3.0, -2.5e-9, 12.0]);
    }
}
