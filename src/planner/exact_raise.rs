//! One knot raised to its limit in closed form, where every limit is second-order.
//!
//! With g = u̇² (m = 2, the rest exponent of velocity/acceleration stages) a sample's motion is
//! u̇² = g, ü = g'/2, so a row (α, β) of a second-order form
//! ([`crate::constraints::Constraint::phase_rows`]) reads r = α·g + β·g'/2: linear in g.
//! Control i enters g through its basis function: moving cᵢ from x₀ to x moves g by
//! (x − x₀)·Nᵢ and g' by (x − x₀)·Nᵢ', so
//!
//!   r(x) = r₀ + (x − x₀)·d,   d = α·Nᵢ + β·Nᵢ'/2.
//!
//! A search trial accepts |r| ≤ L with L = cutoff² (the order-2 bound, and the square of the
//! order-1 one: U² = α·u̇²), so each row caps x:
//!
//!   d > 0: x ≤ x₀ + (L − r₀)/d,   d < 0: x ≤ x₀ + (L + r₀)/(−d),
//!
//! and the largest value the trials would accept is the least cap over the samples of the six
//! spans Nᵢ touches: the doubling/halving search's answer without its trials and without its
//! tolerance (the search stops within 2·10⁻³ of g below it). A window move that changes
//! several controls along a direction δ (g by t·Σⱼ δⱼNⱼ) is the same with Nᵢ replaced by that
//! sum.
//!
//! Preconditions: every speed-dependent limit has the form and the samples carry their rows
//! ([`super::samples::SampleSet::set_phase_rows`]); no sampled-joint check (it exists for
//! orders ≥ 3 only); x₀ feasible (else the result is below x₀, and nothing is raised).

use super::bspline::ORDER;
use super::samples::SampleSet;

/// L is lowered by this fraction: the trials compute r through u̇ = √g and the axis
/// quantities, whose rounding differs from r's by far less.
const ROUNDING_SLACK: f64 = 1e-9;

/// The largest t ≥ 0 for which the controls c + t·δ keep every row of the samples of spans
/// lo..=hi within ±cutoff² (see the module doc), δ zero except `dir` on controls
/// `first`…; +∞ when no row limits it; below 0 when c itself is over.
pub(crate) fn largest_step(
    set: &SampleSet,
    c: &[f64],
    (first, dir): (usize, &[f64]),
    (lo, hi): (usize, usize),
    cutoff: f64,
) -> f64 {
    let limit = cutoff * cutoff * (1.0 - ROUNDING_SLACK);
    let mut best = f64::INFINITY;
    for s in set.range(lo, hi) {
        let (n, dn) = direction_at(set, s, (first, dir));
        if n == 0.0 && dn == 0.0 {
            continue;
        }
        let gd = set.g_ders(s, c);
        let (g, slope) = (gd[0], 0.5 * gd[1]);
        let half_dn = 0.5 * dn;
        for &[alpha, beta] in set.phase_rows(s) {
            let d = alpha * n + beta * half_dn;
            let r0 = alpha * g + beta * slope;
            let room = if d > 0.0 {
                (limit - r0) / d
            } else if d < 0.0 {
                (limit + r0) / -d
            } else {
                continue;
            };
            best = best.min(room);
        }
    }
    best
}

/// (Σⱼ δⱼNⱼ, Σⱼ δⱼNⱼ') at sample s: the change of g and g' per unit step.
fn direction_at(set: &SampleSet, s: usize, (first, dir): (usize, &[f64])) -> (f64, f64) {
    let span = set.span(s);
    let (mut n, mut dn) = (0.0, 0.0);
    for (k, &d) in dir.iter().enumerate() {
        // control first + k is the j-th of the six acting on the span
        let Some(j) = (first + k).checked_sub(span).filter(|&j| j < ORDER) else {
            continue;
        };
        let (b, db) = set.basis_value_slope(s, j);
        n += d * b;
        dn += d * db;
    }
    (n, dn)
}

