//! Public types of the planner: options, the plan, errors.

use crate::trajectory::Section;

/// Default retraction toward the found maximum (applied to the increment, see `search`).
pub(crate) const DEFAULT_RETRACT: f64 = 0.63;
/// Default relative time-improvement tolerance that ends a level's scans (0.01 %).
pub(crate) const DEFAULT_TOLERANCE: f64 = 1e-4;
/// Default cap on scans per coarse-to-fine level.
pub(crate) const DEFAULT_MAX_SCANS: usize = 200;
/// Default knot spans per section (see `run::spans_for`): this many per toolpath segment…
pub(crate) const SPANS_PER_SEGMENT: usize = 8;
/// …at least this many where the reference optimum has a plateau…
pub(crate) const DEFAULT_MIN_SPANS: usize = 256;
/// …and this many where it is a single start–stop bump (a short move; its knots are graded
/// toward the rest ends by time, where 32 do better than 64 uniform ones did)…
pub(crate) const DEFAULT_SHORT_SPANS: usize = 32;
/// …and at most this many.
pub(crate) const DEFAULT_MAX_SPANS: usize = 4096;

/// Which profile to emit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlannerKind {
    /// The smooth heuristic (every limit, up to crackle).
    #[default]
    Heuristic,
    /// The time-optimal reference (velocity/acceleration-type limits only; jerk unbounded).
    Optimal,
}

/// Planner settings. `knots` wins over `knot_spacing`; with neither, each section gets
/// 8 spans per toolpath segment, clamped to [256 (32 for a short move whose optimum is one bump), 4096].
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerOptions {
    /// Mean knot spacing in u (stage units).
    pub knot_spacing: Option<f64>,
    /// Knot spans per section (the finest level).
    pub knots: Option<usize>,
    /// Retraction ρ ∈ (0, 1]: x ← x₀ + ρ(x_max − x₀).
    pub retract: f64,
    /// Relative time improvement below which a level stops scanning; on velocity/acceleration
    /// stages the search's margin under the limits is also at most 5× this (at least 5·10⁻⁶).
    pub tolerance: f64,
    /// Scans per level at most.
    pub max_scans: usize,
    /// Which profile is emitted.
    pub kind: PlannerKind,
    /// Converge on few knots first and double (off: the paper's single level).
    pub coarse_to_fine: bool,
    /// Knots where the motion spends its time (by the reference, then by each coarser level's
    /// profile; by curvature without a reference). Off: uniform.
    pub graded_knots: bool,
    /// Window (smooth bump) moves where single-knot scans stall.
    pub window_moves: bool,
    /// Run every coarse-to-fine level up to the requested spans. Off (the default), a section
    /// stops refining after a nested level (`NEST_FROM_SPANS`, velocity/acceleration stages)
    /// that bought less than `tolerance` of its time, and converges that level at the finest
    /// tolerance instead: the spans it ends with are reported ([`SectionStats::spans`]).
    pub all_levels: bool,
    /// Warm-start the coarsest level from the reference optimum.
    pub warm_start_reference: bool,
    /// Start a section from its predecessor's plan when both are similar straight moves
    /// (`planner::neighbour`); off: every section from zero.
    pub neighbour_start: bool,
    /// Straight rest-to-rest sections get the 1-D cascade profile instead of a search when it
    /// passes every limit ([`crate::bound::fast_path`]). Off by default: its profile's t(u) is
    /// solved per evaluation, and the servo-rate sampling then costs ~100× the spline's.
    pub straight_fast_path: bool,
    /// Keep every scan's knot speeds ([`ScanRecord::knot_ud`], for the Rerun recording's scan
    /// history) and the reference curve ([`Plan::reference`]); off, they are empty and memory
    /// stays proportional to the knots, not to knots × scans (20,000 G1 moves: 1.9 GB with
    /// them).
    pub record_scans: bool,
    /// Grid step of the reference in u (default: `reference::default_grid_step` / 10).
    pub reference_step_u: Option<f64>,
    /// Intervals of each section's reference grid (when `reference_step_u` is not given;
    /// default: 4·10⁴, fewer for short moves). The reference places the coarsest knots and
    /// gives `optimal_s`; its time is within ~10⁻⁵ of the converged optimum at 4·10³ intervals
    /// on smooth paths, but 0.9 % above it on a sharp airfoil.
    pub reference_intervals: Option<usize>,
    /// Programs with more sections than this keep each planned section as its B-spline alone
    /// ([`crate::trajectory::Section::Compact`], ~0.7 kB instead of ~3.5 kB a section) and
    /// rebuild its evaluation form and time table whenever it is sampled (twice more: the
    /// servo check and the emitter; the same samples, bit for bit). Default
    /// `DEFAULT_COMPACT_ABOVE_SECTIONS` (4096).
    pub compact_above_sections: usize,
    /// Sections planned together ([`crate::planner::plan_batched`]): their references first,
    /// then their chains; whole chains, so a batch can hold more. A streamed plan verifies
    /// and writes each batch before it plans the next. Default [`DEFAULT_BATCH_SECTIONS`].
    pub batch_sections: usize,
    /// Counts the sections the heuristic has planned, across its threads (for a progress bar:
    /// read it from another thread while planning). Clones share the count.
    pub sections_done: SectionCounter,
}

