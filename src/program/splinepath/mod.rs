//! Spline-path programs (point lists) → interpolating spline toolpath: the C4 quintic by
//! default, the paper's C2 cubic with `@degree 3`.
//!
//! The format is `grammars/splinepath.ebnf`: one point per line (`x y` or `x y z`, separated
//! by commas and/or blanks), `#` comments, blank lines, optional `@` directives before the
//! first point (`directives`), optionally a CSV header row naming the columns (`table`).
//! A plain CSV (`x,y` header, no directives) works as it is and is read in the stage's unit.
//!
//! Steps: `grammar` (nom, syntax only) → `directives` + `table` (meaning, located errors)
//! → duplicates merged → coordinates p ↦ (scale·p + offset)·k with k the unit factor to the
//! stage → the quintic or [`crate::path::spline::CubicSpline`] → pieces into the
//! [`ToolpathBuilder`] (origin: the first point; piece i carries the line of point i).
//!
//! Consecutive duplicate points (closer than `DUPLICATE_RELATIVE` of the point set's extent)
//! are merged with a warning: exports often repeat points, a repeated point carries no shape,
//! and a zero knot interval would make the spline singular.
//! A closed curve's last point may repeat its first: it is dropped silently (airfoil tables
//! list the trailing edge twice).

pub(crate) mod directives;
pub(crate) mod grammar;
pub(crate) mod syntax;
pub(crate) mod table;

use crate::diag::Diagnostic;
use crate::path::ToolpathBuilder;
use crate::path::quintic::QuinticSpline;
use crate::path::spline::{CubicSpline, EndCondition, SplineError, unit_speed_tangent};
use crate::program::{ParseOptions, ParsedProgram, ProgramKind};
use directives::{Settings, SplineDegree};
use nalgebra::Vector3;
use syntax::{Statement, offset_in};
use table::{SourcePoint, TableReader};

/// A located problem before it is rendered: `at` is a sub-slice of the source.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Problem<'a> {
    pub(crate) at: &'a str,
    pub(crate) message: String,
    pub(crate) label: String,
}

impl<'a> Problem<'a> {
    pub(crate) fn new(at: &'a str, message: impl Into<String>, label: impl Into<String>) -> Self {
        Problem {
            at,
            message: message.into(),
            label: label.into(),
        }
    }

    fn diagnostic(&self, name: &str, source: &str) -> Diagnostic {
        Diagnostic::at_offset(
            name,
            source,
            offset_in(source, self.at),
            self.at.len(),
            self.message.clone(),
            self.label.clone(),
        )
    }
}

/// Parses a spline-path program into a toolpath in the stage's unit.
pub fn parse(
    name: &str,
    source: &str,
    options: &ParseOptions,
) -> Result<ParsedProgram, Diagnostic> {
    let mut warnings = Vec::new();
    let result = read(source, options, &mut warnings);
    let warnings = warnings
        .iter()
        .map(|w| w.diagnostic(name, source))
        .collect();
    match result {
        Ok(toolpath_and_count) => {
            let (toolpath, blocks) = toolpath_and_count;
            Ok(ParsedProgram {
                toolpath,
                warnings,
                blocks,
                kind: ProgramKind::SplinePath,
            })
        }
        Err(p) => Err(p.diagnostic(name, source)),
    }
}

