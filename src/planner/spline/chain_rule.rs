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
//! Every term of order n has j = n and i = p₁ + p₂ + p₃ + p₄ (each d/du adds one factor g⁽ᵏ⁾
//! and one 1/g, or raises a g⁽ᵏ⁾ to g⁽ᵏ⁺¹⁾), so with the normalised derivatives
//! a = g'/g, b = g''/g, c = g'''/g, d = g''''/g each order is u̇ⁿ times a fixed polynomial:
//! - u⃛ = u̇³(k₁a² + k₂b), u⁗ = u̇⁴(k₃a³ + k₄ab + k₅c),
//! - u⁽⁵⁾ = u̇⁵(k₆a⁴ + k₇a²b + k₈b² + k₉ac + k₁₀d)
//!
//! with the coefficients kᵢ generated once per m: one root per sample ([`crate::planner::spline::rest_power`]),
//! one division and about thirty products.

use crate::planner::spline::rest_power::RestPower;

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
    /// How u̇ = g^r is evaluated.
    power: RestPower,
    /// The terms that stay finite and non-zero at g = 0 (exponent j·r − i = 0), with their
    /// order index: what the motion is exactly at a rest point (one term for m = k/(k−1)).
    at_rest: Vec<(usize, Term)>,
    /// Coefficient of each monomial of a = g'/g … d = g''''/g, in [`MONOMIALS`] order.
    mono: [f64; MONOMIALS.len()],
}

/// The monomials (powers of g', g'', g''', g'''') of orders ü … u⁽⁵⁾, in the order
/// [`ChainRule::motion`] evaluates them: ü: a; u⃛: a², b; u⁗: a³, ab, c; u⁽⁵⁾: a⁴, a²b, b², ac, d.
const MONOMIALS: [[u8; 4]; 11] = [
    [1, 0, 0, 0],
    [2, 0, 0, 0],
    [0, 1, 0, 0],
    [3, 0, 0, 0],
    [1, 1, 0, 0],
    [0, 0, 1, 0],
    [4, 0, 0, 0],
    [2, 1, 0, 0],
    [0, 2, 0, 0],
    [1, 0, 1, 0],
    [0, 0, 0, 1],
];

/// The coefficients of [`MONOMIALS`] from the generated terms (each term of order n has j = n
/// and i = Σp, see the module doc).
fn monomial_coefficients(orders: &[Vec<Term>]) -> [f64; MONOMIALS.len()] {
    let mut out = [0.0; MONOMIALS.len()];
    for (o, terms) in orders.iter().enumerate().skip(1) {
        for t in terms {
            debug_assert_eq!(t.j as usize, o + 1);
            debug_assert_eq!(t.i, t.p.iter().map(|&p| p as i32).sum::<i32>());
            let slot = MONOMIALS
                .iter()
                .position(|m| *m == t.p)
                .expect("every chain-rule term of order ≤ 5 is a listed monomial");
            out[slot] += t.coeff;
        }
    }
    out
}

impl ChainRule {
    pub(crate) fn new(m: f64) -> Self {
        let r = 1.0 / m;
        let orders = generated_terms(r);
        let at_rest = orders
            .iter()
            .enumerate()
            .flat_map(|(o, terms)| terms.iter().map(move |t| (o, *t)))
            .filter(|(_, t)| (t.j as f64 * r - t.i as f64).abs() < EXPONENT_EPS)
            .collect();
        ChainRule {
            power: RestPower::new(r),
            mono: monomial_coefficients(&orders),
            at_rest,
        }
    }

    /// `[u̇, ü, u⃛, u⁗, u⁽⁵⁾]` from `gd = [g, g', g'', g''', g'''']`; only the first `n` orders
    /// are computed (the rest are 0).
    pub(crate) fn motion(&self, gd: &[f64], n: usize) -> [f64; 5] {
        let g = gd[0].max(0.0);
        let mut out = [0.0; 5];
        if g <= 0.0 {
            for (o, t) in self.at_rest.iter().filter(|(o, _)| *o < n) {
                out[*o] += t.coeff * dprod(t, gd);
            }
            return out;
        }
        let w = self.power.of(g);
        let inv_g = 1.0 / g;
        let d = |k: usize| gd.get(k).copied().unwrap_or(0.0) * inv_g;
        let (a, b, c, e) = (d(1), d(2), d(3), d(4));
        let k = &self.mono;
        let a2 = a * a;
        out[0] = w;
        if n < 2 {
            return out;
        }
        let w2 = w * w;
        out[1] = w2 * (k[0] * a);
        if n < 3 {
            return out;
        }
        let w3 = w2 * w;
        out[2] = w3 * (k[1] * a2 + k[2] * b);
        if n < 4 {
            return out;
        }
        let w4 = w2 * w2;
        out[3] = w4 * (k[3] * a2 * a + k[4] * a * b + k[5] * c);
        if n < 5 {
            return out;
        }
        out[4] =
            w4 * w * (k[6] * a2 * a2 + k[7] * a2 * b + k[8] * b * b + k[9] * a * c + k[10] * e);
        out
    }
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

/// The terms of u̇ … u⁽⁵⁾ for r = 1/m.
fn generated_terms(r: f64) -> Vec<Vec<Term>> {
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
    orders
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

    /// The monomial form equals the sum of the generated terms c·g^(j·r − i)·Π g⁽ᵏ⁾^pₖ, for
    /// every rest exponent m = k/(k−1) and a general one, on values of both signs.
    #[test]
    fn monomials_match_the_generated_terms() {
        let gds = [
            [0.7, 1.3, -2.1, 0.4, 5.0],
            [1e-6, 2.0, 3.0, -4.0, 0.5],
            [42.0, -0.01, 0.2, 9.0, -3.0],
        ];
        for m in [2.0, 1.5, 4.0 / 3.0, 1.25, 1.7] {
            let cr = ChainRule::new(m);
            for gd in gds {
                let got = cr.motion(&gd, 5);
                for (o, terms) in generated_terms(1.0 / m).iter().enumerate() {
                    let want: f64 = terms
                        .iter()
                        .map(|t| t.coeff * gd[0].powf(t.j as f64 / m - t.i as f64) * dprod(t, &gd))
                        .sum();
                    assert_relative_eq!(got[o], want, max_relative = 1e-11, epsilon = 1e-300);
                }
            }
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
