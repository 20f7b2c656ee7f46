//! Traverse time t = ∫ du / u̇ = ∫ g^(−1/m) du, exactly (to quadrature precision) per span.
//!
//! Interior spans: Gauss–Legendre with `NODES` points (g > 0 and polynomial on the span, so
//! g^(−r) is smooth). End spans touch a rest point where g ≈ g'(a)·s, s = |u − a|: the
//! integrand behaves like s^(−r) (r = 1/m), singular. Substituting s = h·τ^q on that span,
//! du = h q τ^(q−1) dτ, turns it into h^(1−r) q τ^(q(1−r)−1) φ(hτ^q)^(−r) with φ = g/s smooth and
//! positive; with q = k = m/(m−1) the power of τ is 0 and Gauss–Legendre in τ is accurate again.
//! The trapezoid rule is never used (it under-reports: it cannot see the singular ends).
//!
//! Each span's time depends on its six control points only, so `SpanNodes` precomputes the
//! basis values at the quadrature nodes and a trial re-evaluates six spans in O(1).

use crate::planner::spline::basis::{KnotVector, ORDER};
use crate::planner::spline::rest_power::RestPower;
use crate::quadrature::gauss_legendre_01;

/// Gauss–Legendre points per span (exact for polynomials of degree 2·NODES − 1).
pub(crate) const NODES: usize = 10;

/// Quadrature nodes of one span: basis values and weights (Jacobian included).
#[derive(Debug, Clone)]
pub(crate) struct SpanNodes {
    /// `basis[q][j]` = N_{s+j}(u_q).
    basis: [[f64; ORDER]; NODES],
    weight: [f64; NODES],
}

/// All spans' nodes of one knot vector.
#[derive(Debug, Clone)]
pub(crate) struct TimeQuadrature {
    spans: Vec<SpanNodes>,
    /// u̇ = g^r, r = 1/m (the integrand is 1/u̇).
    speed: RestPower,
}

impl TimeQuadrature {
    /// Nodes for every span; `m` is the rest exponent (q = m/(m−1) on the end spans).
    pub(crate) fn new(kv: &KnotVector, m: f64) -> Self {
        let gl = gauss_legendre_01::<NODES>();
        let q = m / (m - 1.0);
        let last = kv.spans() - 1;
        // The end spans' nodes sit at distances h·τ^q from the rest, far below the float
        // spacing of u on a short section far from u = 0: their basis is evaluated on knot
        // vectors shifted to put the rest at 0, where those distances are exact.
        let from_start = kv.shifted(kv.a());
        let from_end = kv.shifted(kv.b());
        let spans = (0..kv.spans())
            .map(|s| {
                let (u0, u1) = kv.span_range(s);
                let h = u1 - u0;
                let mut basis = [[0.0; ORDER]; NODES];
                let mut weight = [0.0; NODES];
                for (k, &(tau, w)) in gl.iter().enumerate() {
                    let (local, u, jac) = if s == 0 {
                        (&from_start, h * tau.powf(q), h * q * tau.powf(q - 1.0))
                    } else if s == last {
                        (&from_end, -h * tau.powf(q), h * q * tau.powf(q - 1.0))
                    } else {
                        (kv, u0 + h * tau, h)
                    };
                    basis[k] = local.basis_values(s, u);
                    weight[k] = w * jac;
                }
                SpanNodes { basis, weight }
            })
            .collect();
        TimeQuadrature {
            spans,
            speed: RestPower::new(1.0 / m),
        }
    }

    /// Time to traverse span s with control points c (∞ if g ≤ 0 at a node).
    pub(crate) fn span_time(&self, s: usize, c: &[f64]) -> f64 {
        let nodes = &self.spans[s];
        let cs = &c[s..s + ORDER];
        let mut t = 0.0;
        for (b, w) in nodes.basis.iter().zip(&nodes.weight) {
            let g: f64 = b.iter().zip(cs).map(|(n, c)| n * c).sum();
            if g <= 0.0 {
                return f64::INFINITY;
            }
            t += w / self.speed.of(g);
        }
        t
    }

    pub(crate) fn spans(&self) -> usize {
        self.spans.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Control points of f(u) = u(L − u) from its blossom (e₁/5 and e₂/10 of the inner knots).
    fn parabola(kv: &KnotVector, len: f64, scale: f64) -> Vec<f64> {
        (0..kv.controls())
            .map(|i| {
                let x: Vec<f64> = (1..6).map(|k| kv.knot(i + k)).collect();
                let e1: f64 = x.iter().sum();
                let mut e2 = 0.0;
                for a in 0..5 {
                    for b in a + 1..5 {
                        e2 += x[a] * x[b];
                    }
                }
                scale * (len * e1 / 5.0 - e2 / 10.0)
            })
            .collect()
    }

    /// m = 2, g = α u(L − u): t = ∫ du/√(α u(L−u)) = π/√α exactly.
    #[test]
    fn exact_time_for_parabola_m2() {
        let (len, alpha): (f64, f64) = (3.0, 7.0);
        for spans in [2, 5, 40] {
            let kv = KnotVector::uniform(0.0, len, spans);
            let c = parabola(&kv, len, alpha);
            let tq = TimeQuadrature::new(&kv, 2.0);
            let t: f64 = (0..tq.spans()).map(|s| tq.span_time(s, &c)).sum();
            assert_relative_eq!(t, std::f64::consts::PI / alpha.sqrt(), max_relative = 1e-9);
        }
    }

    /// m = 3/2: t = α^(−2/3) L^(−1/3) B(1/3, 1/3), B(1/3,1/3) = Γ(1/3)²/Γ(2/3).
    #[test]
    fn exact_time_for_parabola_m32() {
        let (len, alpha): (f64, f64) = (2.0, 0.5);
        let gamma13 = 2.678_938_534_707_747_6_f64;
        let gamma23 = 1.354_117_939_426_400_4_f64;
        let want = alpha.powf(-2.0 / 3.0) * len.powf(-1.0 / 3.0) * gamma13 * gamma13 / gamma23;
        let kv = KnotVector::uniform(0.0, len, 9);
        let c = parabola(&kv, len, alpha);
        let tq = TimeQuadrature::new(&kv, 1.5);
        let t: f64 = (0..tq.spans()).map(|s| tq.span_time(s, &c)).sum();
        assert_relative_eq!(t, want, max_relative = 1e-8);
    }
}
