//! Blend or stop, decided by planned time: a program's blended toolpath is planned beside the
//! same program with its G0 ↔ feed joints stopped and with every corner stopped (`--exact`),
//! and the fastest combination of their sections is planned and kept
//! ([`crate::path::choose`]).
//!
//! Only what differs is planned twice: a variant's section that spans the same rests as one
//! of the blended path is the same geometry, and its time is taken from the blended plan; the
//! variant's other sections are stitched into one toolpath and planned together. The
//! combination is planned whole; where it is not faster than the blended path, the blended
//! path is kept, and where neither beats the exact path's predicted time, the exact path is
//! planned whole and the fastest of all kept. So the result is never slower than the exact
//! path (as planned; the servo-rate check may still slow any plan down).
//!
//! Skipped (the blended path as it is) when nothing was blended or smoothed, with `--exact`,
//! and for the time-optimal planner (its reference has no jerk limit, so stops cost it far
//! less than they cost a real plan).

use super::{JobError, JobOptions, program_toolpath_as};
use crate::constraints::travel::check_travel;
use crate::path::Toolpath;
use crate::path::builder::CornerVariant;
use crate::path::choose::{Timed, cut_map, fastest_cover, stitch};
use crate::planner::{self, Plan, PlannerKind, PlannerOptions};
use crate::stage::Stage;
use std::collections::HashMap;

/// The variant beside the blended and the exact path: G0 ↔ feed joints stopped.
const RAPID_STOPS: CornerVariant = CornerVariant {
    tolerance_scale: 1.0,
    stop_rapid_joints: true,
};

/// A variant of the toolpath with its cut map into the exact path and its section times.
struct Variant {
    toolpath: Toolpath,
    map: Vec<usize>,
    section_s: Vec<f64>,
    /// Its plan, when every section was planned anew (the stitched toolpath was all of it).
    whole: Option<Plan>,
}

