//! The whole program: sections between rest points planned independently (in parallel with
//! rayon), holds for dwells and pauses between them, the reference beside the result.

use crate::constraints::{Constraint, axis_limits, for_stage};
use crate::path::Toolpath;
use crate::path::curve::Shape;
use crate::planner::driver::assemble::{BatchPlace, Keep, ReferenceResult, assemble};
use crate::planner::driver::neighbour;
use crate::planner::driver::section::plan_section;
use crate::planner::feasibility::checker::Checker;
use crate::planner::feasibility::joint::JointLimits;
use crate::planner::section_types::{SectionConfig, SectionError, SectionOutcome};
use crate::planner::types::*;
use crate::reference;
use crate::stage::Stage;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Computes the reference for (toolpath, section, constraints, grid step).
pub(crate) type ReferenceFn =
    dyn Fn(&Toolpath, (f64, f64), &[Box<dyn Constraint>], f64) -> ReferenceResult + Send + Sync;

/// What the planner needs from a stage.
pub struct PlanContext {
    pub(crate) constraints: Vec<Box<dyn Constraint>>,
    pub(crate) joint: JointLimits,
    /// Highest limited derivative order k (2 … 5); m = k/(k−1).
    pub(crate) order_k: usize,
    pub(crate) period_s: f64,
    /// The per-axis limits as they project onto lines ([`crate::bound`]).
    pub(crate) limits: crate::bound::AxisLimits,
    /// Computes the time-optimal reference of a section (`None`: no reference, no warm start).
    pub reference: Option<Box<ReferenceFn>>,
    /// The stage's ramp length min over axes of v²/a (stage units): twice the distance of a
    /// full acceleration ramp. Sections much shorter than it never reach full speed; it scales
    /// the reference grid's step floor and the knot count of short sections.
    pub ramp_length: f64,
}

impl PlanContext {
    /// The stage's constraints (`constraints::for_stage`), its per-axis limits for the
    /// sampled-joint check, its highest limited order and servo period.
    pub fn from_stage(stage: &Stage) -> Self {
        let mut limits = [[None; 6]; 3];
        for (o, _) in (1..6).zip(0..) {
            let per_axis = axis_limits(stage, o);
            for axis in 0..3 {
                limits[axis][o] = per_axis[axis];
            }
        }
        let ramp_length = stage
            .present_axes()
            .map(|(_, a)| a.velocity * a.velocity / a.acceleration)
            .filter(|l| l.is_finite() && *l > 0.0)
            .fold(f64::INFINITY, f64::min);
        PlanContext {
            ramp_length,
            constraints: for_stage(stage),
            joint: JointLimits::new(stage.period_s(), limits),
            order_k: stage.highest_limited_order(),
            period_s: stage.period_s(),
            limits: crate::bound::AxisLimits::of_stage(stage),
            reference: Some(Box::new(optimal_reference)),
        }
    }

    pub(crate) fn rest_exponent(&self) -> f64 {
        let k = self.order_k.clamp(2, 5) as f64;
        k / (k - 1.0)
    }
}

/// The reference grid is this many times finer than `reference::default_grid_step`: its time
/// converges from above as the grid is refined (checked at grid points with the interval's
/// ü), and on a sharp airfoil the default grid is still visibly high (history: docs/planner.md, design log).
const REFERENCE_REFINE: f64 = 10.0;

/// The reference grid step never falls below this fraction of the stage's ramp length
/// ([`PlanContext::ramp_length`]; 2.25 nm on the built-in stage): a 1 µm move needs no
/// 40,000 intervals, and `optimal_s` is unchanged to six digits with this floor.
const REFERENCE_STEP_FLOOR_REL: f64 = 5e-5;
/// …but every section keeps at least this many reference intervals.
const MIN_REFERENCE_INTERVALS: f64 = 256.0;
/// …and the step never exceeds this fraction of the ramp length (45 nm on the built-in
/// stage), so a long section is resolved as finely as a short one. The default intervals
/// alone spread over a section's length: ten laps of the Lissajous (6.1 mm) as one section had
/// `optimal_s` 8.9·10⁻⁶ high at 40,000 intervals (3.4·10⁻⁷ at 400,000), a hundred laps were
/// reported 0.06 % faster than the "optimum". Costs about 0.3 µs per interval…
const REFERENCE_STEP_CEIL_REL: f64 = 1e-3;
/// …up to this many intervals (a section over 90 mm on the built-in stage is resolved more
/// coarsely again: the grid's points hold ~200 bytes while it is built; a hundred Lissajous
/// laps, 1.36·10⁶ intervals, peak at the same RSS as with 10⁶, the planner's samples).
const MAX_CEILED_REFERENCE_INTERVALS: f64 = 2.0e6;

