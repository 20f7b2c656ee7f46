//! Planning one section (rest to rest): coarse-to-fine levels of the knot scan.
//!
//! Level ℓ has about S₀·2^ℓ spans (the last exactly the requested count). The knots of each
//! level are placed where the motion spends its time ([`knots::place`]): the coarsest by the
//! time ∫du/u̇ of the reference optimum, each finer one by the time of the coarser level's own
//! profile, so a short move's knots crowd toward its rest ends (its jerk…crackle ramps spend
//! most of the time on the first and last few per cent of the length). The coarsest level
//! starts cold (all interior knots 0, the paper's step 1) or from the reference optimum
//! (control point i ← (w·min u̇_ref over the support of Nᵢ)^m, so g stays under the reference
//! curve); each finer level starts from the coarser profile (exact knot insertion where the
//! knots nest, else its values at the Greville abscissae). A start that violates a limit is
//! repaired locally ([`super::repair`]). Each level scans until stalled ([`super::level`]).
//! The finest profile is verified densely ([`super::verify`]).

use super::bspline::KnotVector;
use super::feasibility::Checker;
use super::knots;
use super::level;
use super::repair::repair_local;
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
/// Points per span of the finest level on which a coarser profile's time is tabulated for
/// placing that level's knots.
const TIME_TABLE_PER_SPAN: usize = 32;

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
    /// Knots placed by time (reference, then the coarser level) or curvature (off: uniform).
    pub graded_knots: bool,
    /// Window (smooth bump) moves when single-knot scans stall.
    pub window_moves: bool,
    /// Start the coarsest level from the reference optimum (a single level).
    pub warm_start: bool,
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

/// Spans of the coarse-to-fine levels, coarsest first: halving from `finest` while at least
/// [`COARSEST_SPANS`] remain.
fn level_spans(finest: usize, coarse_to_fine: bool) -> Vec<usize> {
    let mut out = vec![finest];
    let mut s = finest;
    while coarse_to_fine && s.div_ceil(2) >= COARSEST_SPANS && s > COARSEST_SPANS {
        s = s.div_ceil(2);
        out.push(s);
    }
    out.reverse();
    out
}

/// The knots of a level with `spans` spans: by the time of the coarser level's profile when
/// there is one, else of the reference, else by curvature (uniform when not graded).
fn level_knots(
    toolpath: &Toolpath,
    (a, b): (f64, f64),
    spans: usize,
    cfg: &SectionConfig,
    coarser: Option<&(KnotVector, Vec<f64>)>,
    reference: Option<&[(f64, f64)]>,
    m: f64,
) -> KnotVector {
    if !cfg.graded_knots {
        return KnotVector::uniform(a, b, spans);
    }
    let own;
    let timing = match coarser {
        Some((kv, c)) => {
            own = knots::profile_curve(kv, c, m, TIME_TABLE_PER_SPAN * spans);
            Some(own.as_slice())
        }
        None => reference,
    };
    let share = knots::time_share(cfg.order_k);
    knots::place(toolpath, a, b, spans, timing.map(|t| (t, share)))
}

/// Plans the section [a, b]; `reference` is the time-optimal curve (u, u̇) when known.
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
    let mut scan_no = 0usize;
    let warm = reference.filter(|r| cfg.warm_start && !r.is_empty());
    let finest_spans = cfg.spans.max(MIN_SPANS);
    let levels = level_spans(finest_spans, cfg.coarse_to_fine && warm.is_none());
    let mut st_final = None;
    for (level, &spans) in levels.iter().enumerate() {
        let kv = level_knots(
            toolpath,
            (a, b),
            spans,
            cfg,
            prev.as_ref(),
            reference,
            chk.m,
        );
        let n = kv.controls();
        let mut c = match (&prev, warm) {
            (Some((pkv, pc)), _) => pkv
                .refine(pc, &kv)
                .unwrap_or_else(|| (0..n).map(|i| pkv.eval(pc, kv.greville(i), 1)[0]).collect()),
            (None, Some(r)) => from_reference(&kv, r, chk.m),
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
        let finest = level + 1 == levels.len();
        let run = level::converge(&mut st, cfg, scale.powf(chk.m), &mut scan_no, finest);
        trials += run.trials;
        scans.extend(run.scans);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Halving from the finest while at least `COARSEST_SPANS` remain, coarsest first.
    #[test]
    fn levels_halve_down_to_the_coarsest() {
        let cases: [(usize, bool, &[usize]); 6] = [
            (32, true, &[8, 16, 32]),
            (256, true, &[8, 16, 32, 64, 128, 256]),
            (100, true, &[13, 25, 50, 100]),
            (8, true, &[8]),
            (3, true, &[3]),
            (256, false, &[256]),
        ];
        for (finest, coarse_to_fine, want) in cases {
            assert_eq!(level_spans(finest, coarse_to_fine), want, "{finest}");
        }
    }
}
