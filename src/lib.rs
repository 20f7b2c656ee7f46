//! nanofeed: CAM output → time-stamped setpoints for piezo nanopositioning stages.
//!
//! Pipeline (one module each, narrow interfaces between them):
//! `gcode` / `splinepath` (parsers) → `path` (parametric cubic toolpath) →
//! `planner` (heuristic smooth feedrate, checked by `constraints` built from a `stage`;
//! `reference` is the time-optimal bound) → `trajectory` (time integration, `at_time`) →
//! `emit` (setpoint files) and `check` (independent verifier of emitted files).

pub mod check;
pub mod constraints;
pub mod diag;
pub mod emit;
pub mod kinematics;
pub mod path;
pub mod pipeline;
pub mod planner;
pub mod program;
pub mod quadrature;
pub mod reference;
pub mod simulate;
pub mod stage;
pub mod trajectory;
pub mod units;
