//! The dense check's peaks learned as search samples, re-searched, verified.
//!
//! A finished section profile is checked densely ([`crate::planner::finish::verify`]). Where the check finds
//! peaks between the search samples, they join the samples, the profile is made feasible on
//! them (knots lowered locally, [`crate::planner::finish::repair`]; where no taper does it — a peak at the bottom
//! of a braking ramp at the acceleration limit, whose dip steepens the ramp — slowed uniformly
//! by their excess) and the finest level scans again, near the lowered knots or, after a
//! uniform slow-down, everywhere, so the scans raise back all the new samples allow. At most
//! `RELEARN_ROUNDS` rounds; then the final verification repairs what is left.

use crate::path::Toolpath;
use crate::planner::finish::repair::{repair_local, slow_uniformly};
use crate::planner::finish::verify::{dirty_spans, verify_and_repair, violations_where};
use crate::planner::search::level_scans;
use crate::planner::search::state::State;
use crate::planner::section_types::{
    ScanRec, SectionConfig, SectionError, SectionOutcome, WARM_REPAIR_ROUNDS,
};

/// Controls around a lowered one whose searches run again after a repair (the widest window's
/// half-width, 6, plus the B-spline's support, 5).
const REGION_REACH: usize = 11;
/// Sections with at least this many controls re-search at the coarse levels' tolerance (much
/// cheaper there for a negligible loss); smaller ones at the finest (history: docs/planner.md, design log).
const RELEARN_COARSE_CONTROLS: usize = 1024;
/// Rounds of re-searching with the dense check's peaks (each may find new peaks elsewhere):
/// enough that no section is left for the final verification to slow uniformly (history: docs/planner.md, design log).
const RELEARN_ROUNDS: usize = 6;
/// Dense-check peaks added to the search samples at most (the worst of each span first)…
const MAX_LEARNED_SAMPLES: usize = 64;
/// …per round, or one per this many controls on a longer section: its peaks grow with its
/// length, and a fixed number makes a very long section re-search everything for a few peaks
/// each round (history: docs/planner.md, design log).
const CONTROLS_PER_LEARNED_SAMPLE: usize = 64;

/// How many of the dense check's peaks one round adds to the samples of a section with
/// `controls` controls.
fn learned_per_round(controls: usize) -> usize {
    MAX_LEARNED_SAMPLES.max(controls / CONTROLS_PER_LEARNED_SAMPLE)
}

/// The profile re-searched with the dense check's peaks (and those `learned` in earlier rounds,
/// to which this round's are added) among its samples, unless the dense check finds nothing
/// or adds no sample (the final verification then repairs as before). A repair alone lowers
/// a taper of knots around a peak by its whole excess; the scans that follow raise what the
/// new samples allow back, faster than repairing alone (history: docs/planner.md, design log).
fn relearned(
    toolpath: &Toolpath,
    st: &mut State,
    cfg: &SectionConfig,
    g_scale: f64,
    (learned, dirty): (&mut Vec<f64>, Option<&[bool]>),
) -> Relearn {
    let found = violations_where(toolpath, st, cfg.period_s, usize::MAX, dirty);
    if found.is_empty() {
        return Relearn::Clean;
    }
    let mut spans_seen = std::collections::BTreeSet::new();
    let before = learned.len();
    learned.extend(
        found
            .iter()
            .filter(|v| v.constraint != "sampled-joint" && spans_seen.insert(st.kv.span_of(v.u)))
            .take(learned_per_round(st.controls()))
            .map(|v| v.u),
    );
    if learned.len() == before {
        return Relearn::Stuck;
    }
    let checked = st.c.clone();
    // The memo stays exact: added samples only make a trial stricter, so a search that failed
    // fails again until a control it reads changes.
    st.add_samples(toolpath, &learned[before..]);
    // Peaks on an acceleration ramp that no taper repairs: the whole profile is slowed by the
    // worst excess on the new samples (then feasible on all of them) and searched again
    // everywhere, so the scans raise back all they allow (on `stage-va` two 4,096-span
    // sections of `jscut_jsdc` were slowed uniformly in the end instead: 1.00285 → 1.00164×).
    let slowed = match repair_local(st, WARM_REPAIR_ROUNDS) {
        Some(_) => None,
        // An excess without bound or not a number: no factor makes the samples feasible, the
        // final verification decides, on the samples the profile was searched on.
        None => match slow_uniformly(st) {
            Some(f) => Some(f),
            None => {
                let mut searched_on = State::with_geometry(
                    toolpath,
                    st.kv.clone(),
                    checked,
                    st.chk,
                    (&learned[..before], st.geometry.clone()),
                );
                searched_on.adopt_memo(st);
                *st = searched_on;
                return Relearn::Stuck;
            }
        },
    };
    // After a uniform slow-down every search runs again (no region).
    let region = slowed.is_none().then(|| near_lowered(&checked, &st.c));
    let mut scan_no = 0;
    let fine = st.controls() < RELEARN_COARSE_CONTROLS;
    let run = level_scans::converge(st, cfg, g_scale, &mut scan_no, (fine, region.as_deref()));
    let bad_spans = found.iter().map(|v| st.kv.span_of(v.u)).collect();
    Relearn::Improved(Box::new(Searched {
        checked,
        run,
        bad_spans,
        slowed,
    }))
}

