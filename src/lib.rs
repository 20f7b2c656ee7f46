//! nanofeed: CAM output → time-stamped setpoints for piezo nanopositioning stages.
//!
//! Pipeline (one module each, narrow interfaces between them): [`program`] (the G-code and
//! spline-path parsers) → [`path`] (parametric toolpath:
//! polynomial pieces up to degree 9 and exact arcs) → [`planner`] (heuristic smooth
//! feedrate, checked by [`constraints`] built from a [`stage`]; [`reference`](mod@reference) is the
//! time-optimal bound) → [`trajectory`] (time integration) → servo-rate check → [`emit`]
//! (setpoint files) and [`check`] (independent verifier of emitted files).
//!
//! # Public API
//!
//! - [`pipeline`]: the whole job in one call, [`plan_program`] (program text + [`Stage`] +
//!   [`JobOptions`] → [`VerifiedPlan`] or [`JobError`]), [`plan_toolpath`] for a toolpath built
//!   in code, [`pipeline::verify_sections`] and [`pipeline::program_toolpath`].
//! - [`emit`]: [`emit::emit`] writes a [`VerifiedPlan`] through a [`emit::RowSink`]
//!   ([`emit::sink`] for a [`emit::Format`]) with the chosen [`emit::Column`]s; [`emit::bin`]
//!   reads the binary format back, [`emit::report`] is the JSON report, [`emit::atomic`] the
//!   write-beside-and-rename output file.
//! - [`check`]: [`check::check_stream`] verifies a setpoint file against a stage (a
//!   [`check::CheckReport`] of typed [`check::Quantity`] rows).
//! - [`program`]: [`program::parse_program`] with [`program::ParseOptions`] →
//!   [`program::ParsedProgram`]; the parsers [`program::gcode::parse`] and
//!   [`program::splinepath::parse`].
//! - [`path`]: [`Toolpath`], [`path::ToolpathBuilder`], the piece types ([`path::Curve`],
//!   [`path::Cubic`]), segment metadata, [`path::spline`] (C2 cubic interpolation of points).
//! - [`stage`]: [`Stage`] (TOML, located errors), its axes and piezo model.
//! - [`planner`]: [`planner::plan`], [`planner::PlannerOptions`], [`planner::Plan`],
//!   [`planner::PlanError`]; [`reference::optimal`] is the time-optimal bound.
//! - [`trajectory`]: [`trajectory::Trajectory`] (u(t) and its derivatives, servo-rate
//!   samples), [`trajectory::Section`], the [`trajectory::Profile`] trait and exact
//!   [`trajectory::closed_form`] profiles.
//! - [`constraints`]: the [`constraints::Constraint`] trait, [`constraints::for_stage`] and the
//!   travel check; [`kinematics`] (path samples and u-motion), [`diag`] (located diagnostics),
//!   [`units`].
//!
//! The full table of public items is `docs/api.md` (a test keeps it equal to the code).
//!
//! ```
//! use nanofeed::{JobOptions, Stage, plan_program};
//!
//! // A circle of radius 30 µm (written in mm) on the built-in 100 µm × 100 µm stage.
//! let source = std::fs::read_to_string("programs/circle_g2.ngc").unwrap();
//! let stage = Stage::builtin_default();
//! let plan = plan_program("circle_g2.ngc", &source, &stage, &JobOptions::default()).unwrap();
//! assert!(plan.check_report().ok && plan.duration_s() > 0.0);
//! ```

pub mod bound;
pub mod check;
pub mod constraints;
pub mod diag;
pub mod emit;
pub mod kinematics;
pub mod path;
pub mod pipeline;
pub mod planner;
pub mod plot;
pub mod program;
mod quadrature;
pub mod reference;
pub mod simulate;
pub mod stage;
pub mod trajectory;
pub mod tune;
pub mod units;

pub use path::Toolpath;
pub use pipeline::{JobError, JobOptions, VerifiedPlan, plan_program, plan_toolpath};
pub use stage::Stage;