/// Grid step of the reference for a section of length `len`: the default refined
/// `REFERENCE_REFINE` times, floored by the ramp length, at least
/// `MIN_REFERENCE_INTERVALS` intervals, at most `REFERENCE_STEP_CEIL_REL` ramp lengths
/// unless that is more than `MAX_CEILED_REFERENCE_INTERVALS` intervals.
pub(crate) fn reference_step(toolpath: &Toolpath, (a, b): (f64, f64), ramp_length: f64) -> f64 {
    let fine = reference::default_grid_step(toolpath, (a, b)) / REFERENCE_REFINE;
    if !(ramp_length.is_finite() && ramp_length > 0.0) {
        return fine;
    }
    let floor = REFERENCE_STEP_FLOOR_REL * ramp_length;
    let ceiling =
        (REFERENCE_STEP_CEIL_REL * ramp_length).max((b - a) / MAX_CEILED_REFERENCE_INTERVALS);
    fine.max(floor.min((b - a) / MIN_REFERENCE_INTERVALS))
        .min(ceiling)
}

/// The bi-directional time-optimal reference (`reference::optimal`) as a [`ReferenceFn`].
fn optimal_reference(
    toolpath: &Toolpath,
    section: (f64, f64),
    constraints: &[Box<dyn Constraint>],
    step_u: f64,
) -> ReferenceResult {
    let r = reference::optimal(toolpath, section, constraints, step_u);
    (
        r.duration_s(),
        r.curve().to_vec(),
        Some(reference::boxed(r)),
    )
}

fn validate(o: &PlannerOptions) -> Result<(), PlanError> {
    let bad = |name, reason: &str| {
        Err(PlanError::InvalidOption {
            name,
            reason: reason.to_string(),
        })
    };
    if !(o.retract > 0.0 && o.retract <= 1.0) {
        return bad("retract", "must be in (0, 1]");
    }
    if !(o.tolerance > 0.0 && o.tolerance < 1.0) {
        return bad("tolerance", "must be in (0, 1)");
    }
    if o.max_scans == 0 {
        return bad("max_scans", "must be at least 1");
    }
    if o.knots
        .is_some_and(|k| k < crate::planner::driver::section::MIN_SPANS)
    {
        return bad("knots", "must be at least 3");
    }
    if o.knot_spacing.is_some_and(|s| !(s > 0.0 && s.is_finite())) {
        return bad("knot_spacing", "must be positive");
    }
    if o.reference_intervals
        .is_some_and(|n| n < MIN_REFERENCE_INTERVALS as usize)
    {
        return bad("reference_intervals", "must be at least 256");
    }
    if o.batch_sections == 0 {
        return bad("batch_sections", "must be at least 1");
    }
    Ok(())
}

