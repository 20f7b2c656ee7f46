//! Time derivatives of u from the profile g(u) = u̇^m (chain rule, robust at rest).
//!
//! With r = 1/m, u̇ = g^r and d/dt = u̇·d/du, every time derivative is a sum of terms
//! c · g^(j·r − i) · Π g⁽ᵏ⁾^pₖ (primes: d/du). Differentiating a term in u and multiplying by
//! u̇ = g^r gives the next order:
//! - ü = r g^(2r−1) g'                       (= ½ d(u̇²)/du)
//! - u⃛ = r(2r−1) g^(3r−2) g'² + r g^(3r−1) g''
//! - u⁗, u⁽⁵⁾ likewise (generated, like terms merged).
//!
//! Near a rest point g ≈ g'(a)(u − a), so a term of order n has g-exponent ≥ n·r − (n − 1).
//! With m = k/(k−1) (k = highest limited order) that is 1 − n/k: every limited order stays
//! finite at rest and u⁽ᵏ⁾ tends to a finite non-zero value. Orders above k blow up there;
//! they are not limited, and at g = 0 exactly a term with a negative exponent is reported
//! as 0 (documented limit: unbounded, unlimited orders are not meaningful at the rest itself).
//!
//! Powers are evaluated as (g^r)^j · g^(−i) with one root per sample ([`super::rest_power`])
//! and power tables.

use super::rest_power::RestPower;

/// Two exponents closer than this are equal (j·r − i is a rational with small denominators).
const EXPONENT_EPS: f64 = 1e-12;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Term {
    coeff: f64,
    /// Power of u̇ = g^r.
    j: i32,
    /// Power of 1/g.
    i: i32,
    /// Powers of g', g'', g''', g''''.
    p: [u8; 4],
}

/// Precomputed chain-rule terms for one rest exponent m.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ChainRule {
    r: f64,
    /// How u̇ = g^r is evaluated.
    power: RestPower,
    orders: Vec<Vec<Term>>,
}

impl ChainRule {
    pub(crate) fn new(m: f64) -> Self {
        let r = 1.0 / m;
        let mut orders = vec![vec![Term {
            coeff: 1.0,
            j: 1,
            i: 0,
            p: [0; 4],
        }]];
        for _ in 1..5 {
            let next = differentiate(orders.last().expect("non-empty"), r);
            orders.push(next);
        }
        ChainRule {
            r,
            power: RestPower::new(r),
            orders,
        }
    }

    /// `[u̇, ü, u⃛, u⁗, u⁽⁵⁾]` from `gd = [g, g', g'', g''', g'''']`; only the first `n` orders
    /// are computed (the rest are 0).
    pub(crate) fn motion(&self, gd: &[f64], n: usize) -> [f64; 5] {
        let g = gd[0].max(0.0);
        let mut out = [0.0; 5];
        if g <= 0.0 {
            for (o, terms) in self.orders.iter().enumerate().take(n) {
                out[o] = terms
                    .iter()
                    .filter(|t| (t.j as f64 * self.r - t.i as f64).abs() < EXPONENT_EPS)
                    .map(|t| t.coeff * dprod(t, gd))
                    .sum();
            }
            return out;
        }
        let w = self.power.of(g);
        let inv_g = 1.0 / g;
        // Power tables instead of `powi` per term: u̇^j (j ≤ 5), g^(−i) (i ≤ 4), (g⁽ᵏ⁾)^p (p ≤ 5).
        let w_pow = powers(w);
        let inv_pow = powers(inv_g);
        let d_pow: [[f64; MAX_POWER + 1]; 4] =
            std::array::from_fn(|k| powers(gd.get(k + 1).copied().unwrap_or(0.0)));
        for (o, terms) in self.orders.iter().enumerate().take(n) {
            let mut sum = 0.0;
            for t in terms {
                let mut v = t.coeff * w_pow[t.j as usize] * inv_pow[t.i as usize];
                for (k, &p) in t.p.iter().enumerate() {
                    if p > 0 {
                        v *= d_pow[k][p as usize];
                    }
                }
                sum += v;
            }
            out[o] = sum;
        }
        out
    }
}

