//! The integration tests, in one binary (one link instead of one per file; shared fixtures in
//! `util` and `planner_support`).

mod planner_support;
mod util;

mod check_faults;
mod constraints_table;
mod constraints_travel;
mod corpus;
mod emit_line;
mod gcode_arc_props;
mod gcode_bad;
mod gcode_cli;
mod gcode_exact;
mod gcode_linuxcnc;
mod gcode_modes;
mod gcode_props;
mod pipeline_cli;
mod pipeline_random;
mod planner_copp;
mod planner_curves;
mod planner_exact;
mod planner_jerk;
mod planner_joint;
mod planner_property;
mod planner_reference;
mod programs_golden;
mod programs_parse;
mod reference_circle;
mod reference_line;
mod reference_piezo;
mod reference_random;
mod rerun_cli;
mod smooth_blend;
mod smooth_continuity;
mod splinepath_errors;
mod splinepath_programs;
mod splinepath_props;
mod splinepath_spline;
mod stage_toml;
mod verify_servo;
