//! Planning one section (rest to rest): coarse-to-fine levels of the knot scan.
//!
//! Level ℓ has S₀·2^ℓ spans (the last exactly the requested count). The coarsest level starts
//! cold (all interior knots 0, the paper's step 1) or from the reference optimum (control
//! point i ← (w·min u̇_ref over the support of Nᵢ)^m, so g stays under the reference curve);
//! each finer level starts from the coarser profile evaluated at its Greville abscissae
//! (variation-diminishing approximation). A warm start that violates a limit is repaired
//! locally ([`super::repair`]). Each level scans until the time improves by less than the
//! tolerance (relative), alternating the scan direction; window moves follow every scan.
//! The finest profile is verified densely ([`super::verify`]).

use super::bspline::KnotVector;
use super::feasibility::Checker;
use super::knots;
use super::repair::repair_local;
use super::search::{self, ScanParams};
use super::state::{State, violates};
use super::verify::{Violation, verify_and_repair};
use crate::kinematics::UMotion;
use crate::path::Toolpath;

/// Spans of the coarsest level (when coarse-to-fine is on).
pub(crate) const COARSEST_SPANS: usize = 8;
/// Fewest spans of any section (two end spans with the singular quadrature and one between).
pub(crate) const MIN_SPANS: usize = 3;
/// Local repair rounds for a warm start.
const WARM_REPAIR_ROUNDS: usize = 8;
/// Fraction of the reference speed used for the warm start.
const REFERENCE_WARM_FRACTION: f64 = 0.97;
/// Scans of a level whose time stays infinite before it gives up.
const MAX_INFINITE_SCANS: usize = 3;
/// Window half-widths (in knots) of the window moves, narrow to wide.
const WINDOW_HALF_WIDTHS: [usize; 2] = [2, 6];

/// Settings for one section.
#[derive(Debug, Clone)]
pub struct SectionConfig {
    /// Knot spans of the finest level.
    pub spans: usize,
    /// Retraction ρ ∈ (0, 1]: x ← x₀ + ρ(x_max − x₀).
    pub retract: f64,
    /// Relative time improvement below which a level stops scanning.
    pub tolerance: f64,
    /// Scans per level at most.
    pub max_scans: usize,
    /// Converge on few knots first and double (off: a single level).
    pub coarse_to_fine: bool,
    /// Knots denser where the curvature is high (off: uniform).
    pub curvature_knots: bool,
    /// Window (smooth bump) moves after each scan.
    pub window_moves: bool,
    /// Servo period (s) at which the result is verified.
    pub period_s: f64,
    /// Highest limited derivative order k (2 … 5) of the stage.
    pub order_k: usize,
    /// The reference's peak u̇ on this section, when known: the scale of a cold knot's first
    /// step (a few-nm move is thousands of times slower than the stage's velocity limit, and a
    /// step at that scale would never find a feasible value above 0).
    pub speed_hint: Option<f64>,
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
    pub(crate) knots: Vec<(f64, f64)>,
    pub(crate) scans: Vec<ScanRec>,
    pub(crate) repairs: Vec<String>,
    pub(crate) trials: usize,
    pub(crate) peak_utilisation: f64,
}

/// Why a section could not be planned.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum SectionError {
    /// Even at rest a constraint fails (e.g. outside the travel).
    AtRest(Violation),
    /// The verified profile still violates a limit after every repair.
    Unrepairable(Violation),
}

/// Speed scale: the u̇ at which the first-order constraints bind on a few samples.
fn speed_scale(st: &State) -> f64 {
    let mut best = f64::INFINITY;
    let stride = (st.set.len() / 64).max(1);
    for i in (0..st.set.len()).step_by(stride) {
        let u = st
            .chk
            .excess(&st.set.path[i], &UMotion([1.0, 0.0, 0.0, 0.0, 0.0]));
        if u > 0.0 && u.is_finite() {
            best = best.min(1.0 / u);
        }
    }
    if best.is_finite() { best } else { 1.0 }
}

fn rest_check(st: &State) -> Result<(), SectionError> {
    for p in &st.set.path {
        for c in st.chk.constraints {
            let u = c.utilisation(p, &UMotion::at_rest());
            if violates(u) {
                return Err(SectionError::AtRest(Violation {
                    u: p.u,
                    utilisation: u,
                    excess: f64::INFINITY,
                    constraint: c.name(),
                }));
            }
        }
    }
    Ok(())
}

