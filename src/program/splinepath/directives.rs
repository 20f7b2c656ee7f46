//! Header directives (`@keyword args`): how the points become a curve.
//!
//! | directive | arguments | default |
//! |---|---|---|
//! | `@units` | `nm` \| `um` \| `mm` \| `in` | the stage's unit |
//! | `@curve` | `open` \| `closed` | `open` |
//! | `@param` | `chord` \| `centripetal` \| `uniform` | `chord` |
//! | `@ends` | `natural` \| `not-a-knot` \| `periodic` \| `clamped` dx₀ dy₀ [dz₀] dx₁ dy₁ [dz₁] | open: `not-a-knot`, closed: `periodic` |
//! | `@feed` | speed > 0, program units per second | none (∞) |
//! | `@scale` | factor ≠ 0 | 1 |
//! | `@offset` | x y [z], program units | 0 0 0 |
//! | `@degree` | `3` (C2 cubic) \| `5` (C4 quintic) | `5` |
//!
//! Coordinates map as p ↦ (scale·p + offset)·(unit → stage factor); the feed is converted by
//! the unit factor only. `clamped` takes the start and end tangent directions (4 numbers in
//! 2-D, 6 in 3-D; only the direction counts: the speed is the end chord's, see
//! [`crate::path::spline::unit_speed_tangent`]). `periodic` needs `@curve closed`; a closed curve with `natural` or
//! `not-a-knot` ends is the open spline from the first point back to the first point, whose
//! seam (start = end) is a rest point anyway.

use super::Problem;
use super::syntax::Directive;
use crate::path::spline::{EndCondition, Parametrisation};
use crate::units::LengthUnit;
use nalgebra::Vector3;

/// Every directive keyword, for "unknown directive" messages.
pub(crate) const KEYWORDS: [&str; 8] = [
    "units", "curve", "param", "ends", "feed", "scale", "offset", "degree",
];

/// The spline's degree without `@degree`: the C4 quintic, whose first discontinuous derivative
/// (the fifth) no stage limits, so jounce- and crackle-limited stages need not slow down at
/// knots (history: docs/planner.md, design log).
pub(crate) const DEFAULT_DEGREE: SplineDegree = SplineDegree::Quintic;

/// Which interpolating spline the points make.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum SplineDegree {
    /// C2 cubic (the paper's): S''' jumps at every knot.
    Cubic,
    /// C4 quintic: S''' and S'''' continuous.
    Quintic,
}

/// What the directives said.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Settings {
    /// `None`: the stage's unit.
    pub(crate) units: Option<LengthUnit>,
    pub(crate) closed: bool,
    pub(crate) parametrisation: Parametrisation,
    /// `None`: the default for the curve kind.
    pub(crate) ends: Option<EndCondition>,
    /// Program units per second.
    pub feed: Option<f64>,
    pub scale: f64,
    pub offset: Vector3<f64>,
    pub degree: SplineDegree,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            units: None,
            closed: false,
            parametrisation: Parametrisation::ChordLength,
            ends: None,
            feed: None,
            scale: 1.0,
            offset: Vector3::zeros(),
            degree: DEFAULT_DEGREE,
        }
    }
}

impl Settings {
    pub(crate) fn end_condition(&self) -> EndCondition {
        self.ends.unwrap_or(if self.closed {
            EndCondition::Periodic
        } else {
            EndCondition::NotAKnot
        })
    }
}

/// Applies one directive. `seen` lists the keywords already given (each may appear once).
pub(crate) fn apply<'a>(
    settings: &mut Settings,
    seen: &mut Vec<&'a str>,
    d: &Directive<'a>,
) -> Result<(), Problem<'a>> {
    let key = d.keyword.to_ascii_lowercase();
    let Some(&known) = KEYWORDS.iter().find(|k| **k == key) else {
        return Err(Problem::new(
            d.keyword,
            format!("unknown directive `@{}`", d.keyword),
            format!("expected one of: @{}", KEYWORDS.join(", @")),
        ));
    };
    if seen.contains(&known) {
        return Err(Problem::new(
            d.text,
            format!("directive `@{known}` given twice"),
            "each directive may appear once".to_string(),
        ));
    }
    seen.push(known);
    match known {
        "units" => settings.units = Some(choice(d, &UNITS)?),
        "curve" => settings.closed = choice(d, &[("open", false), ("closed", true)])?,
        "param" => settings.parametrisation = choice(d, &PARAMS)?,
        "ends"
            if d.args
                .first()
                .is_some_and(|a| a.eq_ignore_ascii_case("clamped")) =>
        {
            settings.ends = Some(clamped(d)?);
        }
        "ends" => settings.ends = Some(choice(d, &ENDS)?),
        "feed" => settings.feed = Some(numbers(d, 1, 1, |v| v > 0.0, "a speed > 0")?[0]),
        "scale" => settings.scale = numbers(d, 1, 1, |v| v != 0.0, "a factor ≠ 0")?[0],
        "degree" => settings.degree = choice(d, &DEGREES)?,
        _ => {
            let v = numbers(d, 2, 3, |_| true, "an offset `x y [z]`")?;
            settings.offset = Vector3::new(v[0], v[1], v.get(2).copied().unwrap_or(0.0));
        }
    }
    Ok(())
}

