//! Verification of a finished section profile over its whole length, at least at the servo
//! rate, against every constraint and the sampled-joint check.
//!
//! Points: uᵢ₊₁ = uᵢ + max(u̇(uᵢ)·T/`OVERSAMPLE`, Δu_min), i.e. at least OVERSAMPLE points per
//! servo period of motion, plus every search sample (joints one-sided, curvature extrema).
//! Violations are repaired locally first ([`crate::planner::finish::repair`], widening tapers); as the last resort the whole
//! section is slowed by λ = 1 / max(U_v, √U_a, ∛U_j, …) (an order-o quantity scales as λ^o when
//! the time is stretched uniformly; the joint terms, which mix orders, use the square root,
//! their most conservative scaling). A profile that still fails is an error, never emitted.

use crate::kinematics::PathSample;
use crate::path::Toolpath;
use crate::planner::feasibility::checker::order_excess;
use crate::planner::feasibility::margin::violates;
use crate::planner::finish::repair::{lower, repair_tapered};
use crate::planner::search::state::State;
use crate::planner::spline::basis::KnotVector;
use crate::planner::spline::profile::SplineProfile;
use rayon::prelude::*;

/// Verification points per servo period of motion (a limit can peak for less than one servo
/// period near a rest end, where the order-k quantity changes fastest).
pub(crate) const OVERSAMPLE: f64 = 8.0;
/// Smallest verification step, relative to the section length (ends the march near rest).
const MIN_STEP_REL: f64 = 1e-7;
/// The march never steps by less than this many ulps of u (a section of a few float spacings
/// would otherwise never end: u + step == u).
const MIN_STEP_ULPS: f64 = 16.0;
/// Spans per chunk of the dense march at least…
const MARCH_CHUNK_SPANS: usize = 64;
/// …and chunks per section at most.
const MAX_MARCH_CHUNKS: usize = 32;
/// Spans per chunk of the dense march ([`MARCH_CHUNK_SPANS`] … one of [`MAX_MARCH_CHUNKS`]).
pub(crate) fn march_chunk(spans: usize) -> usize {
    spans.div_ceil(MAX_MARCH_CHUNKS).max(MARCH_CHUNK_SPANS)
}

/// The dense march's smallest step over the section [a, b] ([`MIN_STEP_REL`] of its length,
/// at least [`MIN_STEP_ULPS`] ulps of u).
fn min_step((a, b): (f64, f64)) -> f64 {
    ((b - a) * MIN_STEP_REL).max(MIN_STEP_ULPS * f64::EPSILON * a.abs().max(b.abs()))
}

/// The dense march's step at speed `ud`: [`OVERSAMPLE`] points per servo period, at least
/// `step_min`.
fn march_step(ud: f64, period_s: f64, step_min: f64) -> f64 {
    (ud * period_s / OVERSAMPLE).max(step_min)
}

/// Local repair rounds before the uniform slow-down: tapers of 4 … 512 knots, the last the
/// first wider than the section. Where acceleration binds along a ramp, a dip's flanks violate unless the
/// dip is wide: on `stage-va` two sections of 300 and 3,000 spans (`estlcam_circle_a`,
/// `pcb2gcode_multivibrator_back`) needed 128 knots and were slowed uniformly when the widest
/// taper was 64.
const LOCAL_ROUNDS: usize = 8;
/// Uniform slow-down rounds before giving up.
const GLOBAL_ROUNDS: usize = 4;

/// A violation found by the dense check.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Violation {
    pub(crate) u: f64,
    /// Utilisation U of the violated limit (> 1).
    pub(crate) utilisation: f64,
    /// Excess max U^(1/order) at that point (the uniform speed factor needed is 1/excess).
    pub(crate) excess: f64,
    pub(crate) constraint: &'static str,
}