/// Highest power any chain-rule term of order ≤ 5 takes of u̇, 1/g or a derivative of g.
const MAX_POWER: usize = 5;

/// [1, x, x², …, x⁵].
fn powers(x: f64) -> [f64; MAX_POWER + 1] {
    let mut out = [1.0; MAX_POWER + 1];
    for k in 1..=MAX_POWER {
        out[k] = out[k - 1] * x;
    }
    out
}

fn dprod(t: &Term, gd: &[f64]) -> f64 {
    let mut v = 1.0;
    for (k, &p) in t.p.iter().enumerate() {
        if p > 0 {
            v *= gd.get(k + 1).copied().unwrap_or(0.0).powi(p as i32);
        }
    }
    v
}

/// d/dt of a sum of terms = g^r · d/du.
fn differentiate(terms: &[Term], r: f64) -> Vec<Term> {
    let mut out: Vec<Term> = Vec::new();
    let mut push = |t: Term| {
        if t.coeff == 0.0 {
            return;
        }
        if let Some(e) = out
            .iter_mut()
            .find(|e| e.j == t.j && e.i == t.i && e.p == t.p)
        {
            e.coeff += t.coeff;
        } else {
            out.push(t);
        }
    };
    for t in terms {
        // d/du g^(j r − i) = (j r − i) g^(j r − i − 1) g'
        let e = t.j as f64 * r - t.i as f64;
        let mut p = t.p;
        p[0] += 1;
        push(Term {
            coeff: t.coeff * e,
            j: t.j + 1,
            i: t.i + 1,
            p,
        });
        // d/du (g⁽ᵏ⁾)^p = p (g⁽ᵏ⁾)^(p−1) g⁽ᵏ⁺¹⁾
        for k in 0..3 {
            if t.p[k] > 0 {
                let mut p = t.p;
                p[k] -= 1;
                p[k + 1] += 1;
                push(Term {
                    coeff: t.coeff * t.p[k] as f64,
                    j: t.j + 1,
                    i: t.i,
                    p,
                });
            }
        }
    }
    out.retain(|t| t.coeff.abs() > 0.0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// u(t) = t³ on t > 0: u̇ = 3t² = 3u^(2/3), so g = u̇^(3/2) = 3^(3/2)·u (exactly linear:
    /// the jerk-limited rest shape). Then ü = 6t, u⃛ = 6, u⁗ = 0.
    #[test]
    fn jerk_rest_shape_is_exact() {
        let cr = ChainRule::new(1.5);
        let k = 3f64.powf(1.5);
        for &t in &[0.0, 0.1, 0.5, 2.0] {
            let u: f64 = t * t * t;
            let m = cr.motion(&[k * u, k, 0.0, 0.0, 0.0], 4);
            assert_relative_eq!(m[0], 3.0 * t * t, epsilon = 1e-12, max_relative = 1e-12);
            assert_relative_eq!(m[1], 6.0 * t, epsilon = 1e-12, max_relative = 1e-12);
            assert_relative_eq!(m[2], 6.0, epsilon = 1e-10, max_relative = 1e-10);
            assert_relative_eq!(m[3], 0.0, epsilon = 1e-9);
        }
    }

    /// u(t) = sin t on (0, π/2): u̇ = cos t, g = u̇² = 1 − u² (m = 2); all five derivatives.
    #[test]
    fn matches_closed_form_trajectory() {
        let cr = ChainRule::new(2.0);
        for &t in &[0.2f64, 0.7, 1.3] {
            let u = t.sin();
            let gd = [1.0 - u * u, -2.0 * u, -2.0, 0.0, 0.0];
            let m = cr.motion(&gd, 5);
            let want = [t.cos(), -t.sin(), -t.cos(), t.sin(), t.cos()];
            for k in 0..5 {
                assert_relative_eq!(m[k], want[k], epsilon = 1e-12, max_relative = 1e-10);
            }
        }
    }
}