const UNITS: [(&str, LengthUnit); 4] = [
    ("nm", LengthUnit::Nm),
    ("um", LengthUnit::Um),
    ("mm", LengthUnit::Mm),
    ("in", LengthUnit::Inch),
];
const PARAMS: [(&str, Parametrisation); 3] = [
    ("chord", Parametrisation::ChordLength),
    ("centripetal", Parametrisation::Centripetal),
    ("uniform", Parametrisation::Uniform),
];
const DEGREES: [(&str, SplineDegree); 2] =
    [("3", SplineDegree::Cubic), ("5", SplineDegree::Quintic)];
const ENDS: [(&str, EndCondition); 3] = [
    ("natural", EndCondition::Natural),
    ("not-a-knot", EndCondition::NotAKnot),
    ("periodic", EndCondition::Periodic),
];

/// Exactly one argument, one of `options` (any case).
fn choice<'a, T: Copy>(d: &Directive<'a>, options: &[(&str, T)]) -> Result<T, Problem<'a>> {
    let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
    let expected = format!("expected one of: {}", names.join(", "));
    let arg = match d.args.as_slice() {
        [arg] => *arg,
        [] => {
            return Err(Problem::new(
                d.text,
                format!("`@{}` needs a value", d.keyword),
                expected,
            ));
        }
        [_, extra, ..] => {
            return Err(Problem::new(
                extra,
                format!("`@{}` takes one value", d.keyword),
                "unexpected extra value".to_string(),
            ));
        }
    };
    let lower = arg.to_ascii_lowercase();
    options
        .iter()
        .find(|(n, _)| *n == lower)
        .map(|(_, v)| *v)
        .ok_or_else(|| {
            Problem::new(
                arg,
                format!("bad value `{arg}` for `@{}`", d.keyword),
                expected,
            )
        })
}

/// Between `min` and `max` numeric arguments, each satisfying `ok`.
fn numbers<'a>(
    d: &Directive<'a>,
    min: usize,
    max: usize,
    ok: impl Fn(f64) -> bool,
    what: &str,
) -> Result<Vec<f64>, Problem<'a>> {
    let n = d.args.len();
    if n < min || n > max {
        let at = d.args.get(max).copied().unwrap_or(d.text);
        return Err(Problem::new(
            at,
            format!("`@{}` takes {what}", d.keyword),
            format!("found {n} value{}", if n == 1 { "" } else { "s" }),
        ));
    }
    d.args
        .iter()
        .map(|arg| match super::grammar::number_value(arg) {
            Ok(v) if ok(v) => Ok(v),
            Ok(_) => Err(Problem::new(
                arg,
                format!("bad value `{arg}` for `@{}`", d.keyword),
                format!("expected {what}"),
            )),
            Err(why) => Err(Problem::new(
                arg,
                format!("{why} `{arg}` for `@{}`", d.keyword),
                format!("expected {what}"),
            )),
        })
        .collect()
}

/// `@ends clamped dx0 dy0 [dz0] dx1 dy1 [dz1]`: two nonzero tangent directions.
fn clamped<'a>(d: &Directive<'a>) -> Result<EndCondition, Problem<'a>> {
    let rest = Directive {
        text: d.text,
        keyword: d.keyword,
        args: d.args[1..].to_vec(),
    };
    let what = "two tangent directions `dx dy dx dy` or `dx dy dz dx dy dz`";
    let v = numbers(&rest, 4, 6, |_| true, what)?;
    if v.len() == 5 {
        return Err(Problem::new(
            d.args[5],
            "`@ends clamped` takes two tangent directions of 2 or 3 components",
            "found 5 numbers: expected 4 or 6",
        ));
    }
    let k = v.len() / 2;
    let dir = |o: usize| Vector3::new(v[o], v[o + 1], if k == 3 { v[o + 2] } else { 0.0 });
    let (start, end) = (dir(0), dir(k));
    for (i, t) in [(1, start), (1 + k, end)] {
        if t == Vector3::zeros() {
            return Err(Problem::new(
                d.args[i],
                "a clamped tangent direction must not be zero",
                "zero tangent",
            ));
        }
    }
    Ok(EndCondition::Clamped { start, end })
}