#[cfg(test)]
mod tests {
    use super::super::bspline::KnotVector;
    use super::super::feasibility::Checker;
    use super::super::joint::JointLimits;
    use super::super::state::State;
    use crate::constraints::for_stage;
    use crate::path::{BlendMode, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
    use crate::stage::Stage;
    use crate::units::LengthUnit;
    use nalgebra::Vector3;

    const STAGE_VA: &str = "units = \"um\"\nsample_rate_hz = 20000\n\
        [axes.x]\ntravel = [-100.0, 100.0]\nvelocity = 3000.0\nacceleration = 2.0e5\n\
        [axes.y]\ntravel = [-100.0, 100.0]\nvelocity = 2000.0\nacceleration = 1.0e5\n";

    /// A line into an S-shaped Bézier (curvature of both signs, a joint where P'' jumps).
    fn path() -> Toolpath {
        let meta = SegmentMeta {
            line: 1,
            kind: MotionKind::Linear,
            feed_cap: 2500.0,
            blend: BlendMode::ExactPath,
        };
        let v = |x: f64, y: f64| Vector3::new(x, y, 0.0);
        let mut b = ToolpathBuilder::new(LengthUnit::Um, v(0.0, 0.0));
        b.push_line(v(0.0, 0.0), v(20.0, 0.0), meta);
        b.push_bezier(
            [v(20.0, 0.0), v(40.0, 0.0), v(30.0, 30.0), v(60.0, 25.0)],
            meta,
        );
        b.finish(1)
    }

    /// A feasible smooth start: g = u̇² of a bump well under the limits.
    fn start(kv: &KnotVector) -> Vec<f64> {
        let n = kv.controls();
        let (a, b) = (kv.a(), kv.b());
        (0..n)
            .map(|i| {
                let x = (kv.greville(i) - a) / (b - a);
                if i == 0 || i + 1 == n {
                    0.0
                } else {
                    (300.0 * (std::f64::consts::PI * x).sin()).powi(2)
                }
            })
            .collect()
    }

    /// The closed form agrees with the trials it replaces: each knot (and a window along a
    /// bump) at the step found is accepted by `within`, a step 10⁻⁵ larger is refused, on the
    /// line, the curve and across their joint.
    #[test]
    fn the_largest_step_is_the_edge_of_what_the_trials_accept() {
        let stage = Stage::from_toml("va.toml", STAGE_VA).unwrap();
        let constraints = for_stage(&stage);
        let joint = JointLimits::new(stage.period_s(), [[None; 6]; 3]);
        let chk = Checker::new(&constraints, &joint, 2.0);
        assert!(
            chk.phase_rowed,
            "velocity, feed and acceleration have second-order rows"
        );
        let tp = path();
        let (a, b) = tp.sections()[0];
        let kv = KnotVector::uniform(a, b, 24);
        let c = start(&kv);
        let st = State::new(&tp, kv, c.clone(), &chk);
        let cutoff = chk.search_feasible();
        let accepts = |c: &[f64], lo: usize, hi: usize| {
            let mut culprit = usize::MAX;
            st.within_c(c, (lo, hi), cutoff, &mut culprit)
        };
        assert!(accepts(&c, 1, c.len() - 2), "the start is feasible");
        for i in 1..c.len() - 1 {
            let t = st.largest_step(&c, (i, &[1.0])).expect("bounded");
            assert!(t > 0.0, "knot {i} can rise from the start");
            let mut at = c.clone();
            at[i] += t;
            assert!(
                accepts(&at, i, i),
                "knot {i} at its largest value is accepted"
            );
            let mut over = c.clone();
            over[i] += t + 1e-5 * at[i];
            assert!(!accepts(&over, i, i), "knot {i} just above is refused");
        }
        let (lo, hi) = (6, 12);
        let dir: Vec<f64> = (lo..=hi)
            .map(|j| 2.0 * c[j] * (j - lo + 1) as f64)
            .collect();
        let t = st.largest_step(&c, (lo, &dir)).expect("bounded");
        let moved = |t: f64| {
            let mut m = c.clone();
            for (k, d) in dir.iter().enumerate() {
                m[lo + k] += t * d;
            }
            m
        };
        assert!(accepts(&moved(t), lo, hi));
        assert!(!accepts(&moved(t * (1.0 + 1e-5)), lo, hi));
    }

    /// From an infeasible start the step is negative (the search then raises nothing).
    #[test]
    fn an_infeasible_start_gives_a_negative_step() {
        let stage = Stage::from_toml("va.toml", STAGE_VA).unwrap();
        let constraints = for_stage(&stage);
        let joint = JointLimits::new(stage.period_s(), [[None; 6]; 3]);
        let chk = Checker::new(&constraints, &joint, 2.0);
        let tp = path();
        let (a, b) = tp.sections()[0];
        let kv = KnotVector::uniform(a, b, 24);
        let c: Vec<f64> = start(&kv).iter().map(|g| g * 400.0).collect();
        let st = State::new(&tp, kv, c.clone(), &chk);
        let t = st.largest_step(&c, (12, &[1.0])).expect("bounded");
        assert!(t < 0.0, "{t}");
    }
}
