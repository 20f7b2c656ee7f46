//! The knot search: three nested loops over one section's controls.
//!
//! `level_scans` (one coarse-to-fine level: scans until stalled) → `knot_moves` (one scan: the
//! single-knot and window moves) → `scan_order` (the order of a scan's moves, distant parts in
//! parallel). `state` holds the controls and per-sample results, `slope_cache` and `exact_raise`
//! answer a knot's largest value in closed form where the limits allow.

pub(crate) mod exact_raise;
pub(crate) mod knot_moves;
pub(crate) mod level_scans;
pub(crate) mod scan_order;
pub(crate) mod slope_cache;
pub(crate) mod state;