/// Knot spans of a section: `--knots`, `--knot-spacing`, or by default from the work the
/// section holds: [`SPANS_PER_SEGMENT`] per toolpath segment (each joint and each piece's
/// curvature is a feature of the speed limit), at least [`DEFAULT_MIN_SPANS`] where the
/// reference optimum has a plateau (a cruise between ramps, whose ends need fine knots) and
/// [`DEFAULT_SHORT_SPANS`] (at most twice that) where it is a single start–stop bump (a move
/// shorter than a quarter of the stage's `ramp_length` whose optimum never reaches a plateau: one smooth
/// hump, however many pieces it has),
/// at most [`DEFAULT_MAX_SPANS`].
pub(crate) fn spans_for(
    toolpath: &Toolpath,
    (a, b): (f64, f64),
    o: &PlannerOptions,
    reference: Option<&[(f64, f64)]>,
    ramp_length: f64,
) -> usize {
    if let Some(k) = o.knots {
        return k;
    }
    if let Some(h) = o.knot_spacing {
        return ((b - a) / h)
            .ceil()
            .max(crate::planner::driver::section::MIN_SPANS as f64) as usize;
    }
    let segs = features_between(toolpath, a, b);
    let bump = b - a < BUMP_MAX_RAMP_FRACTION * ramp_length
        && reference.is_some_and(|r| plateau_fraction(r) < PLATEAU_MIN_FRACTION);
    if bump {
        (SPANS_PER_SEGMENT * segs).clamp(DEFAULT_SHORT_SPANS, 2 * DEFAULT_SHORT_SPANS)
    } else {
        (SPANS_PER_SEGMENT * segs).clamp(DEFAULT_MIN_SPANS, DEFAULT_MAX_SPANS)
    }
}

/// An exact arc is one piece however far it turns; it counts as one feature per this much of
/// its sweep, as many as the spline pieces of the same circle given as 72 points per turn.
const ARC_FEATURE_RAD: f64 = std::f64::consts::PI / 36.0;

/// Toolpath pieces in [a, b], an exact arc counted by its sweep ([`ARC_FEATURE_RAD`]).
fn features_between(toolpath: &Toolpath, a: f64, b: f64) -> usize {
    let first = toolpath.locate(a).min(toolpath.segments.len());
    let count: usize = toolpath.segments[first..]
        .iter()
        .take_while(|s| s.u_start < b)
        .map(|s| match &s.curve.shape {
            Shape::Arc(arc) => ((arc.sweep.abs() / ARC_FEATURE_RAD).ceil() as usize).max(1),
            Shape::Poly(_) => 1,
        })
        .sum();
    count.max(1)
}

/// Only sections shorter than this fraction of the ramp length can be single bumps (longer
/// ones keep the plateau count, which plans them faster) (history: docs/planner.md, design log).
const BUMP_MAX_RAMP_FRACTION: f64 = 0.25;
/// A reference whose speed is within this fraction of its peak is on its plateau…
const PLATEAU_SPEED_REL: f64 = 0.995;
/// …and a section with less than this fraction of its length there is a single bump.
const PLATEAU_MIN_FRACTION: f64 = 0.1;

/// Share of the section's length where the reference curve (u, u̇) stays near its peak.
fn plateau_fraction(curve: &[(f64, f64)]) -> f64 {
    let peak = peak_speed(curve);
    let (Some(first), Some(last)) = (curve.first(), curve.last()) else {
        return 0.0;
    };
    let len = last.0 - first.0;
    if !(peak > 0.0 && len > 0.0) {
        return 0.0;
    }
    let near = |p: &(f64, f64)| p.1 >= PLATEAU_SPEED_REL * peak;
    let on: f64 = curve
        .windows(2)
        .filter(|w| near(&w[0]) && near(&w[1]))
        .map(|w| w[1].0 - w[0].0)
        .sum();
    on / len
}

/// The largest u̇ of a reference curve (the section's speed scale: no plan is faster).
fn peak_speed(curve: &[(f64, f64)]) -> f64 {
    curve.iter().map(|p| p.1).fold(0.0, f64::max)
}

fn to_error(e: SectionError) -> PlanError {
    match e {
        SectionError::AtRest(v) => PlanError::InfeasibleAtRest {
            u: v.u,
            constraint: v.constraint,
            utilisation: v.utilisation,
        },
        SectionError::Unrepairable(v) => PlanError::Infeasible {
            u: v.u,
            constraint: v.constraint,
            utilisation: v.utilisation,
        },
    }
}

/// Plans `toolpath` for `stage`: every section between rest points, in timeline order with
/// the holds, verified at the stage's servo rate.
pub fn plan(
    toolpath: &Toolpath,
    stage: &Stage,
    options: &PlannerOptions,
) -> Result<Plan, PlanError> {
    plan_with(toolpath, &PlanContext::from_stage(stage), options)
}

