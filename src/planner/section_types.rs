//! What one section's planning takes and gives: shared by the section driver, the level
//! scans and the finishing step, which all depend on it (and it on none of them).

use crate::planner::finish::verify::Violation;
use crate::planner::spline::basis::KnotVector;

/// Local repair rounds for a warm start.
pub(crate) const WARM_REPAIR_ROUNDS: usize = 8;

/// Settings for one section.
#[derive(Debug, Clone)]
pub(crate) struct SectionConfig<'a> {
    /// Knot spans of the finest level.
    pub(crate) spans: usize,
    /// Retraction ρ ∈ (0, 1]: x ← x₀ + ρ(x_max − x₀).
    pub(crate) retract: f64,
    /// Relative time improvement below which a level stops scanning.
    pub(crate) tolerance: f64,
    /// Scans per level at most.
    pub(crate) max_scans: usize,
    /// Converge on few knots first and double (off: a single level).
    pub(crate) coarse_to_fine: bool,
    /// Knots placed by time (reference, then the coarser level) or curvature (off: uniform).
    pub(crate) graded_knots: bool,
    /// Window (smooth bump) moves when single-knot scans stall.
    pub(crate) window_moves: bool,
    /// Every level up to `spans`, even after a nested level that no longer bought time.
    pub(crate) all_levels: bool,
    /// Start the coarsest level from the reference optimum (a single level).
    pub(crate) warm_start: bool,
    /// Keep every scan's knot speeds in its record.
    pub(crate) record_scans: bool,
    /// Servo period (s) at which the result is verified.
    pub(crate) period_s: f64,
    /// Highest limited derivative order k (2 … 5) of the stage.
    pub(crate) order_k: usize,
    /// The reference's peak u̇ on this section, when known: the scale of a cold knot's first
    /// step (a few-nm move is thousands of times slower than the stage's velocity limit, and a
    /// step at that scale would never find a feasible value above 0).
    pub(crate) speed_hint: Option<f64>,
    /// Once set (SIGINT, SIGTERM: [`crate::planner::plan_batched`]'s flag), no further scan
    /// starts: the section ends where it is and its caller discards it.
    pub(crate) cancel: Option<&'a std::sync::atomic::AtomicBool>,
    /// The line bounds B₁ … B₅ of a straight section when the fast path may take it
    /// ([`crate::bound::fast_path`]).
    pub(crate) straight: Option<[f64; 5]>,
}

/// One scan's record.
#[derive(Debug, Clone)]
pub(crate) struct ScanRec {
    pub(crate) spans: usize,
    pub(crate) duration_s: f64,
    pub(crate) knot_ud: Vec<f64>,
}

/// The planned section.
#[derive(Debug, Clone)]
pub(crate) struct SectionOutcome {
    pub(crate) kv: KnotVector,
    pub(crate) c: Vec<f64>,
    pub(crate) duration_s: f64,
    /// (u, u̇) of every knot, when recording (else empty: ~0.5 kB a section).
    pub(crate) knots: Vec<(f64, f64)>,
    pub(crate) scans: Vec<ScanRec>,
    pub(crate) repairs: Vec<String>,
    pub(crate) trials: usize,
    pub(crate) peak_utilisation: f64,
    /// Per search kind, the last raise each knot's search found (for a similar successor).
    pub(crate) last_raise: Vec<Vec<f64>>,
    /// Where the dense check found peaks between the search samples (fractions of the
    /// section, at most `MAX_LEARNED_SAMPLES`): a similar successor searches there from the
    /// start.
    pub(crate) learned: Vec<f64>,
    /// The exact cascade profile of a straight section (the fast path): when set it is the
    /// plan, and `kv`/`c` are placeholders (no seed for a successor).
    pub(crate) exact: Option<std::sync::Arc<crate::bound::profile::CascadeSource>>,
}

/// Why a section could not be planned.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum SectionError {
    /// Even at rest a constraint fails (e.g. outside the travel).
    AtRest(Violation),
    /// The verified profile still violates a limit after every repair.
    Unrepairable(Violation),
}