/// What one round of [`relearned`] did.
enum Relearn {
    /// The dense check found nothing: the profile is verified.
    Clean,
    /// Violations that re-searching cannot help (no new sample, or no factor makes the new
    /// samples feasible).
    Stuck,
    /// Re-searched with the new samples.
    Improved(Box<Searched>),
}

/// What re-searching a profile with the dense check's peaks among its samples did.
struct Searched {
    /// The controls the dense check read.
    checked: Vec<f64>,
    run: level_scans::LevelScans,
    /// The spans where the check found violations.
    bad_spans: Vec<usize>,
    /// The factor of u̇ by which the profile was slowed before the search where no local
    /// repair made it feasible on the new samples.
    slowed: Option<f64>,
}

/// Controls within the reach of a window search ([`crate::planner::search::level_scans`]'s widest half-width plus
/// the B-spline's support) of one that the repair lowered: the searches a repair can affect.
fn near_lowered(before: &[f64], after: &[f64]) -> Vec<bool> {
    let reach = REGION_REACH;
    let n = before.len();
    let mut region = vec![false; n];
    for i in (0..n).filter(|&i| after[i] < before[i]) {
        region[i.saturating_sub(reach)..=(i + reach).min(n - 1)].fill(true);
    }
    region
}

/// Verifies the finished profile densely (repairing it) and packs the outcome. Where the dense
/// check finds peaks between the search samples, they become search samples and the finest
/// level scans once more from the profile made feasible on them — locally repaired, or slowed
/// uniformly where no taper does it ([`relearned`]) — before the final verification.
pub(crate) fn finish(
    toolpath: &Toolpath,
    st: State,
    cfg: &SectionConfig,
    g_scale: f64,
    (mut scans, mut repairs, mut trials): (Vec<ScanRec>, Vec<String>, usize),
    mut learned: Vec<f64>,
) -> Result<SectionOutcome, SectionError> {
    let mut st = st;
    let mut clean = false;
    // The controls of the last check and the spans of its violations: a round re-checks only
    // where those differ (exact, [`violations_where`]).
    let mut last_check: Option<(Vec<f64>, Vec<usize>)> = None;
    for _ in 0..RELEARN_ROUNDS {
        let dirty = last_check
            .as_ref()
            .map(|(checked, bad)| dirty_spans(&st.kv, checked, &st.c, bad));
        match relearned(
            toolpath,
            &mut st,
            cfg,
            g_scale,
            (&mut learned, dirty.as_deref()),
        ) {
            Relearn::Clean => {
                clean = true;
                break;
            }
            Relearn::Stuck => break,
            Relearn::Improved(searched) => {
                let Searched {
                    checked,
                    run,
                    bad_spans: bad,
                    slowed,
                } = *searched;
                if let Some(f) = slowed {
                    repairs.push(format!(
                        "dense-check peaks not repairable locally; slowed by {f:.5} and searched again"
                    ));
                }
                trials += run.trials;
                scans.extend(run.scans);
                last_check = Some((checked, bad));
            }
        }
    }
    // A profile the dense check just passed needs no second pass.
    if !clean {
        let fixes = verify_and_repair(toolpath, &mut st, cfg.period_s)
            .map_err(SectionError::Unrepairable)?;
        repairs.extend(fixes);
    }
    let peak = crate::planner::finish::repair::span_excess(&st)
        .into_iter()
        .fold(0.0, f64::max);
    Ok(SectionOutcome {
        duration_s: st.time(),
        knots: if cfg.record_scans {
            st.knots()
        } else {
            Vec::new()
        },
        kv: st.kv.clone(),
        c: st.c.clone(),
        scans,
        repairs,
        trials,
        peak_utilisation: peak,
        last_raise: (0..crate::planner::search::state::SEARCH_KINDS)
            .map(|k| st.last_found_all(k).to_vec())
            .collect(),
        learned: carried(&learned, (st.kv.a(), st.kv.b())),
        exact: None,
    })
}

/// The most recent [`MAX_LEARNED_SAMPLES`] learned samples as fractions of [a, b].
fn carried(learned: &[f64], (a, b): (f64, f64)) -> Vec<f64> {
    let from = learned.len().saturating_sub(MAX_LEARNED_SAMPLES);
    learned[from..]
        .iter()
        .map(|u| (u - a) / (b - a))
        .filter(|f| (0.0..=1.0).contains(f))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Learned samples are carried as fractions of the section, the most recent
    /// `MAX_LEARNED_SAMPLES` of them, none outside it; a round learns more on long sections.
    #[test]
    fn learned_samples_are_carried_as_fractions() {
        assert_eq!(carried(&[2.0, 3.0, 2.5], (2.0, 4.0)), vec![0.0, 0.5, 0.25]);
        assert_eq!(carried(&[1.0, 5.0, 3.0], (2.0, 4.0)), vec![0.5]);
        assert_eq!(learned_per_round(100), MAX_LEARNED_SAMPLES);
        assert_eq!(learned_per_round(64_000), 1_000);
        let many: Vec<f64> = (0..100).map(|k| k as f64).collect();
        let got = carried(&many, (0.0, 100.0));
        assert_eq!(got.len(), MAX_LEARNED_SAMPLES);
        assert_eq!(got[0], (100 - MAX_LEARNED_SAMPLES) as f64 / 100.0);
    }
}