/// Plans `toolpath` under the limits of `ctx`.
pub fn plan_with(
    toolpath: &Toolpath,
    ctx: &PlanContext,
    options: &PlannerOptions,
) -> Result<Plan, PlanError> {
    let mut whole = Plan::default();
    let never = AtomicBool::new(false);
    plan_batched(toolpath, ctx, options, &never, &mut |batch: Plan| {
        whole.append(batch);
        Ok::<(), PlanError>(())
    })?;
    whole.rest_exponent = ctx.rest_exponent();
    Ok(whole)
}

/// Plans `toolpath` batch by batch and hands each batch's [`Plan`] to `on_batch` in path
/// order: a batch is whole chains (runs of similar straight sections that seed each other) of at least
/// [`PlannerOptions::batch_sections`] sections (the time-optimal planner: one batch). The batches
/// [`Plan::append`]ed are the plan of [`plan_with`]; a caller that verifies and writes each
/// batch before the next keeps one batch's sections in memory, not the program's. Each
/// batch's `planning_s` and phases are its own wall times. `cancel` is looked at after a
/// batch's references, before each section and before each scan of a section's search: once
/// set, planning stops with [`PlanError::Interrupted`]. Each finished section adds one to
/// [`PlannerOptions::sections_done`].
pub fn plan_batched<E: From<PlanError>>(
    toolpath: &Toolpath,
    ctx: &PlanContext,
    options: &PlannerOptions,
    cancel: &AtomicBool,
    on_batch: &mut dyn FnMut(Plan) -> Result<(), E>,
) -> Result<(), E> {
    validate(options)?;
    if options.kind == PlannerKind::Optimal && ctx.reference.is_none() {
        return Err(PlanError::InvalidOption {
            name: "kind",
            reason: "no reference solver available".into(),
        }
        .into());
    }
    let sections = toolpath.sections();
    let keep = Keep {
        m: ctx.rest_exponent(),
        limits: ctx.limits.clone(),
        curves: options.record_scans,
        compact: sections.len() > options.compact_above_sections,
    };
    let mut consumed_rests = 0;
    let mut emit = |span: std::ops::Range<usize>, planned, started: Instant, reference_s| {
        let last = span.end == sections.len();
        let place = BatchPlace {
            consumed_rests: &mut consumed_rests,
            first_section: span.start,
            last,
        };
        let mut plan = assemble(toolpath, &sections[span], planned, place, &keep);
        plan.planning_s = started.elapsed().as_secs_f64();
        plan.phases.reference_s = reference_s;
        plan.phases.search_s = plan.planning_s - reference_s;
        on_batch(plan)
    };
    if options.kind == PlannerKind::Optimal || sections.is_empty() {
        let started = Instant::now();
        let mut reference_s = 0.0;
        let reference = if sections.is_empty() {
            Vec::new()
        } else {
            references(toolpath, ctx, options, &sections, &mut reference_s)
        };
        return emit(
            0..sections.len(),
            (Vec::new(), reference),
            started,
            reference_s,
        );
    }
    let chk = Checker::new(&ctx.constraints, &ctx.joint, (keep.m, options.tolerance));
    let (chains, lengths) = if options.neighbour_start {
        neighbour::chains(toolpath, &sections)
    } else {
        (
            (0..sections.len()).map(|k| k..k + 1).collect(),
            vec![None; sections.len()],
        )
    };
    let mut first = 0;
    while first < chains.len() {
        let started = Instant::now();
        let start = chains[first].start;
        let mut last = first;
        while last + 1 < chains.len() && chains[last].end - start < options.batch_sections {
            last += 1;
        }
        let batch = &chains[first..=last];
        let span = start..batch[batch.len() - 1].end;
        let mut reference_s = 0.0;
        let refs = references(
            toolpath,
            ctx,
            options,
            &sections[span.clone()],
            &mut reference_s,
        );
        if cancel.load(Ordering::Relaxed) {
            return Err(PlanError::Interrupted.into());
        }
        let planned = plan_chains(
            (toolpath, ctx, options, &chk),
            &sections,
            (batch, &lengths),
            refs,
            cancel,
        )?;
        emit(span, planned, started, reference_s)?;
        first = last + 1;
    }
    Ok(())
}

