//! Reading a stage file (TOML) and validating it.
//!
//! Keys (every limit in stage units and seconds):
//! ```toml
//! units = "um"              # "nm" | "um" | "mm"
//! sample_rate_hz = 20000    # servo rate, > 0
//! feed = 4000.0             # optional cap on the tangential speed, > 0
//! blend_tolerance = 0.01    # optional G64 default path tolerance (stage units), > 0
//! [axes.x]                  # x, y, z; at least one; an absent axis must not move
//! travel = [0.0, 100.0]     # min < max
//! velocity = 3000.0         # > 0
//! acceleration = 2.0e5      # > 0
//! jerk = 5.0e7              # optional, > 0
//! jounce = 2.0e11           # optional, > 0
//! crackle = 1.0e15          # optional, > 0
//! [axes.x.piezo]            # optional, see `stage::piezo`
//! moving_mass_kg = 0.15
//! flexure_stiffness_n_per_m = 1.0e6
//! damping_n_s_per_m = 15.0          # optional, ≥ 0, default 0
//! blocked_force_n = 1000.0
//! free_stroke_um = 120.0
//! preload_n = 20.0                  # optional, ≥ 0, default 0
//! retracted_at = 0.0                # optional, stage units, default travel min
//! ```
//! Unknown keys are errors. Every error names its key and points at it (file:line:col).

use super::piezo::Piezo;
use super::{AXIS_NAMES, Axis, Stage};
use crate::diag::{Diagnostic, Severity};
use crate::units::LengthUnit;
use serde::Deserialize;
use std::fmt;
use std::ops::Range;
use toml::Spanned;

/// A stage file that cannot be used: the key at fault (when known) and a located diagnostic.
#[derive(Debug, Clone, PartialEq)]
pub struct StageError {
    /// Dotted key, e.g. `axes.x.velocity`; `None` for TOML syntax errors.
    pub key: Option<String>,
    pub diagnostic: Box<Diagnostic>,
}

impl fmt::Display for StageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.diagnostic.render(Severity::Error))
    }
}

impl std::error::Error for StageError {}

/// The located diagnostic alone (what the CLI renders for any located error).
impl From<StageError> for Diagnostic {
    fn from(e: StageError) -> Diagnostic {
        *e.diagnostic
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStage {
    units: Spanned<String>,
    sample_rate_hz: Spanned<f64>,
    feed: Option<Spanned<f64>>,
    blend_tolerance: Option<Spanned<f64>>,
    axes: Spanned<RawAxes>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxes {
    x: Option<Spanned<RawAxis>>,
    y: Option<Spanned<RawAxis>>,
    z: Option<Spanned<RawAxis>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxis {
    travel: Spanned<[f64; 2]>,
    velocity: Spanned<f64>,
    acceleration: Spanned<f64>,
    jerk: Option<Spanned<f64>>,
    jounce: Option<Spanned<f64>>,
    crackle: Option<Spanned<f64>>,
    piezo: Option<Spanned<RawPiezo>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPiezo {
    moving_mass_kg: Spanned<f64>,
    flexure_stiffness_n_per_m: Spanned<f64>,
    damping_n_s_per_m: Option<Spanned<f64>>,
    blocked_force_n: Spanned<f64>,
    free_stroke_um: Spanned<f64>,
    preload_n: Option<Spanned<f64>>,
    retracted_at: Option<Spanned<f64>>,
}

/// Builds located errors against one source text.
struct Ctx<'a> {
    name: &'a str,
    text: &'a str,
}

impl Ctx<'_> {
    fn error(&self, key: &str, span: Range<usize>, message: String, label: &str) -> StageError {
        StageError {
            key: Some(key.to_string()),
            diagnostic: Box::new(Diagnostic::at_offset(
                self.name,
                self.text,
                span.start,
                span.end.saturating_sub(span.start),
                message,
                label,
            )),
        }
    }

    /// A limit that must be finite and > 0.
    fn positive(&self, key: &str, v: &Spanned<f64>) -> Result<f64, StageError> {
        let x = *v.get_ref();
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.error(
                key,
                v.span(),
                format!("{key} must be positive, got {x}"),
                "expected a finite number > 0",
            ))
        }
    }

    /// A parameter that must be finite and ≥ 0 (absent means 0).
    fn non_negative(&self, key: &str, v: &Option<Spanned<f64>>) -> Result<f64, StageError> {
        let Some(v) = v else { return Ok(0.0) };
        let x = *v.get_ref();
        if x.is_finite() && x >= 0.0 {
            Ok(x)
        } else {
            Err(self.error(
                key,
                v.span(),
                format!("{key} must be zero or positive, got {x}"),
                "expected a finite number ≥ 0",
            ))
        }
    }

    fn optional_positive(
        &self,
        key: &str,
        v: &Option<Spanned<f64>>,
    ) -> Result<Option<f64>, StageError> {
        v.as_ref().map(|v| self.positive(key, v)).transpose()
    }
}

impl Stage {
    /// Parses and validates a stage file; `name` is used in error locations.
    pub fn from_toml(name: &str, text: &str) -> Result<Stage, StageError> {
        let raw: RawStage = toml::from_str(text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            StageError {
                key: None,
                diagnostic: Box::new(Diagnostic::at_offset(
                    name,
                    text,
                    span.start,
                    span.end.saturating_sub(span.start),
                    e.message().trim().to_string(),
                    "here",
                )),
            }
        })?;
        let ctx = Ctx { name, text };
        let units = parse_units(&ctx, &raw.units)?;
        let sample_rate_hz = ctx.positive("sample_rate_hz", &raw.sample_rate_hz)?;
        let feed = ctx.optional_positive("feed", &raw.feed)?;
        let blend_tolerance = ctx.optional_positive("blend_tolerance", &raw.blend_tolerance)?;
        let axes_span = raw.axes.span();
        let raw_axes = raw.axes.into_inner();
        let mut axes = [None, None, None];
        for (k, raw_axis) in [raw_axes.x, raw_axes.y, raw_axes.z].into_iter().enumerate() {
            if let Some(raw_axis) = raw_axis {
                axes[k] = Some(parse_axis(&ctx, AXIS_NAMES[k], &raw_axis, units)?);
            }
        }
        if axes.iter().all(Option::is_none) {
            return Err(ctx.error(
                "axes",
                axes_span,
                "axes must define at least one of axes.x, axes.y, axes.z".into(),
                "no axis here",
            ));
        }
        Ok(Stage {
            units,
            sample_rate_hz,
            feed,
            blend_tolerance,
            axes,
        })
    }
}

