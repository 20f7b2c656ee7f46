//! Reading a program of either kind (G-code or spline path) into a toolpath.

pub mod gcode;
pub mod splinepath;
pub mod tool;
pub mod tool_table;

use crate::diag::Diagnostic;
use crate::path::Toolpath;
use crate::path::builder::CornerVariant;
use crate::units::LengthUnit;
pub use tool::{MCodeMap, MapAction, SwitchMode, ToolOptions};

/// How to read a program.
#[derive(Debug, Clone, PartialEq)]
pub struct ParseOptions {
    /// The length unit the toolpath is built in (the stage's).
    pub stage_unit: LengthUnit,
    /// Read coordinates as stage units directly, ignoring G20/G21 and unit directives.
    pub program_in_stage_units: bool,
    /// Largest allowed distance of an arc's cubic approximation from the true arc, in stage
    /// units. Arcs are exact pieces ([`crate::path::ArcShape`]); the value is checked but
    /// only `crate::program::gcode::arc::Arc::pieces` uses it.
    pub arc_tolerance: f64,
    /// What to do with program axes the stage lacks (`--extra-axes`).
    pub extra_axes: ExtraAxes,
    /// With [`ExtraAxes::Tool`]: the tool is on while the program's Z is at or below this
    /// (program units, program coordinates).
    pub tool_z: f64,
    /// Which of X, Y, Z the stage has (the pipeline sets it from the stage; all by default).
    pub stage_axes: [bool; 3],
    /// Most iterations one O-word loop may run before it is reported as endless; also the
    /// most holes × pecks one canned-cycle block may generate.
    pub max_loop_iterations: u64,
    /// Path tolerance of G64 without P and of programs that set no path-control mode
    /// (LinuxCNC's default is continuous mode), in stage units; `None`:
    /// [`DEFAULT_BLEND_TOLERANCE_NM`] in the stage unit.
    pub blend_tolerance: Option<f64>,
    /// No blending or smoothing anywhere: every corner stops (`--exact`).
    pub exact: bool,
    /// The stored G28 and G30 positions at the start (#5161–#5163, #5181–#5183), machine
    /// coordinates in stage units (the pipeline sets them from the stage's `g28_position` /
    /// `g30_position`; the origin by default).
    pub homes: [[f64; 3]; 2],
    /// What M codes (and the Z rule) do to the tool: the stage file's `[tool]` table.
    pub tool: ToolOptions,
    /// The tool table G41/G42 (D), G43 (H) and G10 L1/L10/L11 use (`--tool-table`); `None`:
    /// an empty table (G41/G42 with a D word and G43 with an H word are then errors).
    pub tool_table: Option<std::sync::Arc<tool_table::ToolTable>>,
}

/// The default blend tolerance: 100 nm, 0.1 % of a 100 µm stroke and about the tracking error
/// of a piezo stage at mm/s: much tighter blends of a 90° corner are so sharp that passing them
/// is slower than stopping, while gentle corners gain at any tolerance (history: docs/planner.md, design log).
pub const DEFAULT_BLEND_TOLERANCE_NM: f64 = 100.0;

impl ParseOptions {
    /// The default blend tolerance in stage units.
    pub fn blend_tolerance_stage(&self) -> f64 {
        self.blend_tolerance.unwrap_or_else(|| {
            DEFAULT_BLEND_TOLERANCE_NM * LengthUnit::Nm.factor_to(self.stage_unit)
        })
    }
}

/// `--extra-axes`: program axes the stage does not have (Z on an XY stage, A B C U V W).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExtraAxes {
    /// The first block that moves along one is an error (suggesting the other modes).
    #[default]
    Error,
    /// Dropped: a move along them alone takes no stage time.
    Ignore,
    /// Dropped, and Z switches a tool: a `tool` column (1 while Z ≤ `tool_z`) and a rest point
    /// at every tool change.
    Tool,
}

impl ExtraAxes {
    /// The name used on the command line and in stage files.
    pub fn name(self) -> &'static str {
        match self {
            ExtraAxes::Error => "error",
            ExtraAxes::Ignore => "ignore",
            ExtraAxes::Tool => "tool",
        }
    }
}

