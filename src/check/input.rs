//! Reading setpoints for the check: CSV or binary, detected from the first bytes (the binary
//! magic `NFSETPT\0`, see [`crate::emit::bin`]). Only the columns `t,x,y,z` are used; of the
//! others the tool's output columns are checked to be well formed (`tool` and `dout<n>` 0 or
//! 1, `power` in [0, 1], `aout<n>` finite) and the rest skipped. Rows stream one at a time.

use super::CheckError;
use crate::diag::Diagnostic;
use crate::emit::bin::{self, BinReader};
use std::io::BufRead;

/// One sample as the check sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Time (s).
    pub t: f64,
    /// Position x, y, z (stage units).
    pub x: [f64; 3],
}

/// A stream of rows.
pub trait RowSource {
    /// The next row, `None` at the end.
    fn next_row(&mut self) -> Result<Option<Row>, CheckError>;
    /// Sample period announced by the file itself (binary header), if any.
    fn announced_period_s(&self) -> Option<f64> {
        None
    }
    /// Format name for reports: `"csv"` or `"bin"`.
    fn format(&self) -> &'static str;
    /// The 1-based line of the file that held the last row read (text formats only).
    fn line(&self) -> Option<usize> {
        None
    }
    /// The names of the file's output columns (`tool`, `power`, `dout<n>`, `aout<n>`), in the
    /// order of [`RowSource::output_values`].
    fn output_columns(&self) -> Vec<String> {
        Vec::new()
    }
    /// The output columns' values of the row [`RowSource::next_row`] returned last.
    fn output_values(&self) -> &[f64] {
        &[]
    }
    /// An error about `column` of the row [`RowSource::next_row`] returned last, the
    /// `sample`-th (from 0), located as the format allows: file:line:col with the source line
    /// for CSV, the sample and the value's byte offset for binary.
    fn row_error(&self, sample: u64, column: Column, message: String, label: &str) -> CheckError {
        let _ = (column, label);
        CheckError::AtSample {
            name: self.format().to_string(),
            sample,
            byte_offset: None,
            message,
        }
    }
}

/// A column the readers use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    /// Time.
    T,
    /// A position axis (0 = x, 1 = y, 2 = z).
    Axis(usize),
}

impl Column {
    /// Index into the `[t, x, y, z]` order of the readers.
    fn slot(self) -> usize {
        match self {
            Column::T => 0,
            Column::Axis(k) => 1 + k,
        }
    }
}

/// What an output column may hold.
#[derive(Debug, Clone, Copy, PartialEq)]
enum OutputRule {
    /// `tool`, `dout<n>`: exactly 0 or 1.
    Digital,
    /// `power`: in [0, 1].
    Unit,
    /// `aout<n>`: any finite number.
    Finite,
}

impl OutputRule {
    fn of(name: &str) -> Option<OutputRule> {
        match crate::emit::Column::from_name(name)? {
            crate::emit::Column::Tool | crate::emit::Column::Dout(_) => Some(OutputRule::Digital),
            crate::emit::Column::Power => Some(OutputRule::Unit),
            crate::emit::Column::Aout(_) => Some(OutputRule::Finite),
            _ => None,
        }
    }

    /// Why `v` is not a well-formed value of column `name`, if it is not.
    fn problem(self, name: &str, v: f64) -> Option<String> {
        let ok = match self {
            OutputRule::Digital => v == 0.0 || v == 1.0,
            OutputRule::Unit => (0.0..=1.0).contains(&v),
            OutputRule::Finite => v.is_finite(),
        };
        let want = match self {
            OutputRule::Digital => "0 or 1",
            OutputRule::Unit => "a number in [0, 1]",
            OutputRule::Finite => "a finite number",
        };
        (!ok).then(|| format!("`{name}` must be {want}, got {v}"))
    }
}

/// The output columns among `names`: (index, rule, name).
fn output_columns<S: AsRef<str>>(names: &[S]) -> Vec<(usize, OutputRule, String)> {
    names
        .iter()
        .enumerate()
        .filter_map(|(i, n)| OutputRule::of(n.as_ref()).map(|r| (i, r, n.as_ref().to_string())))
        .collect()
}

/// Opens `input` (named `name` in errors) as CSV or binary.
pub fn open<'a>(
    name: &str,
    mut input: Box<dyn BufRead + 'a>,
) -> Result<Box<dyn RowSource + 'a>, CheckError> {
    let head = input
        .fill_buf()
        .map_err(|e| CheckError::Io(name.to_string(), e))?;
    if head.starts_with(&bin::MAGIC) {
        let reader = bin::read(input).map_err(|e| CheckError::Binary(name.to_string(), e))?;
        return Ok(Box::new(BinSource::new(name, reader)?));
    }
    Ok(Box::new(CsvSource::new(name, input)?))
}

