//! Reading a stage file (TOML) and validating it.
//!
//! Keys (every limit in stage units and seconds):
//! ```toml
//! units = "um"              # "nm" | "um" | "mm"
//! sample_rate_hz = 20000    # servo rate, 1 Hz … 100 MHz
//! feed = 4000.0             # optional cap on the tangential speed, > 0
//! extra_axes = "tool"       # optional: "error" | "ignore" | "tool" (program axes not here)
//! blend_tolerance = 0.01    # optional G64 default path tolerance (stage units), > 0
//! g28_position = [0.0, 0.0, 0.0]  # optional G28 / G30 positions (machine, stage units),
//! g30_position = [50.0, 50.0, 0.0] # inside the travel of the stage's axes; default 0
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
//! second_mode_hz = 2500.0           # optional second mode (`simulate`), > 0
//! second_mode_damping_ratio = 0.01  # optional, > 0, default 0.01 (needs second_mode_hz)
//! second_mode_gain = 0.05           # with second_mode_hz: finite, non-zero
//! [axes.x.control]          # optional servo controller for `simulate`, see `stage::control`
//! [tool]                    # optional: what M codes do to the tool, see `stage::tool`
//! ```
//! Unknown keys are errors. Every error names its key and points at it (file:line:col).
//! Every limit L of order n (velocity 1 … crackle 5; the feed is a velocity) must be finite
//! and give a time scale (travel/L)^(1/n) between 1 ns and 10⁶ s; the piezo block must be able
//! to hold its preload (preload ≤ blocked force), reach the travel maximum (free stroke longer
//! than the extension from `retracted_at` to it) and hold the carriage at both travel ends.

use super::homes::Homes;
use super::piezo::{Piezo, SecondMode};
use super::{AXIS_NAMES, Axis, Stage};
use crate::diag::{Diagnostic, Severity};
use crate::program::ExtraAxes;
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
    /// Where and what, with the source line and a caret.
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
#[serde(
    deny_unknown_fields,
    expecting = "a stage table (units, sample_rate_hz, [axes.*])"
)]
struct RawStage {
    units: Spanned<String>,
    sample_rate_hz: Spanned<f64>,
    feed: Option<Spanned<f64>>,
    extra_axes: Option<Spanned<String>>,
    blend_tolerance: Option<Spanned<f64>>,
    g28_position: Option<Spanned<Vec<f64>>>,
    g30_position: Option<Spanned<Vec<f64>>>,
    axes: Spanned<RawAxes>,
    tool: Option<super::tool::RawTool>,
}

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table of axes ([axes.x], [axes.y], [axes.z])"
)]
struct RawAxes {
    x: Option<Spanned<RawAxis>>,
    y: Option<Spanned<RawAxis>>,
    z: Option<Spanned<RawAxis>>,
}

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an axis table (travel, velocity, acceleration, …)"
)]
struct RawAxis {
    /// A list, checked to hold exactly two numbers (a fixed-size array would be cut silently).
    travel: Spanned<Vec<f64>>,
    velocity: Spanned<f64>,
    acceleration: Spanned<f64>,
    jerk: Option<Spanned<f64>>,
    jounce: Option<Spanned<f64>>,
    crackle: Option<Spanned<f64>>,
    piezo: Option<Spanned<RawPiezo>>,
    control: Option<Spanned<super::control::RawControl>>,
}

#[derive(Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a piezo table (moving_mass_kg, blocked_force_n, …)"
)]
struct RawPiezo {
    moving_mass_kg: Spanned<f64>,
    flexure_stiffness_n_per_m: Spanned<f64>,
    damping_n_s_per_m: Option<Spanned<f64>>,
    blocked_force_n: Spanned<f64>,
    free_stroke_um: Spanned<f64>,
    preload_n: Option<Spanned<f64>>,
    retracted_at: Option<Spanned<f64>>,
    second_mode_hz: Option<Spanned<f64>>,
    second_mode_damping_ratio: Option<Spanned<f64>>,
    second_mode_gain: Option<Spanned<f64>>,
}

/// Damping ratio of a second mode without `second_mode_damping_ratio`.
const DEFAULT_SECOND_MODE_DAMPING: f64 = 0.01;

/// Builds located errors against one source text.
pub(super) struct Ctx<'a> {
    name: &'a str,
    text: &'a str,
}

