//! Backward finite differences of the sampled positions, the derivatives the servo sees.
//!
//! For sample k and order n = 1 … 5:
//!   Δⁿx_k / Tⁿ = Σᵢ₌₀ⁿ (−1)ⁱ·C(n, i)·x_{k−i} / Tⁿ
//! (v = (x_k − x_{k−1})/T, a = (x_k − 2x_{k−1} + x_{k−2})/T², …). Δⁿx/Tⁿ equals the n-th
//! derivative averaged with the cardinal B-spline of degree n − 1 over [t_{k−n}, t_k], so a
//! continuous trajectory within a limit gives differences within it; where a derivative of
//! order n − 1 jumps by Δ (the jerk at a toolpath joint), the n-th difference shows ≈ Δ/T
//! spread over the samples around the jump, and the check reports that as it is.
//!
//! Rounding: the Σ|C(n, i)| = 2ⁿ positions, each within ε·|x| of its true value, give
//! differences that may be off by 2ⁿ·ε·|x|/Tⁿ ([`rounding_slack`]); a limit counts as held
//! within that slack.

/// Binomial coefficients with alternating signs, `COEFFS[n − 1][i]` for order n.
const COEFFS: [[f64; 6]; 5] = [
    [1.0, -1.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, -2.0, 1.0, 0.0, 0.0, 0.0],
    [1.0, -3.0, 3.0, -1.0, 0.0, 0.0],
    [1.0, -4.0, 6.0, -4.0, 1.0, 0.0],
    [1.0, -5.0, 10.0, -10.0, 5.0, -1.0],
];

/// The last six positions of one axis, newest first.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct History {
    x: [f64; 6],
}

impl History {
    /// A history of a point held since forever.
    pub(crate) fn held(x: f64) -> Self {
        History { x: [x; 6] }
    }

    pub(crate) fn push(&mut self, x: f64) {
        self.x.copy_within(0..5, 1);
        self.x[0] = x;
    }

    /// x_{k−i}.
    pub(crate) fn back(&self, i: usize) -> f64 {
        self.x[i]
    }

    /// Δⁿx_k / Tⁿ for n = 1 … 5.
    pub(crate) fn derivative(&self, order: usize, period_s: f64) -> f64 {
        let c = &COEFFS[order - 1];
        let sum: f64 = c[..=order].iter().zip(&self.x).map(|(c, x)| c * x).sum();
        sum / period_s.powi(order as i32)
    }
}

/// Largest rounding error of Δⁿx/Tⁿ for positions of magnitude ≤ `x_max`.
pub(crate) fn rounding_slack(order: usize, x_max: f64, period_s: f64) -> f64 {
    2f64.powi(order as i32) * f64::EPSILON * x_max / period_s.powi(order as i32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Differences of a polynomial of degree n reproduce its n-th derivative exactly, and a
    /// degree-(n+1) one its n-th derivative at the centre t_k − nT/2.
    #[test]
    fn polynomials() {
        let period = 0.01;
        for order in 1..=5 {
            let mut h = History::default();
            let x = |t: f64| t.powi(order as i32 + 1);
            let k = 40.0;
            for i in (0..=order).rev() {
                h.push(x((k - i as f64) * period));
            }
            let centre = (k - order as f64 / 2.0) * period;
            let factorial: f64 = (1..=order + 1).map(|i| i as f64).product();
            // n-th derivative of t^(n+1) is (n+1)!·t.
            assert_relative_eq!(
                h.derivative(order, period),
                factorial * centre,
                max_relative = 1e-6
            );
        }
    }

    #[test]
    fn held_point_has_no_motion() {
        let h = History::held(42.0);
        for order in 1..=5 {
            assert_eq!(h.derivative(order, 5e-5), 0.0);
        }
    }
}
