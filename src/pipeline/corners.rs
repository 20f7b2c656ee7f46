//! Blend or stop, decided by planned time: a program's blended toolpath is planned beside the
//! same program with its G0 ↔ feed joints stopped and with every corner stopped (`--exact`),
//! and the fastest combination of their sections is planned and kept
//! ([`crate::path::choose`]). An exact stop is inside every tolerance, so the result is never
//! slower than the exact path (as planned; the servo-rate check may still slow any plan down).
//!
//! Skipped (the blended path as it is) when nothing was blended or smoothed, with `--exact`,
//! and for the time-optimal planner (its reference has no jerk limit, so stops cost it far
//! less than they cost a real plan).

use super::{JobError, JobOptions, program_toolpath_as};
use crate::constraints::travel::check_travel;
use crate::path::Toolpath;
use crate::path::builder::CornerVariant;
use crate::path::choose::{Timed, cut_map, fastest_cover, stitch};
use crate::planner::{self, Plan, PlannerKind};
use crate::stage::Stage;

/// The variants beside the blended path (which comes first), in the order ties prefer them;
/// `None` is the exact path.
const VARIANTS: [Option<CornerVariant>; 2] = [
    Some(CornerVariant {
        tolerance_scale: 1.0,
        stop_rapid_joints: true,
    }),
    None,
];

/// The fastest toolpath of the program (the blended one, `blended`, or a combination of it
/// with its variants) and its plan.
pub(super) fn fastest(
    name: &str,
    source: &str,
    stage: &Stage,
    options: &JobOptions,
    blended: Toolpath,
) -> Result<(Toolpath, Plan), JobError> {
    let planned = planner::plan(&blended, stage, &options.planner);
    if options.parse.exact
        || options.planner.kind == PlannerKind::Optimal
        || blended.deviations.is_empty()
    {
        return Ok((blended, planned?));
    }
    let mut variants = vec![(blended, planned)];
    for variant in VARIANTS {
        let Ok((toolpath, _)) = program_toolpath_as(name, source, stage, options, variant) else {
            continue;
        };
        if check_travel(&toolpath, stage).is_err()
            || variants.iter().any(|(t, _)| same_rests(t, &toolpath))
        {
            continue;
        }
        let plan = planner::plan(&toolpath, stage, &options.planner);
        variants.push((toolpath, plan));
    }
    let mut ok: Vec<(Toolpath, Plan)> = Vec::new();
    let mut first_error = None;
    for (t, p) in variants {
        match p {
            Ok(p) => ok.push((t, p)),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    if ok.is_empty() {
        return Err(first_error.expect("a failed variant").into());
    }
    if let Some(combined) = combination(&ok, stage, options) {
        ok.push(combined);
    }
    // The fastest as planned; on a tie the earliest (the blended path). Its planning time is
    // that of every variant planned.
    let planning_s: f64 = ok.iter().map(|(_, p)| p.planning_s).sum();
    let best = (0..ok.len())
        .min_by(|&a, &b| ok[a].1.duration_s.total_cmp(&ok[b].1.duration_s))
        .expect("at least one plan");
    let (toolpath, mut plan) = ok.swap_remove(best);
    plan.planning_s = planning_s;
    Ok((toolpath, plan))
}

/// Same cuts (rest parameters and kinds): the variant changed nothing.
fn same_rests(a: &Toolpath, b: &Toolpath) -> bool {
    a.rest_points == b.rest_points && a.segments.len() == b.segments.len()
}

/// The combination of the planned variants' fastest sections, planned; `None` when one
/// variant is fastest everywhere, or the variants cannot be matched to the exact path (the
/// last one).
fn combination(
    variants: &[(Toolpath, Plan)],
    stage: &Stage,
    options: &JobOptions,
) -> Option<(Toolpath, Plan)> {
    let exact = &variants.last()?.0;
    let maps: Vec<Vec<usize>> = variants
        .iter()
        .map(|(t, _)| cut_map(t, exact))
        .collect::<Option<_>>()?;
    let times: Vec<Vec<f64>> = variants
        .iter()
        .map(|(_, p)| p.section_stats.iter().map(|s| s.duration_s).collect())
        .collect();
    if maps.iter().zip(&times).any(|(m, t)| m.len() != t.len() + 1) {
        return None;
    }
    let timed: Vec<Timed<'_>> = maps
        .iter()
        .zip(&times)
        .map(|(map, section_s)| Timed { map, section_s })
        .collect();
    let choice = fastest_cover(maps.last()?.len(), &timed)?;
    if choice.iter().all(|c| c.0 == choice[0].0) {
        return None;
    }
    let paths: Vec<&Toolpath> = variants.iter().map(|(t, _)| t).collect();
    let toolpath = stitch(&paths, &choice);
    let plan = planner::plan(&toolpath, stage, &options.planner).ok()?;
    Some((toolpath, plan))
}