/// Dense check: every violation, worst first (at most `limit`).
pub(crate) fn violations(
    toolpath: &Toolpath,
    st: &State,
    period_s: f64,
    limit: usize,
) -> Vec<Violation> {
    violations_where(toolpath, st, period_s, limit, None)
}

/// [`violations`] with the dense march only over the chunks of spans that hold a `dirty` span
/// (all when None); the search samples, the end and the joints are always checked. A chunk's
/// march depends only on the profile over its own spans, so skipping one whose spans' controls
/// did not change since a check that found nothing there gives what a full check would.
pub(crate) fn violations_where(
    toolpath: &Toolpath,
    st: &State,
    period_s: f64,
    limit: usize,
    dirty: Option<&[bool]>,
) -> Vec<Violation> {
    let (a, b) = (st.kv.a(), st.kv.b());
    let chk = st.chk;
    let mut out = Vec::new();
    let step_min = min_step((a, b));
    // The emitted form of the profile (per-span Taylor coefficients): cheaper per point than
    // the B-spline basis, and what the setpoints are computed from.
    let profile = SplineProfile::new(st.kv.clone(), st.c.clone(), chk.m);
    let check_in = |span: usize, u: f64, path: &PathSample, out: &mut Vec<Violation>| {
        let gd = profile.g_ders_in(span, u.clamp(a, b), chk.orders);
        let m = chk.motion(&gd);
        chk.each_utilisation(path, &m, |c, x| {
            if violates(x) {
                let mut by_order = [0.0; 6];
                by_order[c.order().clamp(1, 5)] = x;
                out.push(Violation {
                    u,
                    utilisation: x,
                    excess: if x.is_finite() {
                        order_excess(&by_order)
                    } else {
                        x
                    },
                    constraint: c.name(),
                });
            }
        });
        m.ud()
    };
    let check = |u: f64, path: &PathSample, out: &mut Vec<Violation>| {
        check_in(st.kv.span_of(u.clamp(a, b)), u, path, out)
    };
    // The march restarts at the start of every chunk of spans, so long sections are checked
    // in parallel (the chunks do not depend on the number of threads).
    let spans = st.kv.spans();
    let chunk = march_chunk(spans);
    let starts: Vec<usize> = (0..spans)
        .step_by(chunk)
        .filter(|&s0| dirty.is_none_or(|d| d[s0..(s0 + chunk).min(spans)].contains(&true)))
        .collect();
    let marched: Vec<Vec<Violation>> = starts
        .par_iter()
        .map(|&s0| {
            let mut found = Vec::new();
            let mut u = st.kv.span_range(s0).0.max(a);
            let end = st.kv.span_range((s0 + chunk).min(spans) - 1).1.min(b);
            let (mut seg, mut span) = (toolpath.locate(u), s0);
            while u < end {
                seg = toolpath.locate_from(seg, u);
                span = profile.span_from(span, u.clamp(a, b));
                let path = toolpath.sample_jet_in(seg, u, chk.path_derivatives);
                let ud = check_in(span, u, &path, &mut found);
                u += march_step(ud, period_s, step_min);
            }
            found
        })
        .collect();
    out.extend(marched.into_iter().flatten());
    // The section's end belongs to the piece before it: at a corner the next piece starts at
    // the same u with another direction.
    let last = crate::planner::feasibility::samples::segment_before(toolpath, b);
    check(b, &toolpath.sample_in(last, b), &mut out);
    for p in &st.set.path {
        check(p.u, p, &mut out);
    }
    if chk.joint.active() {
        for j in 0..st.set.joints.len() {
            let e = chk.joint_excess(&st.set, &st.c, j);
            if violates(e) {
                out.push(Violation {
                    u: st.set.path[st.set.joints[j].0].u,
                    utilisation: e * e,
                    excess: e,
                    constraint: "sampled-joint",
                });
            }
        }
    }
    out.sort_by(|x, y| y.excess.total_cmp(&x.excess));
    out.truncate(limit);
    out
}