/// Loops stop with an error after this many iterations (an endless `while` must not hang).
pub const DEFAULT_MAX_LOOP_ITERATIONS: u64 = 10_000_000;

impl Default for ParseOptions {
    fn default() -> Self {
        ParseOptions {
            stage_unit: LengthUnit::Um,
            program_in_stage_units: false,
            // 0.1 nm on a micrometre stage.
            arc_tolerance: 1e-4,
            extra_axes: ExtraAxes::Error,
            tool_z: 0.0,
            stage_axes: [true; 3],
            max_loop_iterations: DEFAULT_MAX_LOOP_ITERATIONS,
            blend_tolerance: None,
            exact: false,
            homes: [[0.0; 3]; 2],
            tool: ToolOptions::default(),
            tool_table: None,
        }
    }
}

/// A parsed program: its toolpath, what was ignored or noticed, and how many blocks it had.
#[derive(Debug, Clone)]
pub struct ParsedProgram {
    /// The program's geometry in stage units.
    pub toolpath: Toolpath,
    /// Ignored features and notices, located.
    pub warnings: Vec<Diagnostic>,
    /// Executed blocks (lines with at least one word) for G-code, points for spline paths.
    pub blocks: usize,
    /// Which parser read it.
    pub kind: ProgramKind,
}

/// The two program formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ProgramKind {
    /// RS274/NGC G-code.
    GCode,
    /// A list of points for a C2 interpolating spline.
    SplinePath,
}

/// Spline-path programs are recognised by extension (`.txt`, `.csv`, `.dat`, `.pts`, `.xyz`) or,
/// for stdin and unknown extensions, by content (no G/M letters before the first number).
pub fn detect_kind(name: &str, source: &str) -> ProgramKind {
    let ext = name.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("txt" | "csv" | "dat" | "pts" | "xyz") => ProgramKind::SplinePath,
        Some("ngc" | "nc" | "gcode" | "tap" | "cnc" | "g") => ProgramKind::GCode,
        _ if crate::program::splinepath::looks_like_point_list(source) => ProgramKind::SplinePath,
        _ => ProgramKind::GCode,
    }
}

/// The largest |tool height| ([`ParseOptions::tool_z`]), in program units: 10⁶ (a kilometre
/// in mm) is far beyond any stage's travel, so a larger value can only be a mistake.
pub const MAX_TOOL_Z: f64 = 1e6;

/// `z` if it is a usable tool height (finite, |z| ≤ [`MAX_TOOL_Z`]), else why not.
pub fn check_tool_z(z: f64) -> Result<f64, String> {
    if z.is_finite() && z.abs() <= MAX_TOOL_Z {
        Ok(z)
    } else {
        Err(format!(
            "the tool height must be a finite number from -{MAX_TOOL_Z:e} to {MAX_TOOL_Z:e} \
             (program units), not {z}"
        ))
    }
}

/// Parses `source` (named `name` in diagnostics) as the kind its name or content says.
pub fn parse_program(
    name: &str,
    source: &str,
    options: &ParseOptions,
) -> Result<ParsedProgram, Diagnostic> {
    parse_program_variant(name, source, options, CornerVariant::default())
}

/// [`parse_program`] building `variant` of the blended toolpath (G-code only: a spline path
/// has no blends).
pub(crate) fn parse_program_variant(
    name: &str,
    source: &str,
    options: &ParseOptions,
    variant: CornerVariant,
) -> Result<ParsedProgram, Diagnostic> {
    if let Some(t) = options.blend_tolerance
        && !(t >= 0.0 && t.is_finite())
    {
        return Err(Diagnostic::at_offset(
            name,
            source,
            0,
            0,
            format!("the blend tolerance must be a number ≥ 0, not {t}"),
            "before the program",
        ));
    }
    if let Err(message) = check_tool_z(options.tool_z) {
        return Err(Diagnostic::at_offset(
            name,
            source,
            0,
            0,
            message,
            "before the program",
        ));
    }
    match detect_kind(name, source) {
        ProgramKind::GCode => crate::program::gcode::parse_variant(name, source, options, variant),
        ProgramKind::SplinePath => crate::program::splinepath::parse(name, source, options),
    }
}