fn read<'a>(
    source: &'a str,
    options: &ParseOptions,
    warnings: &mut Vec<Problem<'a>>,
) -> Result<(crate::path::Toolpath, usize), Problem<'a>> {
    let lines = grammar::program(source).map_err(|e| Problem {
        at: &e.at[..e.len.min(e.at.len())],
        message: e.message,
        label: e.label.to_string(),
    })?;
    let mut settings = Settings::default();
    let mut seen = Vec::new();
    let mut ends_directive = None;
    let mut table = TableReader::default();
    for line in &lines {
        match &line.statement {
            Statement::Empty => {}
            Statement::Directive(d) if table.started() => {
                return Err(Problem::new(
                    d.text,
                    "directives must come before the first point or header row",
                    "directive after the data",
                ));
            }
            Statement::Directive(d) => {
                directives::apply(&mut settings, &mut seen, d)?;
                if d.keyword.eq_ignore_ascii_case("ends") {
                    ends_directive = Some(d.text);
                }
            }
            Statement::Record(fields) => table.record(fields, line.number, line.text)?,
        }
    }
    let ends = settings.end_condition();
    if ends == EndCondition::Periodic && !settings.closed {
        return Err(Problem::new(
            ends_directive.unwrap_or(source),
            "periodic end conditions need a closed curve",
            "add `@curve closed` or choose `natural` / `not-a-knot`",
        ));
    }
    let points = merge_duplicates(table.points, settings.closed, warnings);
    let need = if settings.closed { 3 } else { 2 };
    if points.len() < need {
        let kind = if settings.closed { "closed" } else { "open" };
        return Err(Problem::new(
            points.last().map_or(&source[source.len()..], |p| p.text),
            format!(
                "an {kind} spline path needs at least {need} distinct points, found {}",
                points.len()
            ),
            "too few points",
        ));
    }
    let factor = match (options.program_in_stage_units, settings.units) {
        (false, Some(unit)) => unit.factor_to(options.stage_unit),
        _ => 1.0,
    };
    let mut stage_points: Vec<Vector3<f64>> = points
        .iter()
        .map(|p| (p.p * settings.scale + settings.offset) * factor)
        .collect();
    let mut lines: Vec<usize> = points.iter().map(|p| p.line).collect();
    if settings.closed && ends != EndCondition::Periodic {
        stage_points.push(stage_points[0]);
        lines.push(lines[lines.len() - 1]);
    }
    let ends = stage_tangents(ends, &stage_points, &settings);
    let feed_cap = settings.feed.map_or(f64::INFINITY, |f| f * factor);
    let mut builder = ToolpathBuilder::new(options.stage_unit, stage_points[0]);
    let param = settings.parametrisation;
    let problem = |e| spline_problem(e, &points, source);
    match settings.degree {
        SplineDegree::Cubic => CubicSpline::interpolate(&stage_points, param, ends)
            .map_err(problem)?
            .push_to(&mut builder, &lines, feed_cap),
        SplineDegree::Quintic => QuinticSpline::interpolate(&stage_points, param, ends)
            .map_err(problem)?
            .push_to(&mut builder, &lines, feed_cap),
    }
    let last_line = points.last().map_or(1, |p| p.line);
    Ok((builder.finish(last_line), points.len()))
}

/// Clamped directions (program coordinates) → derivatives in the knot parameter of the stage
/// points, with the speed of the end chords; a negative `@scale` reverses directions.
fn stage_tangents(ends: EndCondition, pts: &[Vector3<f64>], settings: &Settings) -> EndCondition {
    let EndCondition::Clamped { start, end } = ends else {
        return ends;
    };
    let n = pts.len() - 1;
    let sign = settings.scale.signum();
    let param = settings.parametrisation;
    EndCondition::Clamped {
        start: unit_speed_tangent(start * sign, (pts[1] - pts[0]).norm(), param),
        end: unit_speed_tangent(end * sign, (pts[n] - pts[n - 1]).norm(), param),
    }
}

/// Points closer than this fraction of the point set's extent are the same point: a knot
/// interval that small (relative rounding of the coordinates themselves is ~1e-16) would make
/// the spline's system singular in floating point.
pub(crate) const DUPLICATE_RELATIVE: f64 = 1e-12;