/// The references of `sections` (in parallel), their wall time added to `elapsed_s`.
fn references(
    toolpath: &Toolpath,
    ctx: &PlanContext,
    options: &PlannerOptions,
    sections: &[(f64, f64)],
    elapsed_s: &mut f64,
) -> Vec<Option<ReferenceResult>> {
    let started = Instant::now();
    let keep_profile = options.kind == PlannerKind::Optimal;
    let out = sections
        .par_iter()
        .map(|&(a, b)| {
            ctx.reference.as_ref().map(|f| {
                let step = options
                    .reference_step_u
                    .or_else(|| options.reference_intervals.map(|n| (b - a) / n as f64))
                    .unwrap_or_else(|| reference_step(toolpath, (a, b), ctx.ramp_length));
                let (t, curve, profile) = f(toolpath, (a, b), &ctx.constraints, step);
                (t, curve, profile.filter(|_| keep_profile))
            })
        })
        .collect();
    *elapsed_s += started.elapsed().as_secs_f64();
    out
}

/// The heuristic plan of the sections of `chains`, chain by chain in parallel (each chain in
/// order, a section seeded from a similar predecessor, [`neighbour`]). `reference` holds the
/// chains' sections' references in order; each chain owns its own, and once a section is
/// planned its reference curve is dropped unless recording (on 20,000 G1 moves the curves were
/// 80 MB) and its search memo once no successor can seed from it.
fn plan_chains(
    (toolpath, ctx, options, chk): (&Toolpath, &PlanContext, &PlannerOptions, &Checker),
    sections: &[(f64, f64)],
    (chains, lengths): (&[std::ops::Range<usize>], &[Option<f64>]),
    reference: Vec<Option<ReferenceResult>>,
    cancel: &AtomicBool,
) -> Result<(Vec<SectionOutcome>, Vec<Option<ReferenceResult>>), PlanError> {
    let mut all = reference.into_iter();
    let owned: Vec<Vec<Option<ReferenceResult>>> = chains
        .iter()
        .map(|chain| all.by_ref().take(chain.len()).collect())
        .collect();
    let per_chain: Vec<(Vec<SectionOutcome>, Vec<Option<ReferenceResult>>)> = chains
        .par_iter()
        .zip(owned)
        .map(|(chain, mut refs)| {
            let mut out: Vec<SectionOutcome> = Vec::with_capacity(chain.len());
            for (j, k) in chain.clone().enumerate() {
                if cancel.load(Ordering::Relaxed) {
                    return Err(PlanError::Interrupted);
                }
                let planned = &lengths[chain.start..k];
                let from = lengths[k].and_then(|len| neighbour::closest(planned, len));
                let seed = from
                    .map(|i| &out[i])
                    .filter(|o| o.exact.is_none())
                    .map(|o| neighbour::Seed {
                        kv: o.kv.clone(),
                        c: o.c.clone(),
                        last_raise: o.last_raise.clone(),
                        learned: o.learned.clone(),
                    });
                let section = (sections[k], &refs[j]);
                let o = plan_one((toolpath, ctx, options, chk), section, seed, cancel)?;
                // Cut short by the flag: not a plan.
                if cancel.load(Ordering::Relaxed) {
                    return Err(PlanError::Interrupted);
                }
                options.sections_done.add_one();
                out.push(o);
                if !options.record_scans
                    && let Some(r) = refs[j].as_mut()
                {
                    r.1 = Vec::new();
                }
                if let Some(old) = j.checked_sub(neighbour::SEED_POOL) {
                    forget_search(&mut out[old]);
                }
            }
            // Seeds come from the same chain only.
            out.iter_mut().for_each(forget_search);
            Ok((out, refs))
        })
        .collect::<Result<_, PlanError>>()?;
    let mut outcomes = Vec::with_capacity(sections.len());
    let mut references = Vec::with_capacity(sections.len());
    for (o, r) in per_chain {
        outcomes.extend(o);
        references.extend(r);
    }
    Ok((outcomes, references))
}