struct BinSource<'a> {
    name: String,
    reader: BinReader<Box<dyn BufRead + 'a>>,
    index: [usize; 4],
    frame: Vec<f64>,
    /// Frames read so far.
    frames: u64,
    outputs: Vec<(usize, OutputRule, String)>,
    output_values: Vec<f64>,
}

impl<'a> BinSource<'a> {
    fn new(name: &str, reader: BinReader<Box<dyn BufRead + 'a>>) -> Result<Self, CheckError> {
        let cols = &reader.header.columns;
        let mut index = [0; 4];
        for (slot, want) in index.iter_mut().zip(["t", "x", "y", "z"]) {
            *slot = cols.iter().position(|c| c == want).ok_or_else(|| {
                CheckError::Binary(
                    name.to_string(),
                    bin::BinError::Header(format!("no `{want}` column")),
                )
            })?;
        }
        let period_s = reader.header.period_s;
        if !(period_s.is_finite() && period_s > 0.0) {
            return Err(CheckError::BadPeriod {
                name: name.to_string(),
                period_s,
            });
        }
        let frame = vec![0.0; cols.len()];
        let outputs = output_columns(cols);
        Ok(BinSource {
            name: name.to_string(),
            reader,
            index,
            frame,
            frames: 0,
            output_values: vec![0.0; outputs.len()],
            outputs,
        })
    }
}

impl BinSource<'_> {
    /// Byte offset in the file of column `index` of frame `sample`.
    fn value_offset(&self, sample: u64, index: usize) -> u64 {
        let columns = &self.reader.header.columns;
        let names_len = columns.iter().map(String::len).sum::<usize>() + columns.len() - 1;
        let header = (bin::FIXED_HEADER_BYTES + names_len).next_multiple_of(8) as u64;
        let frame = 8 * columns.len() as u64;
        header + sample * frame + 8 * index as u64
    }
}

impl RowSource for BinSource<'_> {
    fn next_row(&mut self) -> Result<Option<Row>, CheckError> {
        let more = self
            .reader
            .next_frame(&mut self.frame)
            .map_err(|e| CheckError::Binary(self.name.clone(), e))?;
        if !more {
            return Ok(None);
        }
        let values = self.index.map(|i| self.frame[i]);
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(CheckError::NonFinite {
                name: self.name.clone(),
                frame: self.frames,
                column: ["t", "x", "y", "z"][k],
                value: values[k],
            });
        }
        for (j, (i, rule, column)) in self.outputs.iter().enumerate() {
            self.output_values[j] = self.frame[*i];
            if let Some(message) = rule.problem(column, self.frame[*i]) {
                return Err(CheckError::AtSample {
                    name: self.name.clone(),
                    sample: self.frames,
                    byte_offset: Some(self.value_offset(self.frames, *i)),
                    message,
                });
            }
        }
        self.frames += 1;
        let [t, x, y, z] = values;
        Ok(Some(Row { t, x: [x, y, z] }))
    }
    fn announced_period_s(&self) -> Option<f64> {
        Some(self.reader.header.period_s)
    }
    fn output_columns(&self) -> Vec<String> {
        self.outputs.iter().map(|o| o.2.clone()).collect()
    }
    fn output_values(&self) -> &[f64] {
        &self.output_values
    }
    fn format(&self) -> &'static str {
        "bin"
    }
    fn row_error(&self, sample: u64, column: Column, message: String, _label: &str) -> CheckError {
        CheckError::AtSample {
            name: self.name.clone(),
            sample,
            byte_offset: Some(self.value_offset(sample, self.index[column.slot()])),
            message,
        }
    }
}

struct CsvSource<'a> {
    name: String,
    input: Box<dyn BufRead + 'a>,
    line_no: usize,
    line: String,
    width: usize,
    index: [usize; 4],
    outputs: Vec<(usize, OutputRule, String)>,
    output_values: Vec<f64>,
}