/// A count of planned sections shared between threads ([`PlannerOptions::sections_done`]):
/// the planner adds each section it finishes; a caller reads it while the plan runs. It does
/// not change what is planned, so any two counters compare equal.
#[derive(Debug, Clone, Default)]
pub struct SectionCounter(std::sync::Arc<std::sync::atomic::AtomicUsize>);

impl SectionCounter {
    /// Sections finished so far.
    pub fn get(&self) -> usize {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// One more section finished.
    pub(crate) fn add_one(&self) {
        self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
}

impl PartialEq for SectionCounter {
    fn eq(&self, _: &SectionCounter) -> bool {
        true
    }
}

/// See [`PlannerOptions::batch_sections`]: enough to keep both threads busy on either phase,
/// few enough that the reference curves (4–9 kB a section) and a batch's tables stay small.
pub const DEFAULT_BATCH_SECTIONS: usize = 4096;

/// See [`PlannerOptions::compact_above_sections`]: below it rebuilding costs more time than
/// the memory is worth (4096 sections keep ~15 MB of tables).
pub(crate) const DEFAULT_COMPACT_ABOVE_SECTIONS: usize = 4096;

impl Default for PlannerOptions {
    fn default() -> Self {
        PlannerOptions {
            knot_spacing: None,
            knots: None,
            retract: DEFAULT_RETRACT,
            tolerance: DEFAULT_TOLERANCE,
            max_scans: DEFAULT_MAX_SCANS,
            kind: PlannerKind::Heuristic,
            coarse_to_fine: true,
            graded_knots: true,
            window_moves: true,
            all_levels: false,
            warm_start_reference: false,
            neighbour_start: true,
            straight_fast_path: false,
            record_scans: true,
            reference_step_u: None,
            reference_intervals: None,
            compact_above_sections: DEFAULT_COMPACT_ABOVE_SECTIONS,
            batch_sections: DEFAULT_BATCH_SECTIONS,
            sections_done: SectionCounter::default(),
        }
    }
}

/// One scan (the paper's Table 1 row). With several sections, `duration_s` is the program
/// total after that scan number (finished sections at their final time) and `knot_ud` the
/// sections' knot speeds concatenated (empty unless [`PlannerOptions::record_scans`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ScanRecord {
    /// Scan number, from 1.
    pub scan: usize,
    /// Planned duration after the scan (s).
    pub duration_s: f64,
    /// Knot speeds u̇ (stage units/s).
    pub knot_ud: Vec<f64>,
    /// Spans of the level this scan ran on (of the first section still scanning).
    pub spans: usize,
}

/// Per-section statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionStats {
    /// The section's parameter interval [u₀, u₁].
    pub u_range: (f64, f64),
    /// Planned time of the section (s).
    pub duration_s: f64,
    /// Reference (time-optimal, velocity/acceleration-type) time; NaN when not computed.
    pub optimal_s: f64,
    /// Lower bound under every limit ([`crate::bound::section_bound_s`]); NaN when unknown.
    pub bound_s: f64,
    /// Knot spans of the finest level.
    pub spans: usize,
    /// Scans run over all levels.
    pub scans: usize,
    /// Feasibility trials of the knot search.
    pub trials: usize,
    /// Highest excess max(U_v, √U_a, ∛U_j, …) of any limit on the search samples (≤ 1).
    pub peak_excess: f64,
}