impl Ctx<'_> {
    pub(super) fn error(
        &self,
        key: &str,
        span: Range<usize>,
        message: String,
        label: &str,
    ) -> StageError {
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
    pub(super) fn positive(&self, key: &str, v: &Spanned<f64>) -> Result<f64, StageError> {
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
    pub(super) fn non_negative(
        &self,
        key: &str,
        v: &Option<Spanned<f64>>,
    ) -> Result<f64, StageError> {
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

    /// A limit on the n-th derivative: positive, and with a time scale (span/L)^(1/n) inside
    /// [[`MIN_TIME_SCALE_S`], [`MAX_TIME_SCALE_S`]] (a limit so small that crossing the travel
    /// takes years, or so large that it is reached in less than a picosecond, is a typo, and
    /// its powers overflow or underflow in the planner).
    fn limit(&self, key: &str, v: &Spanned<f64>, order: i32, span: f64) -> Result<f64, StageError> {
        let x = self.positive(key, v)?;
        let time_scale_s = (span / x).powf(1.0 / order as f64);
        if (MIN_TIME_SCALE_S..=MAX_TIME_SCALE_S).contains(&time_scale_s) {
            return Ok(x);
        }
        let bound = |t: f64| span / t.powi(order);
        Err(self.error(
            key,
            v.span(),
            format!(
                "{key} = {x:e} is outside the usable range {:.3e} … {:.3e} for a travel of \
                 {span} (the time (travel/limit)^(1/{order}) must lie between {MIN_TIME_SCALE_S:e} \
                 and {MAX_TIME_SCALE_S:e} s)",
                bound(MAX_TIME_SCALE_S),
                bound(MIN_TIME_SCALE_S)
            ),
            "not a plausible limit",
        ))
    }

    fn optional_limit(
        &self,
        key: &str,
        v: &Option<Spanned<f64>>,
        order: i32,
        span: f64,
    ) -> Result<Option<f64>, StageError> {
        v.as_ref()
            .map(|v| self.limit(key, v, order, span))
            .transpose()
    }

    /// A value inside `range` (finite; the lower end inclusive, the upper end exclusive),
    /// `what` saying why the upper end.
    pub(super) fn in_range(
        &self,
        key: &str,
        v: &Spanned<f64>,
        range: impl std::ops::RangeBounds<f64> + fmt::Debug,
        why: &str,
    ) -> Result<f64, StageError> {
        let x = *v.get_ref();
        if x.is_finite() && range.contains(&x) {
            return Ok(x);
        }
        let bound = |b: std::ops::Bound<&f64>, open: &str, closed: &str| match b {
            std::ops::Bound::Included(b) => format!("{closed} {}", readable(*b)),
            std::ops::Bound::Excluded(b) => format!("{open} {}", readable(*b)),
            std::ops::Bound::Unbounded => String::new(),
        };
        let lo = bound(range.start_bound(), ">", "≥");
        let hi = bound(range.end_bound(), "<", "≤");
        let why = if why.is_empty() {
            String::new()
        } else {
            format!(", {why}")
        };
        Err(self.error(
            key,
            v.span(),
            format!("{key} must be {lo} and {hi}{why}, got {}", readable(x)),
            "outside the physical range",
        ))
    }

    /// [`Ctx::in_range`] of an optional key.
    pub(super) fn optional_in_range(
        &self,
        key: &str,
        v: &Option<Spanned<f64>>,
        range: impl std::ops::RangeBounds<f64> + fmt::Debug + Clone,
        why: &str,
    ) -> Result<Option<f64>, StageError> {
        v.as_ref()
            .map(|v| self.in_range(key, v, range.clone(), why))
            .transpose()
    }

    pub(super) fn optional_positive(
        &self,
        key: &str,
        v: &Option<Spanned<f64>>,
    ) -> Result<Option<f64>, StageError> {
        v.as_ref().map(|v| self.positive(key, v)).transpose()
    }

    /// The servo rate, inside [[`MIN_SAMPLE_RATE_HZ`], [`MAX_SAMPLE_RATE_HZ`]].
    fn sample_rate(&self, v: &Spanned<f64>) -> Result<f64, StageError> {
        let key = "sample_rate_hz";
        let x = self.positive(key, v)?;
        if (MIN_SAMPLE_RATE_HZ..=MAX_SAMPLE_RATE_HZ).contains(&x) {
            return Ok(x);
        }
        Err(self.error(
            key,
            v.span(),
            format!("{key} = {x:e} is outside {MIN_SAMPLE_RATE_HZ:e} … {MAX_SAMPLE_RATE_HZ:e} Hz"),
            "not a servo rate",
        ))
    }
}

/// `x` plainly when it reads well so (0, 0.5, 20000), else in exponent form (1e-300, 1e12).
fn readable(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Slowest servo rate accepted (Hz).
pub(super) const MIN_SAMPLE_RATE_HZ: f64 = 1.0;
/// Fastest servo rate accepted (Hz): 100 MHz, ten times the fastest digital servo loops; above
/// it every sampled derivative beyond the velocity drowns in float rounding.
pub(super) const MAX_SAMPLE_RATE_HZ: f64 = 1e8;
/// Shortest time scale (travel/limit)^(1/n) of a limit (s).
pub(super) const MIN_TIME_SCALE_S: f64 = 1e-9;
/// Longest time scale of a limit (s): about 11.6 days.
pub(super) const MAX_TIME_SCALE_S: f64 = 1e6;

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
        let sample_rate_hz = ctx.sample_rate(&raw.sample_rate_hz)?;
        let blend_tolerance = ctx.optional_positive("blend_tolerance", &raw.blend_tolerance)?;
        let axes_span = raw.axes.span();
        let raw_axes = raw.axes.into_inner();
        let mut axes = [None, None, None];
        for (k, raw_axis) in [raw_axes.x, raw_axes.y, raw_axes.z].into_iter().enumerate() {
            if let Some(raw_axis) = raw_axis {
                axes[k] = Some(parse_axis(
                    &ctx,
                    AXIS_NAMES[k],
                    &raw_axis,
                    units,
                    sample_rate_hz,
                )?);
            }
        }
        let largest_span = axes.iter().flatten().map(|a| a.travel[1] - a.travel[0]);
        let largest_span = largest_span.fold(0.0, f64::max);
        let feed = raw
            .feed
            .as_ref()
            .map(|f| ctx.limit("feed", f, 1, largest_span.max(f64::MIN_POSITIVE)))
            .transpose()?;
        if axes.iter().all(Option::is_none) {
            return Err(ctx.error(
                "axes",
                axes_span,
                "axes must define at least one of axes.x, axes.y, axes.z".into(),
                "no axis here",
            ));
        }
        let extra_axes = raw
            .extra_axes
            .as_ref()
            .map(|v| parse_extra_axes(&ctx, v))
            .transpose()?;
        let homes = Homes::parse(
            &ctx,
            raw.g28_position.as_ref(),
            raw.g30_position.as_ref(),
            &axes,
        )?;
        Ok(Stage {
            units,
            sample_rate_hz,
            feed,
            blend_tolerance,
            axes,
            extra_axes,
            homes,
            tool: raw
                .tool
                .as_ref()
                .map_or(Ok(Default::default()), |t| t.parse(&ctx))?,
        })
    }
}

fn parse_extra_axes(ctx: &Ctx, v: &Spanned<String>) -> Result<ExtraAxes, StageError> {
    match v.get_ref().as_str() {
        "error" => Ok(ExtraAxes::Error),
        "ignore" => Ok(ExtraAxes::Ignore),
        "tool" => Ok(ExtraAxes::Tool),
        other => Err(ctx.error(
            "extra_axes",
            v.span(),
            format!("extra_axes must be one of \"error\", \"ignore\", \"tool\", got \"{other}\""),
            "unknown mode",
        )),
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
    sample_rate_hz: f64,
) -> Result<Axis, StageError> {
    let r = raw.get_ref();
    let key = |k: &str| format!("axes.{axis}.{k}");
    let &[lo, hi] = r.travel.get_ref().as_slice() else {
        return Err(ctx.error(
            &key("travel"),
            r.travel.span(),
            format!(
                "{} must be [min, max], got {} numbers",
                key("travel"),
                r.travel.get_ref().len()
            ),
            "expected two numbers",
        ));
    };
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
    let span = hi - lo;
    let velocity = ctx.limit(&key("velocity"), &r.velocity, 1, span)?;
    let acceleration = ctx.limit(&key("acceleration"), &r.acceleration, 2, span)?;
    let jerk = ctx.optional_limit(&key("jerk"), &r.jerk, 3, span)?;
    let jounce = ctx.optional_limit(&key("jounce"), &r.jounce, 4, span)?;
    let crackle = ctx.optional_limit(&key("crackle"), &r.crackle, 5, span)?;
    let piezo = r
        .piezo
        .as_ref()
        .map(|p| parse_piezo(ctx, axis, p, [lo, hi], units))
        .transpose()?;
    let control = r
        .control
        .as_ref()
        .map(|c| {
            let bounds = super::control::ControlBounds {
                sample_rate_hz,
                travel_span: span,
            };
            super::control::parse_control(ctx, axis, c.get_ref(), &bounds)
        })
        .transpose()?;
    Ok(Axis {
        travel: [lo, hi],
        velocity,
        acceleration,
        jerk,
        jounce,
        crackle,
        piezo,
        control,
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
        second_mode: second_mode(ctx, axis, r)?,
    };
    if p.preload_n > p.blocked_force_n {
        let span = r.preload_n.as_ref().map_or(raw.span(), Spanned::span);
        return Err(ctx.error(
            &key("preload_n"),
            span,
            format!(
                "{} = {} N is above the blocked force {} N: the stack cannot even hold the \
                 preload",
                key("preload_n"),
                p.preload_n,
                p.blocked_force_n
            ),
            "preload above the blocked force",
        ));
    }
    let metres_per_unit = units.in_um() * 1e-6;
    let needed_um = (travel[1] - p.retracted_at) * metres_per_unit * 1e6;
    if p.free_stroke_um <= needed_um {
        return Err(ctx.error(
            &key("free_stroke_um"),
            r.free_stroke_um.span(),
            format!(
                "{} = {} µm is not longer than the extension the travel needs ({needed_um} µm \
                 from retracted_at to the travel maximum)",
                key("free_stroke_um"),
                p.free_stroke_um
            ),
            "stroke shorter than the travel",
        ));
    }
    // The largest acceleration the stack can give the moving mass, as a time scale over the
    // travel, must be plausible like every limit (a mass of 1e300 kg is a typo).
    let accel_units = p.blocked_force_n / p.moving_mass_kg / metres_per_unit;
    let time_scale_s = ((travel[1] - travel[0]) / accel_units).sqrt();
    if !(MIN_TIME_SCALE_S..=MAX_TIME_SCALE_S).contains(&time_scale_s) {
        return Err(ctx.error(
            &key("moving_mass_kg"),
            r.moving_mass_kg.span(),
            format!(
                "{} = {} kg with blocked_force_n = {} N gives an acceleration of {accel_units:e} \
                 units/s², outside what the planner can use for this travel",
                key("moving_mass_kg"),
                p.moving_mass_kg,
                p.blocked_force_n
            ),
            "not a plausible mass",
        ));
    }
    // The stack must be able to hold the carriage still at both travel ends (the envelope is
    // linear in x, so the ends decide).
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

/// The optional second mode: `second_mode_hz` and `second_mode_gain` together, the damping
/// ratio only with them.
fn second_mode(ctx: &Ctx, axis: &str, r: &RawPiezo) -> Result<Option<SecondMode>, StageError> {
    let key = |k: &str| format!("axes.{axis}.piezo.{k}");
    let Some(hz) = &r.second_mode_hz else {
        let stray = [
            ("second_mode_gain", &r.second_mode_gain),
            ("second_mode_damping_ratio", &r.second_mode_damping_ratio),
        ];
        if let Some((k, Some(v))) = stray.into_iter().find(|(_, v)| v.is_some()) {
            return Err(ctx.error(
                &key(k),
                v.span(),
                format!("{} needs {}", key(k), key("second_mode_hz")),
                "no second mode defined",
            ));
        }
        return Ok(None);
    };
    let frequency_hz = ctx.positive(&key("second_mode_hz"), hz)?;
    let damping_ratio = ctx
        .optional_positive(
            &key("second_mode_damping_ratio"),
            &r.second_mode_damping_ratio,
        )?
        .unwrap_or(DEFAULT_SECOND_MODE_DAMPING);
    let gain = match &r.second_mode_gain {
        Some(g) if g.get_ref().is_finite() && *g.get_ref() != 0.0 => *g.get_ref(),
        Some(g) => {
            return Err(ctx.error(
                &key("second_mode_gain"),
                g.span(),
                format!(
                    "{} must be finite and non-zero, got {}",
                    key("second_mode_gain"),
                    g.get_ref()
                ),
                "expected a finite number ≠ 0",
            ));
        }
        None => {
            return Err(ctx.error(
                &key("second_mode_hz"),
                hz.span(),
                format!(
                    "{} needs {} (the mode's participation)",
                    key("second_mode_hz"),
                    key("second_mode_gain")
                ),
                "gain missing",
            ));
        }
    };
    Ok(Some(SecondMode {
        frequency_hz,
        damping_ratio,
        gain,
    }))
}
