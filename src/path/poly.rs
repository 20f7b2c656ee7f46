//! A polynomial piece of degree ≤ [`MAX_DEGREE`] in 3-D, in power basis over the normalised
//! parameter t = s/len ∈ [0, 1]:
//!   P(t) = a₀ + a₁t + … + a_d t^d,   dᵏP/dsᵏ = len⁻ᵏ · Σ_{j≥k} j!/(j−k)! · a_j t^(j−k).
//! Coefficients in t (not in s) keep the terms of comparable size whatever the piece's length,
//! and a linear reparametrisation (a new len) changes nothing but len.
//!
//! Lines (d = 1), cubic Béziers and C2 spline pieces (d = 3), C4 quintic spline pieces (d = 5)
//! and the blend curves (d = 9: position and four derivatives prescribed at each end) are all
//! of this kind.

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Highest degree held (a degree-9 Hermite piece fixes P … P'''' at both ends).
pub(crate) const MAX_DEGREE: usize = 9;

/// Coefficients of one polynomial piece in t ∈ [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Poly {
    /// a₀ … a_d (entries beyond the degree are zero).
    pub a: [V3; MAX_DEGREE + 1],
    /// Degree d (≤ `MAX_DEGREE`).
    pub degree: usize,
}

impl Poly {
    /// The polynomial with these coefficients (ascending powers of t); trailing exact zeros are
    /// dropped from the degree. Panics if more than `MAX_DEGREE + 1` are given (a programming
    /// error, not an input error).
    pub fn new(coefficients: &[V3]) -> Self {
        assert!(
            coefficients.len() <= MAX_DEGREE + 1,
            "degree above {MAX_DEGREE}"
        );
        let mut a = [V3::zeros(); MAX_DEGREE + 1];
        a[..coefficients.len()].copy_from_slice(coefficients);
        let degree = (0..coefficients.len())
            .rev()
            .find(|&k| a[k] != V3::zeros())
            .unwrap_or(0);
        Poly { a, degree }
    }

    /// A cubic Bézier b₀…b₃ on t ∈ [0, 1].
    pub fn bezier3(b: [V3; 4]) -> Self {
        Poly::new(&[
            b[0],
            3.0 * (b[1] - b[0]),
            3.0 * (b[2] - 2.0 * b[1] + b[0]),
            b[3] - 3.0 * b[2] + 3.0 * b[1] - b[0],
        ])
    }

    /// `[P, dP/dt, …, d⁵P/dt⁵]` at t: the Taylor coefficients at t by repeated synthetic
    /// division (pass k leaves P⁽ᵏ⁾(t)/k! in b\[k\]), times k!.
    pub fn derivatives_t(&self, t: f64) -> [V3; 6] {
        self.jet_t(t, 6)
    }

    /// The first `count` (≤ 6) of [`Poly::derivatives_t`], the rest zero.
    pub fn jet_t(&self, t: f64, count: usize) -> [V3; 6] {
        // The working copy sized to the degree: copying all MAX_DEGREE + 1 coefficients cost
        // more than the arithmetic for the cubics most paths are made of.
        match self.degree {
            0 => jet_of::<1>(&self.a, t, count),
            1 => jet_of::<2>(&self.a, t, count),
            2 => jet_of::<3>(&self.a, t, count),
            3 => jet_of::<4>(&self.a, t, count),
            4 => jet_of::<5>(&self.a, t, count),
            5 => jet_of::<6>(&self.a, t, count),
            _ => jet_of::<{ MAX_DEGREE + 1 }>(&self.a, t, count),
        }
    }

    /// Coordinate `axis` of dᵒʳᵈᵉʳP/dtᵒʳᵈᵉʳ at t (order ≤ 5): [`Poly::jet_t`]'s arithmetic on
    /// one coordinate (synthetic division works coordinate by coordinate), so the same value
    /// bit for bit at a third of the work, for root searches on one axis.
    pub(crate) fn derivative_axis_t(&self, t: f64, order: usize, axis: usize) -> f64 {
        // The coefficients jet_t's working copy holds (all of them above degree 5).
        match self.degree {
            0 => axis_derivative_of::<1>(&self.a, t, order, axis),
            1 => axis_derivative_of::<2>(&self.a, t, order, axis),
            2 => axis_derivative_of::<3>(&self.a, t, order, axis),
            3 => axis_derivative_of::<4>(&self.a, t, order, axis),
            4 => axis_derivative_of::<5>(&self.a, t, order, axis),
            5 => axis_derivative_of::<6>(&self.a, t, order, axis),
            _ => axis_derivative_of::<{ MAX_DEGREE + 1 }>(&self.a, t, order, axis),
        }
    }

    /// The same curve on [t0, t1] reparametrised to [0, 1]: a'ₖ = (t1 − t0)ᵏ·Σ_{j≥k} C(j, k)·a_j·t0^(j−k).
    pub fn sub(&self, t0: f64, t1: f64) -> Self {
        let dt = t1 - t0;
        let mut a = [V3::zeros(); MAX_DEGREE + 1];
        let mut step = 1.0;
        for (k, ak) in a.iter_mut().enumerate().take(self.degree + 1) {
            let mut acc = V3::zeros();
            for j in (k..=self.degree).rev() {
                acc = acc * t0 + self.a[j] * binomial(j, k);
            }
            *ak = acc * step;
            step *= dt;
        }
        Poly {
            a,
            degree: self.degree,
        }
    }

    /// P(t), t ∈ [0, 1] (Horner).
    pub fn position_t(&self, t: f64) -> V3 {
        let mut acc = V3::zeros();
        for j in (0..=self.degree).rev() {
            acc = acc * t + self.a[j];
        }
        acc
    }
}

/// j·(j−1)·…·(j−k+1).
fn falling(j: usize, k: usize) -> f64 {
    ((j + 1 - k)..=j).map(|x| x as f64).product()
}

/// The degree-9 polynomial on t ∈ [0, 1] with dᵏP/dtᵏ(0) = start\[k\] and dᵏP/dtᵏ(1) = end\[k\],
/// k = 0…4 (two-point Hermite interpolation; the unique solution of a 10 × 10 system, solved
/// here in closed form by writing P = Σₖ start\[k\]·H₀ₖ(t) + end\[k\]·H₁ₖ(t)).
pub(crate) fn hermite9(start: &[V3; 5], end: &[V3; 5]) -> Poly {
    // Coefficients of q(t) with the start data: P(t) = T(t) + t⁵·R(t), T the order-4 Taylor
    // polynomial at 0, R of degree 4 fitted to the end data.
    let fact = [1.0, 1.0, 2.0, 6.0, 24.0];
    let mut a = [V3::zeros(); MAX_DEGREE + 1];
    for k in 0..5 {
        a[k] = start[k] / fact[k];
    }
    let taylor = Poly::new(&a[..5]);
    let tv = taylor.derivatives_t(1.0);
    // Residual derivatives at t = 1 that t⁵·R(t) must supply.
    let e: Vec<V3> = (0..5).map(|k| end[k] - tv[k]).collect();
    // dᵏ/dtᵏ [t⁵ R(t)] at t = 1 = Σ_{i≤k} C(k,i)·(5)_(k−i)·R⁽ⁱ⁾(1), (5)_m falling factorial.
    // Solve for R⁽ⁱ⁾(1) in order (lower triangular, diagonal 1).
    let mut r = [V3::zeros(); 5];
    for k in 0..5 {
        let mut acc = e[k];
        for (i, ri) in r.iter().enumerate().take(k) {
            acc -= *ri * (binomial(k, i) * falling(5, k - i));
        }
        r[k] = acc;
    }
    // R(t) = Σᵢ R⁽ⁱ⁾(1)/i!·(t − 1)ⁱ, expanded into powers of t and shifted by t⁵.
    for (i, ri) in r.iter().enumerate() {
        let c = *ri / fact[i];
        for j in 0..=i {
            let sign = if (i - j) % 2 == 0 { 1.0 } else { -1.0 };
            a[5 + j] += c * (binomial(i, j) * sign);
        }
    }
    Poly::new(&a)
}

fn binomial(n: usize, k: usize) -> f64 {
    falling(n, k) / falling(k, k)
}

/// [`Poly::jet_t`] of the polynomial a₀ … a_{N−1} (N = degree + 1; coefficients beyond are zero).
fn jet_of<const N: usize>(a: &[V3; MAX_DEGREE + 1], t: f64, count: usize) -> [V3; 6] {
    const FACTORIAL: [f64; 6] = [1.0, 1.0, 2.0, 6.0, 24.0, 120.0];
    let n = N - 1;
    let mut b: [V3; N] = std::array::from_fn(|j| a[j]);
    let mut out = [V3::zeros(); 6];
    for (k, o) in out.iter_mut().enumerate().take(N.min(count)) {
        for j in (k..n).rev() {
            let next = b[j + 1];
            b[j] += next * t;
        }
        *o = b[k] * FACTORIAL[k];
    }
    out
}

/// [`Poly::derivative_axis_t`] of the polynomial a₀ … a_{N−1}: [`jet_of`] on one coordinate.
fn axis_derivative_of<const N: usize>(
    a: &[V3; MAX_DEGREE + 1],
    t: f64,
    order: usize,
    axis: usize,
) -> f64 {
    const FACTORIAL: [f64; 6] = [1.0, 1.0, 2.0, 6.0, 24.0, 120.0];
    if order >= N.min(6) {
        return 0.0;
    }
    let n = N - 1;
    let mut b: [f64; N] = std::array::from_fn(|j| a[j][axis]);
    for k in 0..=order {
        for j in (k..n).rev() {
            let next = b[j + 1];
            b[j] += next * t;
        }
    }
    b[order] * FACTORIAL[order]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The degree-sized working copy gives the derivatives of the copy of all ten coefficients
    /// (the loop it replaced), for every degree and count, bit for bit.
    #[test]
    fn jet_is_that_of_the_full_copy() {
        let full = |p: &Poly, t: f64, count: usize| {
            const FACTORIAL: [f64; 6] = [1.0, 1.0, 2.0, 6.0, 24.0, 120.0];
            let mut b = p.a;
            let mut out = [V3::zeros(); 6];
            for (k, o) in out.iter_mut().enumerate().take((p.degree + 1).min(count)) {
                for j in (k..p.degree).rev() {
                    let next = b[j + 1];
                    b[j] += next * t;
                }
                *o = b[k] * FACTORIAL[k];
            }
            out
        };
        for degree in 0..=MAX_DEGREE {
            let a: Vec<V3> = (0..=degree)
                .map(|k| V3::new(1.0 + k as f64, 0.5 - 0.3 * k as f64, (k as f64).sin()))
                .collect();
            let p = Poly::new(&a);
            assert_eq!(p.degree, degree);
            for count in 0..=6 {
                for t in [0.0, 0.37, 1.0] {
                    assert_eq!(p.jet_t(t, count), full(&p, t, count), "degree {degree}");
                }
            }
        }
    }

    /// One coordinate of one derivative is that of the whole jet, bit for bit.
    #[test]
    fn axis_derivative_is_that_of_the_jet() {
        for degree in 0..=MAX_DEGREE {
            let a: Vec<V3> = (0..=degree)
                .map(|k| V3::new(1.0 + k as f64, 0.5 - 0.3 * k as f64, (k as f64).sin()))
                .collect();
            let p = Poly::new(&a);
            for t in [0.0, 0.37, 0.9, 1.0] {
                let jet = p.jet_t(t, 6);
                for (order, d) in jet.iter().enumerate() {
                    for axis in 0..3 {
                        let v = p.derivative_axis_t(t, order, axis);
                        assert_eq!(
                            v.to_bits(),
                            d[axis].to_bits(),
                            "degree {degree} order {order}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn hermite9_meets_its_end_data() {
        let v = |x: f64, y: f64| V3::new(x, y, 0.5 * x - y);
        let start = [
            v(1.0, 2.0),
            v(3.0, -1.0),
            v(0.5, 0.25),
            v(-2.0, 1.0),
            v(4.0, 0.0),
        ];
        let end = [
            v(-1.0, 0.0),
            v(0.0, 2.0),
            v(1.0, 1.0),
            v(3.0, -3.0),
            v(0.0, 7.0),
        ];
        let p = hermite9(&start, &end);
        let d0 = p.derivatives_t(0.0);
        let d1 = p.derivatives_t(1.0);
        for k in 0..5 {
            assert_relative_eq!(d0[k], start[k], epsilon = 1e-9);
            assert_relative_eq!(d1[k], end[k], epsilon = 1e-9);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let p = Poly::new(&[
            V3::new(1.0, 0.0, 0.0),
            V3::new(0.0, 2.0, 0.0),
            V3::new(0.0, 0.0, 3.0),
            V3::new(1.0, 1.0, 1.0),
            V3::new(-1.0, 0.5, 0.0),
            V3::new(0.3, 0.0, -0.2),
        ]);
        let h = 1e-5;
        let t = 0.37;
        let d = p.derivatives_t(t);
        let fd = (p.derivatives_t(t + h)[3] - p.derivatives_t(t - h)[3]) / (2.0 * h);
        assert_relative_eq!(d[4], fd, epsilon = 1e-7);
        assert_relative_eq!(d[0], p.position_t(t), epsilon = 1e-15);
    }
}
