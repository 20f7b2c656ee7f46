//! Records → points: an optional header row of column names, then rows of numbers.
//!
//! Without a header a row is `x y` or `x y z`, and every row has the first row's count (a
//! missing z is 0). With a header (the first record whose fields are all column names) the
//! columns named x, y and optionally z (any case) are the coordinates, other columns are
//! ignored (labels, indices, …), and every row has the header's field count.

use super::Problem;
use super::grammar::{is_column_name, number_value};
use super::syntax::Field;
use nalgebra::Vector3;

/// Coordinates beyond this magnitude (program units) are rejected: they cannot be a
/// nanopositioning path and would overflow the spline's arithmetic.
pub(crate) const MAX_COORDINATE: f64 = 1e12;

/// A point as written, with where it came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SourcePoint<'a> {
    pub(crate) p: Vector3<f64>,
    pub(crate) line: usize,
    /// The record's text (for locating messages about the point).
    pub(crate) text: &'a str,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// Nothing read yet.
    Unknown,
    /// Header seen: field indices of x, y, z and the field count.
    Named {
        x: usize,
        y: usize,
        z: Option<usize>,
        count: usize,
    },
    /// Plain rows of `count` (2 or 3) numbers.
    Bare { count: usize },
}

/// Reads records one at a time.
#[derive(Debug)]
pub(crate) struct TableReader<'a> {
    layout: Layout,
    pub(crate) points: Vec<SourcePoint<'a>>,
}

impl Default for TableReader<'_> {
    fn default() -> Self {
        TableReader {
            layout: Layout::Unknown,
            points: Vec::new(),
        }
    }
}

fn all_names(fields: &[Field]) -> bool {
    fields.iter().all(|f| is_column_name(f.value.trim()))
}

impl<'a> TableReader<'a> {
    /// True once a header or a point has been read (directives are no longer allowed).
    pub(crate) fn started(&self) -> bool {
        self.layout != Layout::Unknown
    }

    /// Takes one record on source line `line` whose text is `text` (end of text used to
    /// locate "missing field" messages).
    pub(crate) fn record(
        &mut self,
        fields: &[Field<'a>],
        line: usize,
        text: &'a str,
    ) -> Result<(), Problem<'a>> {
        let end = &text[text.len()..];
        match self.layout {
            Layout::Unknown if all_names(fields) => {
                self.layout = header(fields)?;
                return Ok(());
            }
            Layout::Unknown => {
                if !(2..=3).contains(&fields.len()) {
                    return Err(Problem::new(
                        fields.get(3).map_or(text, |f| f.raw),
                        format!(
                            "a point has 2 or 3 coordinates (x y [z]), found {}",
                            fields.len()
                        ),
                        "expected `x y` or `x y z`".to_string(),
                    ));
                }
                self.layout = Layout::Bare {
                    count: fields.len(),
                };
            }
            Layout::Bare { .. } if all_names(fields) => {
                return Err(Problem::new(
                    text,
                    "a header row of column names must come before the first point",
                    "column names after the data",
                ));
            }
            _ => {}
        }
        let (x, y, z, count, what) = match self.layout {
            Layout::Named { x, y, z, count } => (x, y, z, count, "the header has"),
            Layout::Bare { count } => (
                0,
                1,
                (count == 3).then_some(2),
                count,
                "the first point has",
            ),
            Layout::Unknown => unreachable!("layout set above"),
        };
        if fields.len() != count {
            let at = fields.get(count).map_or(end, |f| f.raw);
            return Err(Problem::new(
                at,
                format!(
                    "wrong column count: this row has {}, {what} {count}",
                    fields.len()
                ),
                if fields.len() > count {
                    "unexpected extra field"
                } else {
                    "missing field"
                }
                .to_string(),
            ));
        }
        let coordinate = |i: Option<usize>| i.map_or(Ok(0.0), |i| coordinate(&fields[i]));
        let p = Vector3::new(coordinate(Some(x))?, coordinate(Some(y))?, coordinate(z)?);
        self.points.push(SourcePoint { p, line, text });
        Ok(())
    }
}

fn coordinate<'a>(f: &Field<'a>) -> Result<f64, Problem<'a>> {
    match number_value(f.value) {
        Ok(v) if v.abs() <= MAX_COORDINATE => Ok(v),
        Ok(_) => Err(Problem::new(
            f.raw,
            format!("coordinate `{}` out of range", f.value),
            format!("expected a magnitude of at most {MAX_COORDINATE:e}"),
        )),
        Err(why) => Err(Problem::new(
            f.raw,
            format!("{why} `{}`", f.value),
            "expected a number such as 12, -0.5 or 1.5e-3".to_string(),
        )),
    }
}

/// The header row's layout: columns x, y (required) and z (optional), names unique.
fn header<'a>(fields: &[Field<'a>]) -> Result<Layout, Problem<'a>> {
    let names: Vec<String> = fields
        .iter()
        .map(|f| f.value.trim().to_ascii_lowercase())
        .collect();
    for (i, name) in names.iter().enumerate() {
        if let Some(first) = names[..i].iter().position(|n| n == name) {
            return Err(Problem::new(
                fields[i].raw,
                format!("column `{}` named twice in the header", fields[i].value),
                format!("same name as column {}", first + 1),
            ));
        }
    }
    let find = |n: &str| names.iter().position(|m| m == n);
    match (find("x"), find("y")) {
        (Some(x), Some(y)) => Ok(Layout::Named {
            x,
            y,
            z: find("z"),
            count: fields.len(),
        }),
        _ => Err(Problem::new(
            fields[0].raw,
            "a header row must name columns `x` and `y`",
            "header without an `x` or `y` column".to_string(),
        )),
    }
}