/// The fastest toolpath of the program (the blended one, `blended`, or a combination of it
/// with its variants) and its plan.
pub(super) fn fastest(
    name: &str,
    source: &str,
    stage: &Stage,
    options: &JobOptions,
    blended: Toolpath,
) -> Result<(Toolpath, Plan), JobError> {
    let plan = |t: &Toolpath| planner::plan(t, stage, &options.planner);
    let planned = plan(&blended);
    if options.parse.exact
        || options.planner.kind == PlannerKind::Optimal
        || blended.deviations.is_empty()
    {
        return Ok((blended, planned?));
    }
    let toolpath_of = |v| {
        program_toolpath_as(name, source, stage, options, v)
            .ok()
            .map(|(t, _)| t)
            .filter(|t| check_travel(t, stage).is_ok())
    };
    let Some(exact) = toolpath_of(None) else {
        return Ok((blended, planned?));
    };
    let planned = match planned {
        Ok(p) => p,
        // A rest is always a valid fallback.
        Err(e) => return plan(&exact).map(|p| (exact, p)).map_err(|_| e.into()),
    };
    let mut spent_s = planned.planning_s;
    let section_s: Vec<f64> = planned.section_stats.iter().map(|s| s.duration_s).collect();
    let Some(map) = cut_map(&blended, &exact).filter(|m| m.len() == section_s.len() + 1) else {
        // Not matched (cannot happen for a path of this program): the faster of the two.
        return Ok(match plan(&exact) {
            Ok(p) if p.duration_s < planned.duration_s => (exact, p),
            _ => (blended, planned),
        });
    };
    let base = Variant {
        toolpath: blended,
        map,
        section_s,
        whole: None,
    };
    let known: HashMap<(usize, usize), f64> = base
        .map
        .windows(2)
        .zip(&base.section_s)
        .map(|(w, &t)| ((w[0], w[1]), t))
        .collect();
    // Lower bounds of sections from their references alone (no search): a variant's sections
    // whose bounds add up to no less than the blended section they split cannot beat it.
    let optimal = PlannerOptions {
        kind: PlannerKind::Optimal,
        ..options.planner.clone()
    };
    let bounds = |t: &Toolpath| {
        planner::plan(t, stage, &optimal)
            .ok()
            .map(|p| (p.section_bounds_s, p.planning_s))
    };
    let blended_sections = (base.map.clone(), base.section_s.clone());
    let mut variants = vec![base];
    for toolpath in [toolpath_of(Some(RAPID_STOPS)), Some(exact.clone())]
        .into_iter()
        .flatten()
    {
        let against = (&blended_sections, &bounds as &BoundsFn<'_>);
        if let Some((v, s)) = differing(toolpath, &exact, &known, against, &plan) {
            spent_s += s;
            variants.push(v);
        }
    }
    let combined = combination(&mut variants, &plan);
    // The exact path's predicted time (its sections' planned times): beaten, or planned whole.
    let predicted_exact: f64 = variants
        .last()
        .filter(|v| v.map.len() == v.section_s.len() + 1 && v.map.len() > 1)
        .map_or(f64::INFINITY, |v| v.section_s.iter().sum());
    let (mut toolpath, mut best) = (variants.swap_remove(0).toolpath, planned);
    if let Some((t, p)) = combined {
        spent_s += p.planning_s;
        if p.duration_s < best.duration_s {
            (toolpath, best) = (t, p);
        }
    }
    let holds_s = best.duration_s - best.section_stats.iter().map(|s| s.duration_s).sum::<f64>();
    if best.duration_s > predicted_exact + holds_s
        && let Ok(p) = plan(&exact)
    {
        spent_s += p.planning_s;
        if p.duration_s < best.duration_s {
            (toolpath, best) = (exact, p);
        }
    }
    best.planning_s = spent_s;
    Ok((toolpath, best))
}

/// `toolpath` as a variant: its sections that span the same exact-path cuts as one of the
/// blended path's take that one's time (`known`), the others are planned together (one
/// stitched toolpath). `None` when it has no other section (it is the blended path) or cannot
/// be matched or planned. Also returns the planning time spent.
fn differing(
    toolpath: Toolpath,
    exact: &Toolpath,
    known: &HashMap<(usize, usize), f64>,
    ((blended_map, blended_s), bounds): (&(Vec<usize>, Vec<f64>), &BoundsFn<'_>),
    plan: &dyn Fn(&Toolpath) -> Result<Plan, planner::PlanError>,
) -> Option<(Variant, f64)> {
    let map = cut_map(&toolpath, exact)?;
    let mut section_s: Vec<f64> = map
        .windows(2)
        .map(|w| known.get(&(w[0], w[1])).copied().unwrap_or(f64::NAN))
        .collect();
    let mut new: Vec<(usize, usize)> = (0..section_s.len())
        .filter(|&s| section_s[s].is_nan())
        .map(|s| (0, s))
        .collect();
    if new.is_empty() {
        return None;
    }
    let mut spent_s = 0.0;
    if let Some((lower, s)) = bounds(&stitch(&[&toolpath], &new))
        && lower.len() == new.len()
    {
        spent_s += s;
        let owners: Vec<Option<usize>> = new
            .iter()
            .map(|&(_, s)| owner(blended_map, (map[s], map[s + 1])))
            .collect();
        let mut lower_in = vec![0.0; blended_s.len()];
        for (o, l) in owners.iter().zip(&lower) {
            if let Some(k) = *o {
                lower_in[k] += l;
            }
        }
        let mut owners = owners.into_iter();
        new.retain(|&(_, s)| match owners.next().flatten() {
            Some(k) if lower_in[k] >= blended_s[k] => {
                section_s[s] = f64::INFINITY;
                false
            }
            _ => true,
        });
    }
    if new.is_empty() {
        let variant = Variant {
            toolpath,
            map,
            section_s,
            whole: None,
        };
        return Some((variant, spent_s));
    }
    let planned = plan(&stitch(&[&toolpath], &new)).ok()?;
    if planned.section_stats.len() != new.len() {
        return None;
    }
    for (&(_, s), stats) in new.iter().zip(&planned.section_stats) {
        section_s[s] = stats.duration_s;
    }
    spent_s += planned.planning_s;
    let whole = (new.len() == map.len() - 1).then_some(planned);
    let variant = Variant {
        toolpath,
        map,
        section_s,
        whole,
    };
    Some((variant, spent_s))
}

/// Section lower bounds of a toolpath and the time spent finding them (`None`: unknown).
type BoundsFn<'a> = dyn Fn(&Toolpath) -> Option<(Vec<f64>, f64)> + 'a;

/// The blended section (index into `blended_map`'s windows) that contains the exact-path
/// cuts `(c0, c1)`; `None` when no one section does.
fn owner(blended_map: &[usize], (c0, c1): (usize, usize)) -> Option<usize> {
    let k = blended_map.partition_point(|&m| m <= c0).checked_sub(1)?;
    (k + 1 < blended_map.len() && c1 <= blended_map[k + 1]).then_some(k)
}

/// The combination of the variants' fastest sections, planned; `None` when the blended path
/// (the first) is fastest everywhere, or the variants do not cover the exact path (the last).
fn combination(
    variants: &mut [Variant],
    plan: &dyn Fn(&Toolpath) -> Result<Plan, planner::PlanError>,
) -> Option<(Toolpath, Plan)> {
    let timed: Vec<Timed<'_>> = variants
        .iter()
        .map(|v| Timed {
            map: &v.map,
            section_s: &v.section_s,
        })
        .collect();
    let cuts = variants
        .iter()
        .map(|v| v.map.last().map_or(0, |&m| m + 1))
        .max()?;
    let choice = fastest_cover(cuts, &timed)?;
    if choice.iter().all(|c| c.0 == 0) {
        return None;
    }
    // One variant whole, already planned whole: that plan (no time spent again).
    let v = choice[0].0;
    if choice.iter().all(|c| c.0 == v)
        && choice.len() == variants[v].section_s.len()
        && let Some(mut p) = variants[v].whole.take()
    {
        p.planning_s = 0.0;
        return Some((variants[v].toolpath.clone(), p));
    }
    let paths: Vec<&Toolpath> = variants.iter().map(|v| &v.toolpath).collect();
    let toolpath = stitch(&paths, &choice);
    let planned = plan(&toolpath).ok()?;
    Some((toolpath, planned))
}
