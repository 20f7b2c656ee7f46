//! Planning one section (rest to rest): coarse-to-fine levels of the knot scan.
//!
//! Level ℓ has about S₀·2^ℓ spans (the last exactly the requested count). The knots of each
//! level are placed where the motion spends its time (`knot_placement::place`): the coarsest by the
//! time ∫du/u̇ of the reference optimum, each finer one by the time of the coarser level's own
//! profile, so a short move's knots crowd toward its rest ends (its jerk…crackle ramps spend
//! most of the time on the first and last few per cent of the length). The coarsest level
//! starts cold (all interior knots 0, the paper's step 1) or from the reference optimum
//! (control point i ← (w·min u̇_ref over the support of Nᵢ)^m, so g stays under the reference
//! curve); each finer level starts from the coarser profile (exact knot insertion where the
//! knots nest, as they do from `NEST_FROM_SPANS` spans on velocity/acceleration stages, where
//! the finer knots split the coarser spans; else its values at the Greville abscissae). A
//! start that violates a limit is repaired locally ([`crate::planner::finish::repair`]). Each level scans until
//! stalled ([`crate::planner::search::level_scans`]); refining stops after a nested level that gained less than the
//! tolerance (that level is converged at the finest tolerance instead).
//! The finest profile is verified densely, re-searched where the check finds peaks between
//! the search samples ([`crate::planner::finish::relearn`]).

use crate::kinematics::UMotion;
use crate::path::Toolpath;
use crate::planner::driver::neighbour;
use crate::planner::feasibility::checker::Checker;
use crate::planner::feasibility::margin::violates;
use crate::planner::finish::relearn::finish;
use crate::planner::finish::repair::{repair_local, slow_uniformly};
use crate::planner::finish::verify::Violation;
use crate::planner::search::level_scans;
use crate::planner::search::state::State;
use crate::planner::section_types::{
    SectionConfig, SectionError, SectionOutcome, WARM_REPAIR_ROUNDS,
};
use crate::planner::spline::basis::KnotVector;
use crate::planner::spline::knot_placement;

/// Spans of the coarsest level (when coarse-to-fine is on).
pub(crate) const COARSEST_SPANS: usize = 8;
/// Fewest spans of any section (two end spans with the singular quadrature and one between).
pub(crate) const MIN_SPANS: usize = 3;
/// Fraction of the reference speed used for the warm start.
const REFERENCE_WARM_FRACTION: f64 = 0.97;
/// Points per span of the finest level on which a coarser profile's time is tabulated for
/// placing that level's knots.
const TIME_TABLE_PER_SPAN: usize = 32;
/// Points per span of the coarser level on which its profile's time is tabulated for
/// splitting its spans.
const NESTED_TIME_TABLE_PER_SPAN: usize = 8;
/// A level whose coarser level has at least this many spans splits that level's spans
/// (`knot_placement::split`) instead of placing its knots afresh: its start is then the coarser profile
/// exactly, where fresh knots carried it over by values and lost part of the coarser level's
/// gain; below it fresh placement by the finer profile's time still pays. Only on
/// velocity/acceleration stages (history: docs/planner.md, design log).
const NEST_FROM_SPANS: usize = 600;
/// …and only once the coarser level gained (or lost) less than this (relative) on its own
/// predecessor: until then the time distribution that placed the coarser knots was still
/// moving, and fresh knots follow the better profile (history: docs/planner.md, design log).
const NEST_BELOW_GAIN: f64 = 1e-3;
/// On stages limiting jerk or higher, refining stops after a level that gained less than this
/// (relative) on its coarser level: each doubling buys about a third of the previous one, and
/// a finer level's start (the coarser profile's values at its Greville abscissae) lies under
/// the coarser profile, so one after a small gain often ends slower than the level before it
/// at twice the cost (history: docs/design.md, design log).
const REFINE_BELOW_GAIN: f64 = 1e-2;
/// …once the level has at least this many spans: a coarse level's small gain says little (on
/// a short move both levels can be far from the limits, on `dxf2gcode_join` stopping there
/// made the plan 6× slower).
const REFINE_STOP_MIN_SPANS: usize = 512;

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

