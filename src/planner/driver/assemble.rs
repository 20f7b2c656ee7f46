//! A batch of planned sections made into a [`Plan`]: the timeline (moves, and the holds of the
//! dwells and pauses between them), the reference bound, the statistics; and batches joined
//! into one plan ([`Plan::append`]), so that a program planned batch by batch and a program
//! planned whole give the same record.

use crate::path::toolpath::SAME_POINT_U;
use crate::path::{RestKind, Toolpath};
use crate::planner::section_types::{ScanRec, SectionOutcome};
use crate::planner::spline::profile::{SplineProfile, SplineSource};
use crate::planner::types::*;
use crate::trajectory::Profile;
use crate::trajectory::Section;
use std::sync::Arc;

/// The time-optimal reference of one section: (duration, curve (u, u̇), profile). The profile
/// is kept only when it is the plan (`PlannerKind::Optimal`): on a 20,000-move program the
/// profiles alone were 200 MB.
pub(crate) type ReferenceResult = (f64, Vec<(f64, f64)>, Option<Box<dyn Profile>>);

/// Where a batch sits in the program: the rest points already turned into holds, the index of
/// its first section, and whether it is the last (the holds after the last move are its).
pub(crate) struct BatchPlace<'a> {
    pub consumed_rests: &'a mut usize,
    pub first_section: usize,
    pub last: bool,
}

/// How a batch's sections are kept: rest exponent m, whether the reference curves are kept
/// (recording), whether moves are compact ([`Section::Compact`]).
pub(crate) struct Keep {
    pub m: f64,
    /// The stage's per-axis limits, for the bound of straight sections.
    pub limits: crate::bound::AxisLimits,
    pub curves: bool,
    pub compact: bool,
}

/// The plan of `sections` (a contiguous run of the toolpath's sections) from their outcomes
/// (empty for the time-optimal planner, whose references are the plan) and references.
pub(crate) fn assemble(
    toolpath: &Toolpath,
    sections: &[(f64, f64)],
    (outcomes, reference): (Vec<SectionOutcome>, Vec<Option<ReferenceResult>>),
    place: BatchPlace<'_>,
    keep: &Keep,
) -> Plan {
    let mut plan = Plan {
        scans: merge_scans(
            &outcomes
                .iter()
                .map(|o| o.scans.as_slice())
                .collect::<Vec<_>>(),
        ),
        rest_exponent: keep.m,
        ..Plan::default()
    };
    let heuristic = !outcomes.is_empty();
    let (mut moves_s, mut optimal_moves, mut bound_moves) = (0.0, 0.0, 0.0);
    let mut outcomes = outcomes.into_iter();
    for (j, (&(a, b), r)) in sections.iter().zip(reference).enumerate() {
        holds_at(toolpath, place.consumed_rests, a, &mut plan.sections);
        let opt_s = r.as_ref().map_or(f64::NAN, |r| r.0);
        optimal_moves += opt_s;
        let bound_s = crate::bound::section_bound_s(toolpath, &keep.limits, (a, b), opt_s);
        bound_moves += bound_s;
        plan.section_bounds_s.push(bound_s);
        if heuristic {
            let o = outcomes.next().expect("one outcome per section");
            moves_s += o.duration_s;
            plan.section_stats.push(SectionStats {
                u_range: (a, b),
                duration_s: o.duration_s,
                optimal_s: opt_s,
                bound_s,
                spans: o.kv.spans(),
                scans: o.scans.len(),
                trials: o.trials,
                peak_excess: o.peak_utilisation,
            });
            plan.knot_count += o.c.len();
            plan.knots.extend(o.knots.iter().copied());
            let k = place.first_section + j;
            plan.repairs
                .extend(o.repairs.iter().map(|s| format!("section {k}: {s}")));
            plan.sections.push(if let Some(exact) = o.exact {
                if keep.compact {
                    Section::Compact(exact)
                } else {
                    Section::Move(Box::new(exact.profile()))
                }
            } else if keep.compact {
                Section::Compact(Arc::new(SplineSource {
                    kv: o.kv,
                    c: o.c,
                    m: keep.m,
                }))
            } else {
                Section::Move(Box::new(SplineProfile::new(o.kv, o.c, keep.m)))
            });
            if let Some(r) = r.filter(|_| keep.curves) {
                plan.reference.extend(r.1);
            }
        } else {
            let r = r.expect("optimal needs the reference");
            moves_s += r.0;
            plan.reference.extend(r.1.iter().copied());
            plan.sections.push(Section::Move(
                r.2.expect("the optimal plan keeps its profiles"),
            ));
        }
    }
    if place.last {
        holds_at(
            toolpath,
            place.consumed_rests,
            f64::INFINITY,
            &mut plan.sections,
        );
    }
    let holds_s: f64 = plan
        .sections
        .iter()
        .map(|s| match s {
            Section::Hold { duration_s, .. } => *duration_s,
            _ => 0.0,
        })
        .sum();
    plan.duration_s = moves_s + holds_s;
    plan.optimal_s = optimal_moves + holds_s;
    plan.bound_s = bound_moves + holds_s;
    plan
}