impl<'a> CsvSource<'a> {
    fn new(name: &str, mut input: Box<dyn BufRead + 'a>) -> Result<Self, CheckError> {
        let mut line = String::new();
        input
            .read_line(&mut line)
            .map_err(|e| CheckError::Io(name.to_string(), e))?;
        let header = line.trim_end_matches(['\n', '\r']).to_string();
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let mut index = [0; 4];
        for (slot, want) in index.iter_mut().zip(["t", "x", "y", "z"]) {
            *slot = names.iter().position(|n| *n == want).ok_or_else(|| {
                CheckError::Malformed(Box::new(located(
                    name,
                    1,
                    &header,
                    0,
                    header.len(),
                    format!("the header has no `{want}` column"),
                    "expected a header like `t,x,y,z`",
                )))
            })?;
        }
        let outputs = output_columns(&names);
        Ok(CsvSource {
            name: name.to_string(),
            input,
            line_no: 1,
            line,
            width: names.len(),
            index,
            output_values: vec![0.0; outputs.len()],
            outputs,
        })
    }

    fn error(&self, offset: usize, len: usize, message: String, label: &str) -> CheckError {
        let text = self.line.trim_end_matches(['\n', '\r']);
        CheckError::Malformed(Box::new(located(
            &self.name,
            self.line_no,
            text,
            offset,
            len,
            message,
            label,
        )))
    }
}

/// A diagnostic on line `line_no` of a streamed file (only that line is kept).
fn located(
    file: &str,
    line_no: usize,
    text: &str,
    offset: usize,
    len: usize,
    message: String,
    label: &str,
) -> Diagnostic {
    let mut d = Diagnostic::at_offset(file, text, offset, len, message, label);
    d.location.line = line_no;
    d
}

impl RowSource for CsvSource<'_> {
    fn next_row(&mut self) -> Result<Option<Row>, CheckError> {
        loop {
            self.line.clear();
            let n = self
                .input
                .read_line(&mut self.line)
                .map_err(|e| CheckError::Io(self.name.clone(), e))?;
            if n == 0 {
                return Ok(None);
            }
            self.line_no += 1;
            if !self.line.trim().is_empty() {
                break;
            }
        }
        let text = self.line.trim_end_matches(['\n', '\r']);
        let mut values = [f64::NAN; 4];
        let mut fields = 0;
        let mut offset = 0;
        for (i, field) in text.split(',').enumerate() {
            fields = i + 1;
            if let Some(slot) = self.index.iter().position(|&c| c == i) {
                let trimmed = field.trim();
                let lead = field.len() - field.trim_start().len();
                match trimmed.parse::<f64>() {
                    Ok(v) if v.is_finite() => values[slot] = v,
                    _ => {
                        return Err(self.error(
                            offset + lead,
                            trimmed.len(),
                            format!("`{trimmed}` is not a finite number"),
                            "expected a number",
                        ));
                    }
                }
            }
            if let Some(j) = self.outputs.iter().position(|o| o.0 == i) {
                let (_, rule, column) = &self.outputs[j];
                let trimmed = field.trim();
                let lead = field.len() - field.trim_start().len();
                let problem = match trimmed.parse::<f64>() {
                    Ok(v) => {
                        self.output_values[j] = v;
                        rule.problem(column, v)
                    }
                    Err(_) => Some(format!("`{trimmed}` is not a number")),
                };
                if let Some(message) = problem {
                    return Err(self.error(
                        offset + lead,
                        trimmed.len(),
                        message,
                        "malformed output value",
                    ));
                }
            }
            offset += field.len() + 1;
        }
        if fields != self.width {
            return Err(self.error(
                text.len(),
                0,
                format!("{fields} fields, the header has {}", self.width),
                "row length differs from the header",
            ));
        }
        let [t, x, y, z] = values;
        Ok(Some(Row { t, x: [x, y, z] }))
    }
    fn format(&self) -> &'static str {
        "csv"
    }
    fn output_columns(&self) -> Vec<String> {
        self.outputs.iter().map(|o| o.2.clone()).collect()
    }
    fn output_values(&self) -> &[f64] {
        &self.output_values
    }
    fn line(&self) -> Option<usize> {
        Some(self.line_no)
    }
    fn row_error(&self, sample: u64, column: Column, message: String, label: &str) -> CheckError {
        let message = format!("sample {sample}: {message}");
        let text = self.line.trim_end_matches(['\n', '\r']);
        let wanted = self.index[column.slot()];
        let mut offset = 0;
        for (i, field) in text.split(',').enumerate() {
            if i == wanted {
                let lead = field.len() - field.trim_start().len();
                return self.error(offset + lead, field.trim().len(), message, label);
            }
            offset += field.len() + 1;
        }
        self.error(0, text.len(), message, label)
    }
}