/// Drops what only a successor's seed needs of a planned section.
fn forget_search(o: &mut SectionOutcome) {
    o.last_raise = Vec::new();
    o.learned = Vec::new();
}

/// Plans one section (from `seed`, a similar predecessor's profile, when given); once
/// `cancel` is set its scans stop, and what it returns is cut short.
fn plan_one(
    (toolpath, ctx, options, chk): (&Toolpath, &PlanContext, &PlannerOptions, &Checker),
    (sec, r): ((f64, f64), &Option<ReferenceResult>),
    seed: Option<neighbour::Seed>,
    cancel: &AtomicBool,
) -> Result<SectionOutcome, PlanError> {
    let curve = r.as_ref().map(|r| r.1.as_slice());
    let cfg = SectionConfig {
        spans: spans_for(toolpath, sec, options, curve, ctx.ramp_length),
        speed_hint: curve.map(peak_speed),
        retract: options.retract,
        tolerance: options.tolerance,
        max_scans: options.max_scans,
        coarse_to_fine: options.coarse_to_fine,
        graded_knots: options.graded_knots,
        window_moves: options.window_moves,
        all_levels: options.all_levels,
        warm_start: options.warm_start_reference,
        record_scans: options.record_scans,
        period_s: ctx.period_s,
        order_k: ctx.order_k.clamp(2, 5),
        cancel: Some(cancel),
        straight: options
            .straight_fast_path
            .then(|| crate::bound::straight_line(toolpath, sec))
            .flatten()
            .map(|l| ctx.limits.on_line(&l.d1, l.feed_cap)),
    };
    plan_section(toolpath, sec, chk, &cfg, curve, seed.as_ref()).map_err(to_error)
}

#[cfg(test)]
mod tests {
    use super::reference_step;
    use approx::assert_relative_eq;

    /// A set cancel flag stops a section's scans before the first (a long section need not
    /// run to its end after a signal); without it the same section scans.
    #[test]
    fn a_set_cancel_flag_stops_the_scans_of_a_running_section() {
        use super::*;
        let tp = crate::planner::test_support::path();
        let stage = crate::stage::Stage::builtin_default();
        let ctx = PlanContext::from_stage(&stage);
        let options = PlannerOptions::default();
        let chk = Checker::new(
            &ctx.constraints,
            &ctx.joint,
            (ctx.rest_exponent(), options.tolerance),
        );
        let section = tp.sections()[0];
        let reference = references(&tp, &ctx, &options, &[section], &mut 0.0)
            .pop()
            .flatten();
        let scans = |flag: bool| {
            let cancel = AtomicBool::new(flag);
            let job = (&tp, &ctx, &options, &chk);
            let planned = plan_one(job, (section, &reference), None, &cancel);
            planned.map_or(usize::MAX, |o| o.scans.len())
        };
        assert!(
            (1..usize::MAX).contains(&scans(false)),
            "scans without the flag"
        );
        assert_eq!(scans(true), 0, "scans with the flag set");
    }

    /// The default intervals, floored by the ramp length on short sections, capped by it on
    /// long ones up to the interval limit; a stage without a finite positive ramp length
    /// keeps the default (ramp length 45 µm: floor 2.25 nm, ceiling 45 nm).
    #[test]
    fn the_reference_step_follows_the_section_and_the_ramp_length() {
        let tp = crate::planner::test_support::path();
        let ramp = 45.0;
        let cases = [
            // (section length, ramp length, step)
            (610.0, ramp, 610.0 / 40_000.0),
            (1.0, ramp, 2.25e-3),
            (0.1, ramp, 0.1 / 256.0),
            (6_100.0, ramp, 0.045),
            (1.0e5, ramp, 0.05),
            (6_100.0, f64::INFINITY, 6_100.0 / 40_000.0),
            (6_100.0, 0.0, 6_100.0 / 40_000.0),
        ];
        for (len, ramp_length, want) in cases {
            let got = reference_step(&tp, (2.0, 2.0 + len), ramp_length);
            assert_relative_eq!(got, want, max_relative = 1e-12);
        }
    }
}