/// Holds for the rest points at u ≤ `upto` not yet consumed (dwells for their time, pauses
/// for zero).
fn holds_at(toolpath: &Toolpath, consumed: &mut usize, upto: f64, out: &mut Vec<Section>) {
    while let Some(r) = toolpath.rest_points.get(*consumed) {
        if r.u > upto + SAME_POINT_U {
            break;
        }
        match r.kind {
            RestKind::Dwell { seconds } => out.push(Section::Hold {
                u: r.u,
                duration_s: seconds.max(0.0),
            }),
            RestKind::Pause => out.push(Section::Hold {
                u: r.u,
                duration_s: 0.0,
            }),
            _ => {}
        }
        *consumed += 1;
    }
}

/// A scan's record, as a section keeps it or as [`merge_scans`] sums it.
trait ScanFigures {
    fn figures(&self) -> (f64, &[f64], usize);
}

impl ScanFigures for ScanRec {
    fn figures(&self) -> (f64, &[f64], usize) {
        (self.duration_s, &self.knot_ud, self.spans)
    }
}

impl ScanFigures for ScanRecord {
    fn figures(&self) -> (f64, &[f64], usize) {
        (self.duration_s, &self.knot_ud, self.spans)
    }
}

/// Per scan s, the summed duration of every list after its scan s (or its last scan, when it
/// stopped earlier), the knot speeds, and the spans of the first list still scanning. The
/// lists are sections' scans, or merged lists: merging merged lists gives the merge of all
/// their sections, because past a list's end each of its sections contributes its last scan,
/// and so does the merged list's last record.
fn merge_scans<S: ScanFigures>(lists: &[&[S]]) -> Vec<ScanRecord> {
    let most = lists.iter().map(|l| l.len()).max().unwrap_or(0);
    (0..most)
        .map(|s| {
            let mut rec = ScanRecord {
                scan: s + 1,
                duration_s: 0.0,
                knot_ud: Vec::new(),
                spans: 0,
            };
            for list in lists {
                if let Some((duration_s, knot_ud, spans)) =
                    list.get(s).or(list.last()).map(S::figures)
                {
                    rec.duration_s += duration_s;
                    rec.knot_ud.extend_from_slice(knot_ud);
                    if rec.spans == 0 && s < list.len() {
                        rec.spans = spans;
                    }
                }
            }
            rec
        })
        .collect()
}

impl Plan {
    /// Appends the plan of the batch that follows this one: sections, times, bounds, records
    /// and statistics (wall times add up; the rest exponent is the batch's).
    pub fn append(&mut self, mut batch: Plan) {
        self.sections.append(&mut batch.sections);
        self.append_record(&batch);
    }

    /// [`Self::append`] without the sections (a streamed plan hands them on batch by batch).
    pub fn append_record(&mut self, batch: &Plan) {
        self.duration_s += batch.duration_s;
        self.optimal_s += batch.optimal_s;
        self.bound_s += batch.bound_s;
        self.section_bounds_s
            .extend_from_slice(&batch.section_bounds_s);
        self.knot_count += batch.knot_count;
        self.knots.extend_from_slice(&batch.knots);
        self.scans = merge_scans(&[&self.scans, &batch.scans]);
        self.reference.extend_from_slice(&batch.reference);
        self.repairs.extend_from_slice(&batch.repairs);
        self.planning_s += batch.planning_s;
        self.phases.reference_s += batch.phases.reference_s;
        self.phases.search_s += batch.phases.search_s;
        self.phases.verification_s += batch.phases.verification_s;
        self.phases.emission_s += batch.phases.emission_s;
        self.section_stats.extend_from_slice(&batch.section_stats);
        self.rest_exponent = batch.rest_exponent;
    }
}
