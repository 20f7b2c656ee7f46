//! A rest-to-rest 1-D move as the cascade of n moving averages (FIR filters) of durations
//! T₁ … Tₙ applied to a step of height L (Biagiotti & Melchiorri):
//!
//!   x(t) = L/(T₁⋯Tₙ) · Σ_{A ⊆ {1…n}} (−1)^|A| (t − s_A)₊ⁿ / n!,   s_A = Σ_{i∈A} Tᵢ,
//!
//! so x⁽ⁿ⁾ is piecewise constant (L/∏T times an integer on each interval between the s_A),
//! the motion is at rest outside [0, ΣT] and takes T = ΣTᵢ. It is kept as a [`TimeLaw`]: the
//! interval starts and, on each, the constant x⁽ⁿ⁾ and the Taylor state x … x⁽ⁿ⁻¹⁾ at its start
//! (integrated interval by interval: the closed sum above cancels catastrophically).
//!
//! The peaks of x⁽ᵏ⁾ are exact: on an interval x⁽ᵏ⁾ is a polynomial of degree n − k whose
//! extrema lie at the roots of x⁽ᵏ⁺¹⁾, found from the top order down (each polynomial is
//! monotone between consecutive roots of the next, so one bisection per bracket).
//!
//! [`fastest`] chooses T₁ … Tₙ: time scaling by λ multiplies the peak of x⁽ᵏ⁾ by λ⁻ᵏ, so a
//! shape T (up to scale) takes λ(T)·ΣT with λ = maxₖ (peakₖ/Bₖ)^(1/k); a pattern search in
//! ln T from the ordered start Tₖ = B_{k−1}/Bₖ (B₀ = L: each limit reached and held, exact
//! for n ≤ 3 when the Tₖ decrease) and from one with T₁ = T₂ + … + Tₙ (no cruise) minimises
//! it. The cascade is a feasible profile, not a proven optimum for n ≥ 4: the planner uses
//! it as a plan, never as a bound (see [`super`]).

/// Highest order a time law carries (crackle).
pub const MAX_ORDER: usize = 5;
/// 1/i for the Taylor terms (a division per term was most of an evaluation's time).
const INVERSE: [f64; MAX_ORDER + 2] = [0.0, 1.0, 0.5, 1.0 / 3.0, 0.25, 0.2, 1.0 / 6.0];
/// Interval starts closer than this (relative to the duration) are merged.
const MERGE_REL: f64 = 1e-13;
/// Bisection steps for a root of x⁽ᵏ⁾ inside an interval.
const ROOT_STEPS: usize = 60;
/// Peaks within this (relative) of their limits count as reached.
const VERTEX_REL: f64 = 1e-9;
/// Step below which a root is converged, relative to its interval.
const ROOT_TOL_REL: f64 = 1e-13;
/// Smallest relative step of the pattern search in ln T.
const SEARCH_STEP_MIN: f64 = 4e-6;
/// First relative step of the pattern search in ln T.
const SEARCH_STEP_START: f64 = 0.25;

/// A piecewise-polynomial rest-to-rest time law x(t) on [0, duration] with a piecewise
/// constant top derivative x⁽ⁿ⁾.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeLaw {
    order: usize,
    /// Interval starts, increasing; the last entry is the duration.
    starts: Vec<f64>,
    /// Per interval: x, ẋ, …, x⁽ⁿ⁻¹⁾ at its start, then the constant x⁽ⁿ⁾.
    states: Vec<[f64; MAX_ORDER + 1]>,
}

impl TimeLaw {
    /// The cascade of `durations` (n = its length, 1 … 5, each > 0) moving a length `l`.
    pub fn cascade(l: f64, durations: &[f64]) -> TimeLaw {
        let n = durations.len();
        assert!((1..=MAX_ORDER).contains(&n), "cascade order {n}");
        let total: f64 = durations.iter().sum();
        let scale = l / durations.iter().product::<f64>();
        let mut steps: Vec<(f64, i32)> = (0..1u32 << n)
            .map(|mask| {
                let s: f64 = (0..n)
                    .filter(|i| mask >> i & 1 == 1)
                    .map(|i| durations[i])
                    .sum();
                let sign = if mask.count_ones() % 2 == 0 { 1 } else { -1 };
                (s, sign)
            })
            .collect();
        steps.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut starts = Vec::new();
        let mut level = Vec::new();
        let mut count = 0;
        for (s, sign) in steps {
            count += sign;
            match starts.last() {
                Some(&last) if s - last <= MERGE_REL * total => *level.last_mut().unwrap() = count,
                _ => {
                    starts.push(s);
                    level.push(count);
                }
            }
        }
        // The last start is the end (count 0 after it).
        level.pop();
        let mut states = Vec::with_capacity(level.len());
        let mut state = [0.0; MAX_ORDER + 1];
        for (i, &c) in level.iter().enumerate() {
            state[n] = scale * f64::from(c);
            states.push(state);
            state = taylor(&state, n, starts[i + 1] - starts[i]);
            state[n] = 0.0;
        }
        // Round-off leaves x(T) a few ulps from l: scale the law onto it exactly.
        let fix = if state[0] > 0.0 { l / state[0] } else { 1.0 };
        for s in &mut states {
            s.iter_mut().for_each(|v| *v *= fix);
        }
        TimeLaw {
            order: n,
            starts,
            states,
        }
    }