/// Spans whose dense check can differ from the last one (of controls `checked`, which found
/// violations in spans `bad`): those a changed control acts on, and those of the violations
/// with their neighbours (a violation at a break may be counted in either span).
pub(crate) fn dirty_spans(
    kv: &KnotVector,
    checked: &[f64],
    now: &[f64],
    bad: &[usize],
) -> Vec<bool> {
    let spans = kv.spans();
    let mut dirty = vec![false; spans];
    for i in (0..now.len()).filter(|&i| checked[i] != now[i]) {
        dirty[kv.spans_of_control(i)].fill(true);
    }
    for &s in bad {
        dirty[s.saturating_sub(1)..=(s + 1).min(spans - 1)].fill(true);
    }
    dirty
}

/// Golden-section steps of [`peak_excess`] (the bracket shrinks to 10⁻¹⁰ of itself).
const PEAK_STEPS: usize = 48;

/// The largest excess max U^(1/order) near the violation `v` found by the dense march:
/// golden-section search ([`crate::planner::finish::peak`]) over one march step either side of it (its
/// neighbours in the march) within the section, never less than `v.excess`.
pub(crate) fn peak_excess(toolpath: &Toolpath, st: &State, period_s: f64, v: &Violation) -> f64 {
    let (a, b) = (st.kv.a(), st.kv.b());
    let chk = st.chk;
    let profile = SplineProfile::new(st.kv.clone(), st.c.clone(), chk.m);
    // The section's own pieces only: at b the next piece starts (after a corner, another
    // direction), as in the march's end point.
    let last = crate::planner::feasibility::samples::segment_before(toolpath, b);
    let excess_at = |u: f64| {
        let path = toolpath.sample_in(toolpath.locate(u).min(last), u);
        let m = chk.motion(&profile.g_ders(u.clamp(a, b), chk.orders));
        let mut by_order = [0.0f64; 6];
        chk.each_utilisation(&path, &m, |c, x| {
            let o = c.order().clamp(1, 5);
            by_order[o] = if x.is_nan() {
                f64::INFINITY
            } else {
                by_order[o].max(x)
            };
        });
        order_excess(&by_order)
    };
    let ud = chk
        .motion(&profile.g_ders(v.u.clamp(a, b), chk.orders))
        .ud();
    let h = march_step(ud, period_s, min_step((a, b)));
    let bracket = ((v.u - h).max(a), (v.u + h).min(b));
    let (_, found) = crate::planner::finish::peak::golden_max(excess_at, bracket, PEAK_STEPS);
    // A non-finite value near a finite violation is left to the checks that follow (slowing
    // by it would stop the section).
    if found.is_finite() {
        found.max(v.excess)
    } else {
        v.excess
    }
}