/// The g scale of a cold knot's first step: the speed scale, capped by the reference's peak
/// speed when known ([`SectionConfig::speed_hint`]), as g = u̇^m.
fn cold_step_scale(st: &State, cfg: &SectionConfig) -> f64 {
    let scale = match cfg.speed_hint {
        Some(h) if h > 0.0 && h.is_finite() => h.min(speed_scale(st)),
        _ => speed_scale(st),
    };
    scale.powf(st.chk.m)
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

/// The coarser profile (`pkv`, `pc`) on the knots `kv`: exact where they nest (knot
/// insertion), else its values at `kv`'s Greville abscissae (cᵢ = g(ξᵢ): under a concave g,
/// which leaves the scans room to shape it, but over every convex dip by O(h²·g'')).
fn carried_onto(pkv: &KnotVector, pc: &[f64], kv: &KnotVector) -> Vec<f64> {
    pkv.refine(pc, kv).unwrap_or_else(|| {
        (0..kv.controls())
            .map(|i| pkv.eval(pc, kv.greville(i), 1)[0])
            .collect()
    })
}

/// A closer start than [`carried_onto`]'s `values`: the lesser of them and the coarser
/// profile's interpolant at the Greville abscissae of `kv` ([`crate::planner::spline::transfer`]), never
/// negative, ends pinned; None if the interpolation fails. Used where the values' overshoot
/// cannot be repaired locally; not the first choice, since starting every knot at its limit
/// lets the scans stall earlier (history: docs/planner.md, design log).
fn interpolated_start(
    (pkv, pc): (&KnotVector, &[f64]),
    kv: &KnotVector,
    values: &[f64],
) -> Option<Vec<f64>> {
    let interpolant = crate::planner::spline::transfer::interpolate(kv, |u| pkv.eval(pc, u, 1)[0])?;
    let mut c: Vec<f64> = interpolant
        .into_iter()
        .zip(values)
        .map(|(x, &v)| x.min(v).max(0.0))
        .collect();
    let n = c.len();
    c[0] = 0.0;
    c[n - 1] = 0.0;
    Some(c)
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

/// What a level of time `time` gained on the coarser level's `coarser_time`, relative to its
/// own; +∞ where either time is not finite (the first level, a level that cannot leave 0).
fn relative_gain(coarser_time: f64, time: f64) -> f64 {
    let gain = (coarser_time - time) / time;
    if gain.is_finite() {
        gain
    } else {
        f64::INFINITY
    }
}

/// Does the level of `spans` spans after the coarser `coarse` split its spans (see
/// [`NEST_FROM_SPANS`] and [`NEST_BELOW_GAIN`]; `coarse_gain`: what the coarser level gained
/// on its own predecessor, relative)?
fn nests(cfg: &SectionConfig, (coarse, coarse_gain): (&KnotVector, f64), spans: usize) -> bool {
    cfg.graded_knots
        && cfg.order_k <= 2
        && coarse.spans() >= NEST_FROM_SPANS
        && coarse_gain.abs() <= NEST_BELOW_GAIN
        && spans > coarse.spans()
        && spans <= 2 * coarse.spans()
}

/// Does refining stop after a level that gained `gain` (relative) on its coarser level (see
/// [`REFINE_BELOW_GAIN`]; `level` counts from 0, the coarsest, which gained nothing yet)?
fn refining_stalls(cfg: &SectionConfig, (level, spans): (usize, usize), gain: f64) -> bool {
    cfg.order_k > 2
        && !cfg.all_levels
        && level > 0
        && spans >= REFINE_STOP_MIN_SPANS
        && gain < REFINE_BELOW_GAIN
}

/// The knots of a level with `spans` spans: by the time of the coarser level's profile when
/// there is one (its spans split when `nested`, see [`nests`]), else of the reference, else by
/// curvature (uniform when not graded).
fn level_knots(
    toolpath: &Toolpath,
    (a, b): (f64, f64),
    spans: usize,
    cfg: &SectionConfig,
    (coarser, nested): (Option<&(KnotVector, Vec<f64>)>, bool),
    reference: Option<&[(f64, f64)]>,
    m: f64,
) -> KnotVector {
    if !cfg.graded_knots {
        return KnotVector::uniform(a, b, spans);
    }
    let share = knot_placement::time_share(cfg.order_k);
    if let Some((kv, c)) = coarser.filter(|_| nested) {
        let own = knot_placement::profile_curve_per_span(kv, c, m, NESTED_TIME_TABLE_PER_SPAN);
        return knot_placement::split(toolpath, kv, spans, Some((&own, share)));
    }
    let own;
    let timing = match coarser {
        Some((kv, c)) => {
            own = knot_placement::profile_curve(kv, c, m, TIME_TABLE_PER_SPAN * spans);
            Some(own.as_slice())
        }
        None => reference,
    };
    knot_placement::place(toolpath, a, b, spans, timing.map(|t| (t, share)))
}

/// Plans the section [a, b]; `reference` is the time-optimal curve (u, u̇) when known; `seed`
/// a similar section's profile to start from ([`crate::planner::driver::neighbour`]), which replaces the
/// coarse-to-fine levels by one refining level when it can be scaled to the limits.
pub(crate) fn plan_section(
    toolpath: &Toolpath,
    (a, b): (f64, f64),
    chk: &Checker,
    cfg: &SectionConfig,
    reference: Option<&[(f64, f64)]>,
    seed: Option<&neighbour::Seed>,
) -> Result<SectionOutcome, SectionError> {
    if let Some(o) = cfg
        .straight
        .and_then(|bounds| straight_outcome(toolpath, (a, b), chk, cfg, &bounds))
    {
        return Ok(o);
    }
    if let Some((st, learned)) = seed.and_then(|s| seeded_state(toolpath, (a, b), chk, s)) {
        return refine_seeded(toolpath, st, cfg, learned);
    }
    let mut scans = Vec::new();
    let mut repairs = Vec::new();
    let mut trials = 0;
    let mut prev: Option<(KnotVector, Vec<f64>)> = None;
    let mut coarser: Option<(KnotVector, Vec<f64>)> = None;
    let mut scan_no = 0usize;
    let warm = reference.filter(|r| cfg.warm_start && !r.is_empty());
    let finest_spans = cfg.spans.max(MIN_SPANS);
    let levels = level_spans(finest_spans, cfg.coarse_to_fine && warm.is_none());
    let mut st_final = None;
    let mut g_scale = 1.0;
    let geometry: std::sync::Arc<[crate::planner::feasibility::samples::GeometryPoint]> =
        crate::planner::feasibility::samples::section_geometry(toolpath, (a, b)).into();
    let (mut prev_time, mut prev_gain) = (f64::INFINITY, f64::INFINITY);
    for (level, &spans) in levels.iter().enumerate() {
        let nested = prev
            .as_ref()
            .is_some_and(|(pkv, _)| nests(cfg, (pkv, prev_gain), spans));
        let kv = level_knots(
            toolpath,
            (a, b),
            spans,
            cfg,
            (prev.as_ref(), nested),
            reference,
            chk.m,
        );
        let n = kv.controls();
        let mut c = match (&prev, warm) {
            (Some((pkv, pc)), _) => carried_onto(pkv, pc, &kv),
            (None, Some(r)) => from_reference(&kv, r, chk.m),
            _ => vec![0.0; n],
        };
        c[0] = 0.0;
        c[n - 1] = 0.0;
        // The coarser level's state is this level's start no more (`prev` holds its profile):
        // freed before this one's samples are formed, not held beside them.
        drop(st_final.take());
        let mut st = State::with_geometry(toolpath, kv, c, chk, (&[], geometry.clone()));
        if level == 0 {
            rest_check(&st)?;
        }
        if let Some(f) = repair_start(&mut st, prev.as_ref()) {
            repairs.push(format!(
                "warm start of level {level} ({spans} spans) not repairable locally; slowed by {f:.5}"
            ));
        }
        let finest = level + 1 == levels.len();
        g_scale = cold_step_scale(&st, cfg);
        let run = level_scans::converge(&mut st, cfg, g_scale, &mut scan_no, (finest, None));
        trials += run.trials;
        scans.extend(run.scans);
        prev_gain = relative_gain(prev_time, st.time());
        prev_time = st.time();
        // A nested level starts at the coarser level's time, so what it gained is what
        // refining bought; once that is below the tolerance, finer levels (each buying less:
        // on the Lissajous every doubling about a third of the previous one) are not worth
        // their cost, and this level becomes the finest. One that lost time (a repair of its
        // start) keeps refining, except on jerk…crackle stages past `REFINE_STOP_MIN_SPANS`
        // (`refining_stalls`), where the coarser profile is then taken back if faster.
        let bought_little = (0.0..=cfg.tolerance).contains(&prev_gain);
        let stop = !finest
            && ((nested && !cfg.all_levels && bought_little)
                || refining_stalls(cfg, (level, spans), prev_gain));
        if stop {
            let run = level_scans::converge(&mut st, cfg, g_scale, &mut scan_no, (true, None));
            trials += run.trials;
            scans.extend(run.scans);
        }
        coarser = prev.replace((st.kv.clone(), st.c.clone()));
        st_final = Some(st);
        if stop {
            break;
        }
    }
    let mut st = st_final.expect("at least one level");
    if prev_gain < 0.0
        && cfg.order_k > 2
        && let Some(back) = coarser_if_faster(toolpath, chk, cfg, (&mut st, coarser), &geometry)
    {
        trials += back.1.trials;
        scans.extend(back.1.scans);
        st = back.0;
    }
    finish(
        toolpath,
        st,
        cfg,
        g_scale,
        (scans, repairs, trials),
        Vec::new(),
    )
}

/// The coarser level's profile (`coarser`), converged at the finest tolerance, when it is
/// faster than the finest level's `st` (a finer level that ended slower, see
/// [`REFINE_BELOW_GAIN`]), with what its scans did; None when `st` is as fast.
fn coarser_if_faster<'a>(
    toolpath: &Toolpath,
    chk: &'a Checker<'a>,
    cfg: &SectionConfig,
    (st, coarser): (&mut State<'a>, Option<(KnotVector, Vec<f64>)>),
    geometry: &std::sync::Arc<[crate::planner::feasibility::samples::GeometryPoint]>,
) -> Option<(State<'a>, level_scans::LevelScans)> {
    let (kv, c) = coarser?;
    let mut back = State::with_geometry(toolpath, kv, c, chk, (&[], geometry.clone()));
    let g_scale = cold_step_scale(&back, cfg);
    let mut scan_no = 0;
    let run = level_scans::converge(&mut back, cfg, g_scale, &mut scan_no, (true, None));
    (back.time() < st.time()).then_some((back, run))
}

/// The fast path of a straight section ([`crate::bound::fast_path`]): its exact cascade when
/// that passes every constraint, else `None` (the section is searched).
fn straight_outcome(
    toolpath: &Toolpath,
    (a, b): (f64, f64),
    chk: &Checker,
    cfg: &SectionConfig,
    bounds: &[f64; 5],
) -> Option<SectionOutcome> {
    let (source, peak) = crate::bound::fast_path::plan_straight(
        toolpath,
        (a, b),
        bounds,
        chk.constraints,
        cfg.period_s,
    )?;
    let kv = KnotVector::uniform(a, b, MIN_SPANS);
    let c = vec![0.0; kv.controls()];
    Some(SectionOutcome {
        duration_s: source.profile().law().duration_s(),
        knots: Vec::new(),
        kv,
        c,
        scans: Vec::new(),
        repairs: Vec::new(),
        trials: 0,
        peak_utilisation: peak,
        last_raise: Vec::new(),
        learned: Vec::new(),
        exact: Some(std::sync::Arc::new(source)),
    })
}

/// Makes a level's start feasible on its search samples: repaired locally; else started
/// again from [`interpolated_start`] (a coarser level's profile) if that repairs locally; else
/// (last resort) slowed uniformly by the worst excess (exact for time scaling; the scans then
/// raise the profile again), whose factor is returned.
fn repair_start(st: &mut State, coarser: Option<&(KnotVector, Vec<f64>)>) -> Option<f64> {
    if repair_local(st, WARM_REPAIR_ROUNDS).is_some() {
        return None;
    }
    // A failed local repair leaves the start as it was: `st.c` holds the values. The
    // interpolated start replaces them only if it repairs locally; else the values are slowed
    // (the interpolant's excess can be far larger: on jscut_jsdc, built-in stage, slowing it
    // instead gave factors 0.88 for 0.98 and the plan 2.377 → 2.594 × the optimum).
    if let Some(c) = coarser.and_then(|(pkv, pc)| interpolated_start((pkv, pc), &st.kv, &st.c)) {
        let values = st.restart_with(c);
        if repair_local(st, WARM_REPAIR_ROUNDS).is_some() {
            return None;
        }
        st.restart_with(values);
    }
    Some(slow_uniformly(st).unwrap_or_else(|| {
        // No factor makes the start feasible (an unbounded excess): the level starts cold.
        crate::planner::finish::repair::lower(st, &vec![0.0; st.controls()]);
        0.0
    }))
}

/// The state of a section started from a similar section's profile (stretched onto [a, b],
/// scaled to the limits), with the seed's learned samples among its own (their u values are
/// returned), or None when the seed does not fit (no feasible scaling, a rest violation: the
/// cold path reports it).
fn seeded_state<'a>(
    toolpath: &Toolpath,
    (a, b): (f64, f64),
    chk: &'a Checker<'a>,
    seed: &neighbour::Seed,
) -> Option<(State<'a>, Vec<f64>)> {
    let kv = neighbour::stretched(&seed.kv, (a, b))?;
    let learned: Vec<f64> = seed.learned.iter().map(|f| a + f * (b - a)).collect();
    let mut st = State::with_samples(toolpath, kv, seed.c.clone(), chk, &learned);
    for (kind, raises) in seed.last_raise.iter().enumerate() {
        st.set_last_found_all(kind, raises);
    }
    if rest_check(&st).is_err() || !neighbour::scale_to_limits(&mut st) {
        return None;
    }
    repair_local(&mut st, WARM_REPAIR_ROUNDS)?;
    Some((st, learned))
}

/// One level of scans from a seeded start, then verification.
fn refine_seeded(
    toolpath: &Toolpath,
    mut st: State,
    cfg: &SectionConfig,
    learned: Vec<f64>,
) -> Result<SectionOutcome, SectionError> {
    let g_scale = cold_step_scale(&st, cfg);
    let mut scan_no = 0;
    let run = level_scans::converge(&mut st, cfg, g_scale, &mut scan_no, (true, None));
    let repairs = vec![];
    finish(
        toolpath,
        st,
        cfg,
        g_scale,
        (run.scans, repairs, run.trials),
        learned,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(order_k: usize, all_levels: bool) -> SectionConfig<'static> {
        SectionConfig {
            spans: 4096,
            retract: 0.63,
            tolerance: 1e-4,
            max_scans: 200,
            coarse_to_fine: true,
            graded_knots: true,
            window_moves: true,
            all_levels,
            warm_start: false,
            record_scans: false,
            speed_hint: None,
            period_s: 5e-5,
            order_k,
            cancel: None,
            straight: None,
        }
    }

    /// Refining stops after a small gain or a loss, only on jerk…crackle stages, only past
    /// the span floor, never on the coarsest level or with every level asked.
    #[test]
    fn refining_stops_after_a_small_gain_on_fine_jerk_levels() {
        let cases = [
            // (order_k, all_levels, level, spans, gain, stops)
            (5, false, 8, 2048, 4.8e-3, true),
            (5, false, 8, 2048, -1.6e-2, true),
            (3, false, 6, 512, 9.9e-3, true),
            (5, false, 8, 2048, 1.7e-2, false),
            (5, false, 5, 256, 1e-3, false),
            (5, false, 0, 4096, 0.0, false),
            (5, true, 8, 2048, 1e-3, false),
            (2, false, 8, 2048, 1e-3, false),
        ];
        for (order_k, all, level, spans, gain, want) in cases {
            let cfg = config(order_k, all);
            assert_eq!(
                refining_stalls(&cfg, (level, spans), gain),
                want,
                "k {order_k}, all {all}, level {level}, {spans} spans, gain {gain}"
            );
        }
    }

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