    /// Top derivative order n.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Duration (s).
    pub fn duration_s(&self) -> f64 {
        *self.starts.last().unwrap_or(&0.0)
    }

    /// Length moved.
    pub fn length(&self) -> f64 {
        match self.states.last() {
            Some(s) => taylor(
                s,
                self.order,
                self.duration_s() - self.starts[self.states.len() - 1],
            )[0],
            None => 0.0,
        }
    }

    /// Interval starts (s), the end excluded.
    pub fn breaks_s(&self) -> &[f64] {
        &self.starts[..self.states.len()]
    }

    /// `[x, ẋ, ẍ, x⃛, x⁗, x⁽⁵⁾]` at t (clamped to [0, duration]; zeros above the order).
    pub fn at(&self, t: f64) -> [f64; MAX_ORDER + 1] {
        if self.states.is_empty() {
            return [0.0; MAX_ORDER + 1];
        }
        let t = t.clamp(0.0, self.duration_s());
        let i = self
            .starts
            .partition_point(|&s| s <= t)
            .clamp(1, self.states.len())
            - 1;
        taylor(&self.states[i], self.order, t - self.starts[i])
    }

    /// The time at which x = `x` (0 ≤ x ≤ length): Newton on the monotone x(t), kept inside
    /// the bracket of its interval (bisection where a step leaves it).
    pub fn time_at(&self, x: f64) -> f64 {
        let k = self
            .states
            .partition_point(|s| s[0] <= x)
            .clamp(1, self.states.len())
            - 1;
        let (t0, n) = (self.starts[k], self.order);
        let state = &self.states[k];
        let (mut lo, mut hi) = (0.0, self.starts[k + 1] - t0);
        let tol = ROOT_TOL_REL * hi;
        let x_hi = taylor_order(state, n, 0, hi);
        let span = x_hi - state[0];
        let mut tau = if span > 0.0 {
            hi * ((x - state[0]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let f_floor = 4.0 * f64::EPSILON * x.abs().max(x_hi.abs());
        for _ in 0..ROOT_STEPS {
            let f = taylor_order(state, n, 0, tau) - x;
            if f.abs() <= f_floor {
                break;
            }
            if f < 0.0 {
                lo = tau;
            } else {
                hi = tau;
            }
            let df = taylor_order(state, n, 1, tau);
            let mut next = tau - f / df;
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - tau).abs() <= tol {
                tau = next;
                break;
            }
            tau = next;
        }
        t0 + tau
    }

    /// Peak |x⁽ᵏ⁾| for k = 1 … n (index k − 1), exact up to round-off.
    pub fn peaks(&self) -> [f64; MAX_ORDER] {
        let n = self.order;
        let mut peak = [0.0f64; MAX_ORDER];
        // x⁽ᵏ⁾(T − t) = ±x⁽ᵏ⁾(t): the intervals that start in the first half hold every peak.
        let half = 0.5 * self.duration_s();
        for (i, state) in self.states.iter().enumerate() {
            if self.starts[i] > half {
                break;
            }
            let h = self.starts[i + 1] - self.starts[i];
            peak[n - 1] = peak[n - 1].max(state[n].abs());
            let mut crit: Vec<f64> = Vec::new();
            for k in (1..n).rev() {
                let value = |tau: f64| taylor_order(state, n, k, tau);
                let mut pts = Vec::with_capacity(crit.len() + 2);
                pts.push(0.0);
                pts.extend(crit.iter().copied());
                pts.push(h);
                for &tau in &pts {
                    peak[k - 1] = peak[k - 1].max(value(tau).abs());
                }
                // Roots of x⁽ᵏ⁾: the critical points of x⁽ᵏ⁻¹⁾.
                let mut roots = Vec::new();
                for w in pts.windows(2) {
                    let (fa, fb) = (value(w[0]), value(w[1]));
                    if fa == 0.0 && w[0] > 0.0 {
                        roots.push(w[0]);
                    } else if fa * fb < 0.0 {
                        let slope = |tau: f64| taylor_order(state, n, k + 1, tau);
                        roots.push(newton_bracketed(&value, &slope, (w[0], w[1]), fa));
                    }
                }
                crit = roots;
            }
        }
        peak
    }
}

/// The state after τ of constant x⁽ⁿ⁾ = `state[n]`.
fn taylor(state: &[f64; MAX_ORDER + 1], n: usize, tau: f64) -> [f64; MAX_ORDER + 1] {
    let mut out = [0.0; MAX_ORDER + 1];
    for (k, o) in out.iter_mut().enumerate().take(n + 1) {
        *o = taylor_order(state, n, k, tau);
    }
    out
}

/// x⁽ᵏ⁾ after τ (Horner in τ over the terms x⁽ᵏ⁺ⁱ⁾τⁱ/i!).
fn taylor_order(state: &[f64; MAX_ORDER + 1], n: usize, k: usize, tau: f64) -> f64 {
    let mut acc = state[n];
    for i in (k..n).rev() {
        acc = state[i] + acc * tau * INVERSE[i - k + 1];
    }
    acc
}

/// The root of `f` in the bracket (f(lo) = `flo`, opposite signs at the ends): Newton with
/// slope `df`, bisection where a step leaves the bracket.
fn newton_bracketed(
    f: &dyn Fn(f64) -> f64,
    df: &dyn Fn(f64) -> f64,
    (mut lo, mut hi): (f64, f64),
    flo: f64,
) -> f64 {
    let tol = ROOT_TOL_REL * (hi - lo);
    let mut x = 0.5 * (lo + hi);
    for _ in 0..ROOT_STEPS {
        let fx = f(x);
        if fx == 0.0 {
            return x;
        }
        if (fx < 0.0) == (flo < 0.0) {
            lo = x;
        } else {
            hi = x;
        }
        let mut next = x - fx / df(x);
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - x).abs() <= tol {
            return next;
        }
        x = next;
    }
    x
}

/// The time a cascade shape `durations` needs under the bounds `limits` (index k − 1 for
/// order k; ∞ where unbounded) once scaled to them: λ·ΣT with λ = maxₖ (peakₖ/Bₖ)^(1/k).
pub fn scaled_time(l: f64, durations: &[f64], limits: &[f64]) -> f64 {
    let law = TimeLaw::cascade(l, durations);
    law.duration_s() * stretch(&law, limits)
}

/// λ = maxₖ (peakₖ/Bₖ)^(1/k) of a law: the time stretch that makes it meet `limits`.
pub fn stretch(law: &TimeLaw, limits: &[f64]) -> f64 {
    let peaks = law.peaks();
    (0..law.order())
        .filter(|&k| limits[k].is_finite())
        .map(|k| (peaks[k] / limits[k]).powf(1.0 / (k + 1) as f64))
        .fold(0.0, f64::max)
}

/// The fastest cascade found for a move of length `l` > 0 under `limits` (index k − 1 for
/// order k, n = `limits.len()` ≤ 5; the first two finite, ∞ where unbounded): its durations,
/// already scaled to the limits.
pub fn fastest(l: f64, limits: &[f64]) -> Vec<f64> {
    let n = limits.len();
    let mut ordered = Vec::with_capacity(n);
    let mut prev = l;
    for &b in limits {
        // An unbounded order gets a short filter (a tenth of the previous one).
        let t = if b.is_finite() {
            prev / b
        } else {
            0.1 * ordered.last().copied().unwrap_or(prev)
        };
        ordered.push(t);
        prev = if b.is_finite() { b } else { prev };
    }
    if let Some(hit) = memo_get(l, limits) {
        return hit;
    }
    // Every limit reached exactly by the ordered start: n active limits on n durations.
    let law = TimeLaw::cascade(l, &ordered);
    let peaks = law.peaks();
    if (0..n).all(|k| limits[k].is_finite() && (peaks[k] / limits[k] - 1.0).abs() <= VERTEX_REL) {
        memo_put(l, limits, &ordered);
        return ordered;
    }
    let mut no_cruise = ordered.clone();
    let rest: f64 = no_cruise[1..].iter().sum();
    no_cruise[0] = no_cruise[0].max(rest);
    let mut best = (f64::INFINITY, ordered.clone());
    for start in [ordered, no_cruise] {
        let found = pattern_search(l, start, limits);
        if found.0 < best.0 {
            best = found;
        }
    }
    let (time, shape) = best;
    let total: f64 = shape.iter().sum();
    let out: Vec<f64> = shape.iter().map(|t| t * time / total).collect();
    memo_put(l, limits, &out);
    out
}

/// Key of a move: the bits of its length and limits.
type MemoKey = (u64, [u64; MAX_ORDER], usize);

/// Recent answers of [`fastest`] (CAM programs repeat move lengths: a drilling grid, array
/// copies); cleared when full.
static MEMO: std::sync::Mutex<Option<std::collections::HashMap<MemoKey, Vec<f64>>>> =
    std::sync::Mutex::new(None);
/// Entries kept by [`MEMO`].
const MEMO_ENTRIES: usize = 4096;

fn memo_key(l: f64, limits: &[f64]) -> MemoKey {
    let mut b = [0u64; MAX_ORDER];
    for (o, x) in b.iter_mut().zip(limits) {
        *o = x.to_bits();
    }
    (l.to_bits(), b, limits.len())
}

fn memo_get(l: f64, limits: &[f64]) -> Option<Vec<f64>> {
    let memo = MEMO.lock().ok()?;
    memo.as_ref()?.get(&memo_key(l, limits)).cloned()
}

fn memo_put(l: f64, limits: &[f64], durations: &[f64]) {
    if let Ok(mut memo) = MEMO.lock() {
        let map = memo.get_or_insert_with(Default::default);
        if map.len() >= MEMO_ENTRIES {
            map.clear();
        }
        map.insert(memo_key(l, limits), durations.to_vec());
    }
}

/// Pattern search on ln T, along each axis and each difference eᵢ − eⱼ (the optimum sits on
/// kinks of the max over orders, where single coordinates stall): (scaled time, shape).
fn pattern_search(l: f64, mut shape: Vec<f64>, limits: &[f64]) -> (f64, Vec<f64>) {
    let n = shape.len();
    let mut dirs: Vec<(usize, Option<usize>)> = (0..n).map(|i| (i, None)).collect();
    for i in 0..n {
        for j in 0..n {
            if i != j {
                dirs.push((i, Some(j)));
            }
        }
    }
    let mut best = scaled_time(l, &shape, limits);
    let mut step = SEARCH_STEP_START;
    while step > SEARCH_STEP_MIN {
        let mut improved = false;
        for &(i, j) in &dirs {
            let signs: &[f64] = if j.is_none() { &[1.0, -1.0] } else { &[1.0] };
            for &dir in signs {
                let mut trial = shape.clone();
                trial[i] *= (dir * step).exp();
                if let Some(j) = j {
                    trial[j] *= (-dir * step).exp();
                }
                let t = scaled_time(l, &trial, limits);
                if t < best * (1.0 - 1e-15) {
                    best = t;
                    shape = trial;
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    (best, shape)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The ordered cascade on the built-in stage's limits meets each limit exactly and takes
    /// L/v + v/a + a/j + j/s + s/c; it ends at rest at L.
    #[test]
    fn ordered_cascade_reaches_every_limit() {
        let b = [3000.0, 2.0e5, 5.0e7, 2.0e11, 1.0e15];
        let l = 100.0;
        let t = [l / b[0], b[0] / b[1], b[1] / b[2], b[2] / b[3], b[3] / b[4]];
        let law = TimeLaw::cascade(l, &t);
        assert_relative_eq!(
            law.duration_s(),
            t.iter().sum::<f64>(),
            max_relative = 1e-14
        );
        assert_relative_eq!(law.length(), l, max_relative = 1e-12);
        let end = law.at(law.duration_s());
        assert_relative_eq!(end[0], l, max_relative = 1e-12);
        for k in 1..5 {
            assert!(end[k].abs() <= 1e-9 * b[k - 1], "order {k}: {}", end[k]);
        }
        let p = law.peaks();
        for k in 0..5 {
            assert_relative_eq!(p[k], b[k], max_relative = 1e-9);
        }
        assert_relative_eq!(
            law.time_at(0.5 * l),
            0.5 * law.duration_s(),
            max_relative = 1e-9
        );
    }

    /// Jerk alone (n = 3): the fastest cascade is the double-S T = 4·(L/2j)^(1/3).
    #[test]
    fn jerk_only_cascade_is_the_double_s() {
        let l = 2.0;
        let lim = [1.0e6, 1.0e6, 1.0];
        let shape = fastest(l, &lim);
        let t: f64 = shape.iter().sum();
        assert_relative_eq!(t, 4.0 * (l / 2.0f64).cbrt(), max_relative = 1e-5);
    }
}