/// Verifies and repairs in place; returns the repairs made (human-readable), or the worst
/// remaining violation. Local repair first (gentle: each violating span's knots lowered by
/// U^(−1/k), a few rounds); if it does not converge — lowering a dip into an
/// acceleration-limited ramp can raise the acceleration at the dip's flanks — the local edits
/// are undone and the whole section is slowed uniformly.
pub(crate) fn verify_and_repair(
    toolpath: &Toolpath,
    st: &mut State,
    period_s: f64,
) -> Result<Vec<String>, Violation> {
    let mut repairs = Vec::new();
    let v = violations(toolpath, st, period_s, usize::MAX);
    if v.is_empty() {
        return Ok(repairs);
    }
    let first = v[0].clone();
    let bad: Vec<(usize, f64)> = v.iter().map(|x| (st.kv.span_of(x.u), x.excess)).collect();
    let fixed = repair_tapered(st, LOCAL_ROUNDS, &bad, |st, _| {
        violations(toolpath, st, period_s, 1).is_empty()
    });
    if let Some(taper) = fixed {
        repairs.push(format!(
            "local: dense check of [{:.6}, {:.6}] found {} at {:.5}× the limit at u = {:.6}; knots nearby lowered (taper {} knots)",
            st.kv.a(),
            st.kv.b(),
            first.constraint,
            first.utilisation,
            first.u,
            taper
        ));
        return Ok(repairs);
    }
    for _ in 0..GLOBAL_ROUNDS {
        let v = violations(toolpath, st, period_s, usize::MAX);
        if v.is_empty() {
            return Ok(repairs);
        }
        // The march's height of a peak narrower than its step varies from march to march;
        // slowing by it converged only slowly on a sub-nm spike of a fitted path (four rounds
        // short). The peak's own height is exact for the uniform slow-down.
        let lambda = peak_excess(toolpath, st, period_s, &v[0]).max(1.0);
        let f = (1.0 - st.chk.margin) / lambda;
        repairs.push(format!(
            "global: section [{:.6}, {:.6}] slowed uniformly by {:.6} (worst {} {:.5}× limit)",
            st.kv.a(),
            st.kv.b(),
            f,
            v[0].constraint,
            v[0].utilisation
        ));
        let factor = vec![f; st.controls()];
        lower(st, &factor);
    }
    match violations(toolpath, st, period_s, 1).into_iter().next() {
        None => Ok(repairs),
        Some(v) => Err(v),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::test_support::{VaFixture, start};

    /// Controls changed mark the spans they act on; violations mark their span and its
    /// neighbours; nothing else is dirty.
    #[test]
    fn dirty_spans_are_those_changed_controls_act_on_and_violations_touch() {
        let kv = KnotVector::uniform(0.0, 20.0, 20);
        let before = vec![1.0; kv.controls()];
        let cases: [(&[usize], &[usize], &[usize]); 4] = [
            (&[], &[], &[]),
            (&[10], &[], &[5, 6, 7, 8, 9, 10]),
            (&[0], &[19], &[0, 18, 19]),
            (&[], &[7], &[6, 7, 8]),
        ];
        for (changed, bad, want) in cases {
            let mut now = before.clone();
            changed.iter().for_each(|&i| now[i] = 2.0);
            let dirty = dirty_spans(&kv, &before, &now, bad);
            let got: Vec<usize> = (0..dirty.len()).filter(|&s| dirty[s]).collect();
            assert_eq!(got, want, "changed {changed:?}, bad {bad:?}");
        }
    }

    /// After a change of a few controls, the check of the dirty spans only finds what the full
    /// check finds, while skipping the chunks between (four chunks of 64 spans here).
    #[test]
    fn recheck_of_dirty_spans_equals_the_full_check() {
        let fx = VaFixture::new();
        let chk = fx.checker();
        let kv = fx.knots(4 * MARCH_CHUNK_SPANS);
        assert_eq!(march_chunk(kv.spans()), MARCH_CHUNK_SPANS);
        let period_s = 5e-5;
        let mut c0 = start(&kv);
        (30..33).for_each(|i| c0[i] *= 40.0);
        let st0 = State::new(&fx.tp, kv.clone(), c0.clone(), &chk);
        let found0 = violations(&fx.tp, &st0, period_s, usize::MAX);
        assert!(!found0.is_empty());
        let bad: Vec<usize> = found0.iter().map(|v| kv.span_of(v.u)).collect();
        let mut c1 = c0.clone();
        (30..33).for_each(|i| c1[i] /= 40.0);
        (200..203).for_each(|i| c1[i] *= 40.0);
        let st1 = State::new(&fx.tp, kv.clone(), c1.clone(), &chk);
        let dirty = dirty_spans(&kv, &c0, &c1, &bad);
        // The middle chunks hold no dirty span: their march is skipped.
        assert!(!dirty[MARCH_CHUNK_SPANS..3 * MARCH_CHUNK_SPANS].contains(&true));
        let full = violations(&fx.tp, &st1, period_s, usize::MAX);
        let part = violations_where(&fx.tp, &st1, period_s, usize::MAX, Some(&dirty));
        assert!(!full.is_empty());
        assert!(
            full.iter()
                .all(|v| kv.span_of(v.u) >= 3 * MARCH_CHUNK_SPANS)
        );
        assert_eq!(part, full);
    }

    /// The peak search finds the largest excess within a march step of a violation: at least
    /// the march's, and what a brute-force scan of the bracket finds (to 10⁻⁹).
    #[test]
    fn peak_excess_is_the_largest_near_the_violation() {
        let fx = VaFixture::new();
        let chk = fx.checker();
        let kv = fx.knots(32);
        let mut c = start(&kv);
        (12..15).for_each(|i| c[i] *= 30.0);
        let st = State::new(&fx.tp, kv, c, &chk);
        let period_s = 5e-4;
        let v = violations(&fx.tp, &st, period_s, 1).remove(0);
        let peak = peak_excess(&fx.tp, &st, period_s, &v);
        let profile = SplineProfile::new(st.kv.clone(), st.c.clone(), chk.m);
        let (a, b) = (st.kv.a(), st.kv.b());
        let ud = chk.motion(&profile.g_ders(v.u, chk.orders)).ud();
        let h = ud * period_s / OVERSAMPLE;
        let brute = (0..=20_000)
            .map(|k| (v.u - h + 2.0 * h * k as f64 / 20_000.0).clamp(a, b))
            .map(|u| {
                let m = chk.motion(&profile.g_ders(u, chk.orders));
                let mut by_order = [0.0f64; 6];
                chk.each_utilisation(&fx.tp.sample(u), &m, |c, x| {
                    let o = c.order().clamp(1, 5);
                    by_order[o] = by_order[o].max(x);
                });
                order_excess(&by_order)
            })
            .fold(0.0, f64::max);
        assert!(peak >= v.excess);
        assert!(
            brute > v.excess,
            "the march missed the peak: {brute} vs {}",
            v.excess
        );
        approx::assert_relative_eq!(peak, brute, max_relative = 1e-9);
    }

    /// At the section's end the peak search reads the section's own last piece: after an
    /// exact corner the next piece starts there in another direction, under another axis'
    /// limit (here y's, half x's: √2 times the excess).
    #[test]
    fn peak_excess_at_the_section_end_reads_the_sections_own_piece() {
        use crate::path::{BlendMode, MotionKind, SegmentMeta, ToolpathBuilder};
        let meta = SegmentMeta {
            line: 1,
            kind: MotionKind::Linear,
            feed_cap: 2500.0,
            blend: BlendMode::ExactPath,
        };
        let v3 = |x: f64, y: f64| nalgebra::Vector3::new(x, y, 0.0);
        let mut builder = ToolpathBuilder::new(crate::units::LengthUnit::Um, v3(0.0, 0.0));
        builder.push_line(v3(0.0, 0.0), v3(20.0, 0.0), meta);
        builder.push_line(v3(20.0, 0.0), v3(20.0, 20.0), meta);
        let mut fx = VaFixture::new();
        fx.tp = builder.finish(1);
        let chk = fx.checker();
        let (a, b) = fx.tp.sections()[0];
        let kv = KnotVector::uniform(a, b, 16);
        let mut c = start(&kv);
        let n = c.len();
        c[n - 2] = 1.2e5; // g'(b) ≈ 4·c[n − 2]: an end deceleration over the x limit
        let st = State::new(&fx.tp, kv, c, &chk);
        let found = violations(&fx.tp, &st, 5e-5, usize::MAX);
        let end = found
            .iter()
            .find(|v| v.u == b)
            .expect("a violation at the end");
        let peak = peak_excess(&fx.tp, &st, 5e-5, end);
        approx::assert_relative_eq!(peak, end.excess, max_relative = 1e-6);
    }
}
