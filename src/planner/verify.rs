//! Verification of a finished section profile over its whole length, at least at the servo
//! rate, against every constraint and the sampled-joint check.
//!
//! Points: uᵢ₊₁ = uᵢ + max(u̇(uᵢ)·T/`OVERSAMPLE`, Δu_min), i.e. at least OVERSAMPLE points per
//! servo period of motion, plus every search sample (joints one-sided, curvature extrema).
//! Violations are repaired locally first ([`super::repair`], widening tapers); as the last resort the whole
//! section is slowed by λ = 1 / max(U_v, √U_a, ∛U_j, …) (an order-o quantity scales as λ^o when
//! the time is stretched uniformly; the joint terms, which mix orders, use the square root,
//! their most conservative scaling). A profile that still fails is an error, never emitted.

use super::feasibility::order_excess;
use super::profile::SplineProfile;
use super::repair::{lower, repair_tapered};
use super::state::{State, violates};
use crate::path::Toolpath;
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
/// Local repair rounds before the uniform slow-down.
const LOCAL_ROUNDS: usize = 5;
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
    let (a, b) = (st.kv.a(), st.kv.b());
    let chk = st.chk;
    let mut out = Vec::new();
    let step_min =
        ((b - a) * MIN_STEP_REL).max(MIN_STEP_ULPS * f64::EPSILON * a.abs().max(b.abs()));
    // The emitted form of the profile (per-span Taylor coefficients): cheaper per point than
    // the B-spline basis, and what the setpoints are computed from.
    let profile = SplineProfile::new(st.kv.clone(), st.c.clone(), chk.m);
    let check = |u: f64, path: &crate::kinematics::PathSample, out: &mut Vec<Violation>| {
        let gd = profile.g_ders(u.clamp(a, b), chk.orders);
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
    // The march restarts at the start of every chunk of spans, so long sections are checked
    // in parallel (the chunks do not depend on the number of threads).
    let spans = st.kv.spans();
    let chunk = spans.div_ceil(MAX_MARCH_CHUNKS).max(MARCH_CHUNK_SPANS);
    let starts: Vec<usize> = (0..spans).step_by(chunk).collect();
    let marched: Vec<Vec<Violation>> = starts
        .par_iter()
        .map(|&s0| {
            let mut found = Vec::new();
            let mut u = st.kv.span_range(s0).0.max(a);
            let end = st.kv.span_range((s0 + chunk).min(spans) - 1).1.min(b);
            while u < end {
                let path = toolpath.sample(u);
                let ud = check(u, &path, &mut found);
                u += (ud * period_s / OVERSAMPLE).max(step_min);
            }
            found
        })
        .collect();
    out.extend(marched.into_iter().flatten());
    // The section's end belongs to the piece before it: at a corner the next piece starts at
    // the same u with another direction.
    let last = super::samples::segment_before(toolpath, b);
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

/// Verifies and repairs in place; returns the repairs made (human-readable), or the worst
/// remaining violation. Local repair first (gentle: each violating span's knots lowered by
/// U^(−1/k), a few rounds); if it does not converge — lowering a dip into an
/// acceleration-limited ramp can raise the acceleration at the dip's flanks — the local edits
/// are undone and the whole section is slowed uniformly.
pub(crate) fn verify_and_repair(
    toolpath: &Toolpath,
    st: &mut State,
    period_s: f64,
    _order_k: usize,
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
        let lambda = v[0].excess.max(1.0);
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