/// Control points under the reference curve (u, u̇) for a knot vector.
fn from_reference(kv: &KnotVector, reference: &[(f64, f64)], m: f64) -> Vec<f64> {
    let n = kv.controls();
    let mut c = vec![0.0; n];
    for (i, ci) in c.iter_mut().enumerate().take(n - 1).skip(1) {
        let (lo, hi) = (kv.knot(i + 2), kv.knot(i + 4));
        let a = reference.partition_point(|p| p.0 < lo);
        let b = reference.partition_point(|p| p.0 <= hi);
        let min = reference[a.saturating_sub(1)..b.min(reference.len())]
            .iter()
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min);
        if min.is_finite() && min > 0.0 {
            *ci = (REFERENCE_WARM_FRACTION * min).powf(m);
        }
    }
    c
}

/// Plans the section [a, b].
pub(crate) fn plan_section(
    toolpath: &Toolpath,
    (a, b): (f64, f64),
    chk: &Checker,
    cfg: &SectionConfig,
    reference: Option<&[(f64, f64)]>,
) -> Result<SectionOutcome, SectionError> {
    let mut scans = Vec::new();
    let mut repairs = Vec::new();
    let mut trials = 0;
    let mut prev: Option<(KnotVector, Vec<f64>)> = None;
    let mut global_scan = 0usize;
    let finest = knots::place(
        toolpath,
        a,
        b,
        cfg.spans.max(MIN_SPANS),
        cfg.curvature_knots,
    );
    let levels = if cfg.coarse_to_fine && reference.is_none() {
        knots::levels(&finest, COARSEST_SPANS)
    } else {
        vec![finest]
    };
    let mut st_final = None;
    for (level, kv) in levels.into_iter().enumerate() {
        let n = kv.controls();
        let spans = kv.spans();
        let mut c = match (&prev, reference) {
            (Some((pkv, pc)), _) => pkv
                .refine(pc, &kv)
                .unwrap_or_else(|| (0..n).map(|i| pkv.eval(pc, kv.greville(i), 1)[0]).collect()),
            (None, Some(r)) if !r.is_empty() => from_reference(&kv, r, chk.m),
            _ => vec![0.0; n],
        };
        c[0] = 0.0;
        c[n - 1] = 0.0;
        let mut st = State::new(toolpath, kv, c, chk);
        if level == 0 {
            rest_check(&st)?;
        }
        if repair_local(&mut st, WARM_REPAIR_ROUNDS).is_none() {
            // Last resort for a warm start: a uniform slow-down by the worst excess (exact for
            // time scaling); the scans then raise the profile again.
            let worst = super::repair::span_excess(&st)
                .into_iter()
                .fold(1.0, f64::max);
            let f = (1.0 - super::state::SEARCH_MARGIN) / worst;
            repairs.push(format!(
                "warm start of level {level} ({spans} spans) not repairable locally; slowed by {f:.5}"
            ));
            let factor = vec![f; st.controls()];
            super::repair::lower(&mut st, &factor);
        }
        let scale = match cfg.speed_hint {
            Some(h) if h > 0.0 && h.is_finite() => h.min(speed_scale(&st)),
            _ => speed_scale(&st),
        };
        let params = |forward: bool| ScanParams {
            retract: cfg.retract,
            g_scale: scale.powf(chk.m),
            forward,
        };
        let mut last = st.time();
        let mut infinite_scans = 0;
        for _ in 0..cfg.max_scans.max(1) {
            let p = params(global_scan.is_multiple_of(2));
            global_scan += 1;
            trials += search::scan(&mut st, &p);
            if cfg.window_moves {
                for half in WINDOW_HALF_WIDTHS {
                    if st.controls() > 2 * half + 2 {
                        trials += search::window_scan(&mut st, &p, half, half.div_ceil(2));
                    }
                }
            }
            let t = st.time();
            scans.push(ScanRec {
                spans,
                duration_s: t,
                knot_ud: st.knot_ud(),
            });
            // A level whose time stays infinite (some knot cannot leave 0) stops after a few
            // scans instead of running to `max_scans`: the next level or the caller decides.
            infinite_scans = if t.is_finite() { 0 } else { infinite_scans + 1 };
            let done = (last.is_finite() && last - t <= cfg.tolerance * last)
                || infinite_scans >= MAX_INFINITE_SCANS;
            last = t;
            if done {
                break;
            }
        }
        prev = Some((st.kv.clone(), st.c.clone()));
        st_final = Some(st);
    }
    let mut st = st_final.expect("at least one level");
    let fixes = verify_and_repair(toolpath, &mut st, cfg.period_s, cfg.order_k)
        .map_err(SectionError::Unrepairable)?;
    repairs.extend(fixes);
    let peak = super::repair::span_excess(&st)
        .into_iter()
        .fold(0.0, f64::max);
    Ok(SectionOutcome {
        duration_s: st.time(),
        knots: st.knots(),
        kv: st.kv.clone(),
        c: st.c.clone(),
        scans,
        repairs,
        trials,
        peak_utilisation: peak,
    })
}