fn parse_units(ctx: &Ctx, v: &Spanned<String>) -> Result<LengthUnit, StageError> {
    match v.get_ref().as_str() {
        "nm" => Ok(LengthUnit::Nm),
        "um" => Ok(LengthUnit::Um),
        "mm" => Ok(LengthUnit::Mm),
        other => Err(ctx.error(
            "units",
            v.span(),
            format!("units must be one of \"nm\", \"um\", \"mm\", got \"{other}\""),
            "unknown unit",
        )),
    }
}

fn parse_axis(
    ctx: &Ctx,
    axis: &str,
    raw: &Spanned<RawAxis>,
    units: LengthUnit,
) -> Result<Axis, StageError> {
    let r = raw.get_ref();
    let key = |k: &str| format!("axes.{axis}.{k}");
    let [lo, hi] = *r.travel.get_ref();
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(ctx.error(
            &key("travel"),
            r.travel.span(),
            format!(
                "{} must be [min, max] with finite min < max, got [{lo}, {hi}]",
                key("travel")
            ),
            "travel inverted or empty",
        ));
    }
    let velocity = ctx.positive(&key("velocity"), &r.velocity)?;
    let acceleration = ctx.positive(&key("acceleration"), &r.acceleration)?;
    let jerk = ctx.optional_positive(&key("jerk"), &r.jerk)?;
    let jounce = ctx.optional_positive(&key("jounce"), &r.jounce)?;
    let crackle = ctx.optional_positive(&key("crackle"), &r.crackle)?;
    let piezo = r
        .piezo
        .as_ref()
        .map(|p| parse_piezo(ctx, axis, p, [lo, hi], units))
        .transpose()?;
    Ok(Axis {
        travel: [lo, hi],
        velocity,
        acceleration,
        jerk,
        jounce,
        crackle,
        piezo,
    })
}

fn parse_piezo(
    ctx: &Ctx,
    axis: &str,
    raw: &Spanned<RawPiezo>,
    travel: [f64; 2],
    units: LengthUnit,
) -> Result<Piezo, StageError> {
    let r = raw.get_ref();
    let key = |k: &str| format!("axes.{axis}.piezo.{k}");
    let retracted_at = match &r.retracted_at {
        None => travel[0],
        Some(v) if v.get_ref().is_finite() && *v.get_ref() <= travel[0] => *v.get_ref(),
        Some(v) => {
            return Err(ctx.error(
                &key("retracted_at"),
                v.span(),
                format!(
                    "{} must be finite and at or below the travel minimum {}, got {}",
                    key("retracted_at"),
                    travel[0],
                    v.get_ref()
                ),
                "the stack would be in tension",
            ));
        }
    };
    let p = Piezo {
        moving_mass_kg: ctx.positive(&key("moving_mass_kg"), &r.moving_mass_kg)?,
        flexure_stiffness_n_per_m: ctx.positive(
            &key("flexure_stiffness_n_per_m"),
            &r.flexure_stiffness_n_per_m,
        )?,
        damping_n_s_per_m: ctx.non_negative(&key("damping_n_s_per_m"), &r.damping_n_s_per_m)?,
        blocked_force_n: ctx.positive(&key("blocked_force_n"), &r.blocked_force_n)?,
        free_stroke_um: ctx.positive(&key("free_stroke_um"), &r.free_stroke_um)?,
        preload_n: ctx.non_negative(&key("preload_n"), &r.preload_n)?,
        retracted_at,
    };
    // The stack must be able to hold the carriage still at both travel ends (the envelope is
    // linear in x, so the ends decide).
    let metres_per_unit = units.in_um() * 1e-6;
    for x in travel {
        let need = p.static_force_n(x, metres_per_unit);
        let can = p.envelope_n(x, metres_per_unit).1;
        if need > can {
            return Err(ctx.error(
                &format!("axes.{axis}.piezo"),
                raw.span(),
                format!(
                    "axes.{axis}.piezo cannot hold the stage at travel end {x}: it needs \
                     {need:.4} N, the stack pushes at most {can:.4} N there"
                ),
                "actuator too weak or stroke too short for the travel",
            ));
        }
    }
    Ok(p)
}