/// Wall time (seconds) of each phase of a job. The planner fills `reference_s` and
/// `search_s` (its own dense verification and local repair included); the pipeline adds the
/// servo-rate check (`verification_s`) and the emitter `emission_s`.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct PlanningPhases {
    /// The time-optimal reference of every section.
    pub reference_s: f64,
    /// The knot search of every section, with its dense check and local repairs.
    pub search_s: f64,
    /// Sampling at the servo rate, the independent check, and its repairs.
    pub verification_s: f64,
    /// Writing the setpoints.
    pub emission_s: f64,
}

/// The planned program.
#[derive(Default)]
pub struct Plan {
    /// Moves and holds in timeline order.
    pub sections: Vec<Section>,
    /// Total time including holds.
    pub duration_s: f64,
    /// The reference lower bound (moves only, plus the same holds); NaN if unavailable.
    pub optimal_s: f64,
    /// A lower bound on the duration under every limit (moves: [`crate::bound::section_bound_s`],
    /// plus the same holds); NaN if unavailable.
    pub bound_s: f64,
    /// Each move section's lower bound ([`crate::bound::section_bound_s`]), in order, for
    /// every planner kind (`section_stats` is the heuristic's only).
    pub section_bounds_s: Vec<f64>,
    /// How many knots (control values) the sections' profiles have in all.
    pub knot_count: usize,
    /// (u, u̇) of every knot (Greville abscissa, control value^(1/m)); empty unless
    /// [`PlannerOptions::record_scans`].
    pub knots: Vec<(f64, f64)>,
    /// The planned duration after each scan.
    pub scans: Vec<ScanRecord>,
    /// (u, u̇) of the optimum (empty unless [`PlannerOptions::record_scans`]).
    pub reference: Vec<(f64, f64)>,
    /// Repairs applied after the search, described.
    pub repairs: Vec<String>,
    /// Wall time of the planner (reference and search), seconds.
    pub planning_s: f64,
    /// Where the time went, phase by phase.
    pub phases: PlanningPhases,
    /// Per-section results, in path order.
    pub section_stats: Vec<SectionStats>,
    /// Rest exponent m of the profiles.
    pub rest_exponent: f64,
}

/// Why planning failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// An option is out of its range.
    #[error("invalid planner option `{name}`: {reason}")]
    InvalidOption {
        /// The option's field name.
        name: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
    /// A limit fails even standing still (u̇ = 0).
    #[error(
        "the {constraint} limit fails even at rest at u = {u:.6} ({utilisation:.4}× the limit)"
    )]
    InfeasibleAtRest {
        /// Where (path parameter).
        u: f64,
        /// Name of the failing constraint.
        constraint: &'static str,
        /// Its utilisation (> 1).
        utilisation: f64,
    },
    /// No feasible profile could be found near a point, even after every repair.
    #[error(
        "no feasible profile near u = {u:.6}: {constraint} at {utilisation:.4}× the limit after every repair"
    )]
    Infeasible {
        /// Where (path parameter).
        u: f64,
        /// Name of the failing constraint.
        constraint: &'static str,
        /// Its utilisation (> 1).
        utilisation: f64,
    },
    /// The cancel flag of [`crate::planner::plan_batched`] was set (SIGINT, SIGTERM).
    #[error("interrupted by a signal; no output was written")]
    Interrupted,
}