/// Merges consecutive duplicates (with a warning) and a closed curve's repeated first point.
fn merge_duplicates<'a>(
    points: Vec<SourcePoint<'a>>,
    closed: bool,
    warnings: &mut Vec<Problem<'a>>,
) -> Vec<SourcePoint<'a>> {
    let extent = points
        .iter()
        .map(|p| (p.p - points[0].p).norm())
        .fold(0.0, f64::max);
    let same = |a: &SourcePoint, b: &SourcePoint| (a.p - b.p).norm() <= DUPLICATE_RELATIVE * extent;
    let mut out: Vec<SourcePoint<'a>> = Vec::with_capacity(points.len());
    for p in points {
        match out.last() {
            Some(prev) if same(prev, &p) => warnings.push(Problem::new(
                p.text,
                format!(
                    "point repeats the previous one (line {}); merged",
                    prev.line
                ),
                "duplicate point",
            )),
            _ => out.push(p),
        }
    }
    if closed && out.len() > 1 && same(&out[0], &out[out.len() - 1]) {
        out.pop();
    }
    out
}

/// A spline failure after scaling (points that coincide or overflow only in stage units).
fn spline_problem<'a>(e: SplineError, points: &[SourcePoint<'a>], source: &'a str) -> Problem<'a> {
    let at = |i: usize| points.get(i).map_or(&source[source.len()..], |p| p.text);
    match e {
        SplineError::CoincidentPoints { index, next } => Problem::new(
            at(next),
            format!("point coincides with point {} after scaling", index + 1),
            "zero distance to the previous point",
        ),
        SplineError::NotFinite { index } => Problem::new(
            at(index),
            "point is not finite after scaling",
            "coordinate out of range",
        ),
        SplineError::Singular => Problem::new(
            at(0),
            "the quintic spline cannot be solved for these points",
            "try `@degree 3`",
        ),
        SplineError::TooFewPoints { need, got } => Problem::new(
            at(got.saturating_sub(1)),
            format!("a spline path needs at least {need} distinct points, found {got}"),
            "too few points",
        ),
    }
}

/// True when the text reads as a spline path rather than G-code: its first statement is a
/// directive, a row starting with a number, or a header row naming columns x and y.
pub fn looks_like_point_list(source: &str) -> bool {
    let mut rest = source;
    while !rest.is_empty() {
        let Ok((next, (_, statement))) = grammar::line(rest) else {
            return false;
        };
        match statement {
            Statement::Empty => rest = next,
            Statement::Directive(_) => return true,
            Statement::Record(fields) => {
                let names: Vec<String> = fields
                    .iter()
                    .map(|f| f.value.trim().to_ascii_lowercase())
                    .collect();
                return grammar::number_value(fields[0].value).is_ok()
                    || (names.iter().all(|n| grammar::is_column_name(n))
                        && names.iter().any(|n| n == "x")
                        && names.iter().any(|n| n == "y"));
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recognises_point_lists_and_not_gcode() {
        let table = [
            ("1 2\n3 4\n", true),
            ("# comment\n\n-0.5, 2\n", true),
            ("@units mm\n", true),
            ("x,y\n1,2\n", true),
            ("\"X\",\"Y\",\"label\"\n", true),
            ("G0 X1 Y2\n", false),
            ("X10 Y10\n", false),
            ("%\nG1 X1\n", false),
            ("(comment)\nG1 X1\n", false),
            ("x,z\n", false),
            ("", false),
        ];
        for (src, want) in table {
            assert_eq!(looks_like_point_list(src), want, "{src:?}");
        }
    }

    #[test]
    fn units_convert_to_the_stage_unit() {
        let src = "@units mm\n@scale 2\n@offset 0.001 0 0\n@feed 0.1\n0 0\n0.01 0\n";
        let nm = ParseOptions {
            stage_unit: crate::units::LengthUnit::Nm,
            ..ParseOptions::default()
        };
        let p = parse("u.txt", src, &nm).unwrap();
        let seg = &p.toolpath.segments[0];
        // (2·0 + 0.001) mm = 1000 nm; (2·0.01 + 0.001) mm = 21000 nm; 0.1 mm/s = 1e5 nm/s.
        approx::assert_relative_eq!(seg.curve.start().x, 1000.0, max_relative = 1e-12);
        approx::assert_relative_eq!(seg.curve.end().x, 21000.0, max_relative = 1e-12);
        approx::assert_relative_eq!(seg.meta.feed_cap, 1e5, max_relative = 1e-12);
        assert_eq!(p.toolpath.origin, seg.curve.start());
    }
}
