//! An exact arc, helix or LinuxCNC spiral as one toolpath piece, evaluated analytically.
//!
//! With the plane's unit axes ê_a, ê_b, its normal ê_n, centre C (its normal coordinate the
//! start's), start angle θ₀, signed sweep Σ, start radius r₀, radius rate ρ = (r₁ − r₀)/Σ and
//! normal rate ν = (n₁ − n₀)/Σ, at angle offset φ ∈ [0, Σ]:
//!   P(φ) = C + (r₀ + ρφ)·E(θ₀ + φ) + νφ·ê_n,  E(ψ) = cos ψ·ê_a + sin ψ·ê_b.
//! E's derivatives turn it a quarter turn each, E⁽ᵏ⁾(ψ) = E(ψ + kπ/2), and r is linear, so
//!   dᵏP/dφᵏ = r·E⁽ᵏ⁾ + kρ·E⁽ᵏ⁻¹⁾ (+ ν·ê_n for k = 1),
//! exact for every k. The piece's local parameter s ∈ [0, len] runs uniformly in angle,
//! φ = Σ·s/len, so dᵏP/dsᵏ = (Σ/len)ᵏ·dᵏP/dφᵏ.
//!
//! Arc length: |dP/dφ|² = (r₀ + ρφ)² + ρ² + ν², so a circle or helix (ρ = 0) has the constant
//! speed √(r² + ν²) and length |Σ|·√(r² + ν²); a spiral's length is the closed form
//!   ∫√(x² + c²) dx / ρ = [x√(x² + c²) + c²·asinh(x/c)] / (2ρ),  x = r₀ + ρφ, c² = ρ² + ν².
//! With len set to that length the speed is exactly 1 on circles and helices (within
//! LinuxCNC's spiral tolerance, |ρ|/r ≤ 0.1 %, of 1 on spirals).

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// The shape data of an exact arc (independent of the parameter length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArcShape {
    /// Centre, with the start's normal coordinate.
    pub center: V3,
    /// In-plane unit axes and the plane normal.
    pub axes: [V3; 3],
    /// Start angle θ₀ (rad).
    pub theta0: f64,
    /// Signed sweep Σ in radians (positive counter-clockwise about ê_n).
    pub sweep: f64,
    /// Start radius r₀ (stage units).
    pub r0: f64,
    /// dr/dφ.
    pub rho: f64,
    /// dn/dφ.
    pub nu: f64,
}

/// Radius change |ρφ| relative to r₀ below which [`ArcShape::length_to`] uses the midpoint
/// radius instead of the spiral's closed form (both then err by less than 1e-10 relative).
const SPIRAL_REL: f64 = 1e-6;

impl ArcShape {
    /// `[dᵏP/dφᵏ]`, k = 0…5, at angle offset φ.
    pub fn derivatives_phi(&self, phi: f64) -> [V3; 6] {
        let [ea, eb, en] = self.axes;
        let r = self.r0 + self.rho * phi;
        // e(k) = ea·cos(θ + kπ/2) + eb·sin(θ + kπ/2): one sin_cos, then quarter turns.
        let (s, c) = (self.theta0 + phi).sin_cos();
        let quarter = [(c, s), (-s, c), (-c, -s), (s, -c)];
        let e = |k: usize| {
            let (ck, sk) = quarter[k % 4];
            ea * ck + eb * sk
        };
        let mut out = [V3::zeros(); 6];
        out[0] = self.center + e(0) * r + en * (self.nu * phi);
        for (k, o) in out.iter_mut().enumerate().skip(1) {
            *o = e(k) * r + e(k - 1) * (k as f64 * self.rho);
        }
        out[1] += en * self.nu;
        out
    }

    /// P(φ) alone (one sin_cos).
    pub fn position_phi(&self, phi: f64) -> V3 {
        let [ea, eb, en] = self.axes;
        let r = self.r0 + self.rho * phi;
        let (s, c) = (self.theta0 + phi).sin_cos();
        self.center + (ea * c + eb * s) * r + en * (self.nu * phi)
    }

    /// ∫₀^φ |dP/dφ| dφ (signed like φ·Σ, i.e. non-negative for φ between 0 and Σ).
    pub fn length_to(&self, phi: f64) -> f64 {
        let c2 = self.rho * self.rho + self.nu * self.nu;
        let sign = self.sweep.signum();
        let dr = self.rho * phi;
        if dr.abs() <= SPIRAL_REL * self.r0.abs() {
            // Nearly constant radius (e.g. ρ ~ 1e-16 from rounding of the end radius): the
            // closed form below would cancel catastrophically (its error ~ ε·r/|Δr|); the
            // midpoint radius is exact to O((Δr/r)²).
            let r_mid = self.r0 + 0.5 * dr;
            return sign * phi * (r_mid * r_mid + c2).sqrt();
        }
        let c = c2.sqrt();
        let prim = |x: f64| x * (x * x + c2).sqrt() + c2 * (x / c).asinh();
        sign * (prim(self.r0 + self.rho * phi) - prim(self.r0)) / (2.0 * self.rho)
    }

    /// Exact arc length of the whole sweep.
    pub fn length(&self) -> f64 {
        self.length_to(self.sweep)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn spiral_helix() -> ArcShape {
        ArcShape {
            center: V3::new(1.0, 2.0, 0.5),
            axes: [V3::x(), V3::y(), V3::z()],
            theta0: 0.3,
            sweep: -4.0,
            r0: 5.0,
            rho: 0.01,
            nu: 0.2,
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let a = spiral_helix();
        let h = 1e-4;
        for phi in [-0.1, -1.7, -3.9] {
            let d = a.derivatives_phi(phi);
            for k in 0..5 {
                let fd =
                    (a.derivatives_phi(phi + h)[k] - a.derivatives_phi(phi - h)[k]) / (2.0 * h);
                assert_relative_eq!(d[k + 1], fd, epsilon = 1e-6);
            }
        }
    }

    /// The position is the closed form r(φ)·(cos, sin)(θ₀ + φ) + ν·φ about the centre.
    #[test]
    fn position_is_the_closed_form() {
        let a = spiral_helix();
        for phi in [0.0, -0.1, -1.7, -3.9] {
            let r = a.r0 + a.rho * phi;
            let t = a.theta0 + phi;
            let want = a.center + V3::new(r * t.cos(), r * t.sin(), a.nu * phi);
            assert_relative_eq!(a.position_phi(phi), want, epsilon = 1e-12);
            assert_relative_eq!(a.derivatives_phi(phi)[0], want, epsilon = 1e-12);
        }
    }

    #[test]
    fn closed_form_length_matches_quadrature() {
        let a = spiral_helix();
        let n = 20_000;
        let h = a.sweep / n as f64;
        let numeric: f64 = (0..n)
            .map(|i| a.derivatives_phi((i as f64 + 0.5) * h)[1].norm() * h.abs())
            .sum();
        assert_relative_eq!(a.length(), numeric, max_relative = 1e-8);
        let circle = ArcShape {
            rho: 0.0,
            nu: 0.0,
            ..a
        };
        assert_relative_eq!(circle.length(), 4.0 * 5.0, max_relative = 1e-15);
    }
}

#[cfg(test)]
mod length_tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::FRAC_PI_2;

    /// A quarter circle whose end radius differs from the start's by rounding (ρ ~ 1e-16, as
    /// G-code end points produce) has the circle's length, not the cancelled closed form's.
    #[test]
    fn a_rounding_sized_radius_change_keeps_the_circle_length() {
        for rho in [0.0, 5.7e-16, -4.6e-16, 1e-12] {
            let arc = ArcShape {
                center: V3::zeros(),
                axes: [V3::x(), V3::y(), V3::z()],
                theta0: -FRAC_PI_2,
                sweep: FRAC_PI_2,
                r0: 0.2,
                rho,
                nu: 0.0,
            };
            assert_relative_eq!(arc.length(), 0.2 * FRAC_PI_2, max_relative = 1e-11);
        }
    }

    /// A real spiral (radius 1 → 2 over a turn) against the closed form of ∫√(r² + ρ²) dφ.
    #[test]
    fn a_real_spiral_uses_the_closed_form() {
        let rho = 1.0 / (2.0 * std::f64::consts::PI);
        let arc = ArcShape {
            center: V3::zeros(),
            axes: [V3::x(), V3::y(), V3::z()],
            theta0: 0.0,
            sweep: 2.0 * std::f64::consts::PI,
            r0: 1.0,
            rho,
            nu: 0.0,
        };
        // Simpson's rule on 2000 intervals as the independent value.
        let n = 2000;
        let h = arc.sweep / n as f64;
        let f = |phi: f64| ((1.0 + rho * phi).powi(2) + rho * rho).sqrt();
        let simpson: f64 = (0..=n)
            .map(|k| {
                let w = if k == 0 || k == n {
                    1.0
                } else if k % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * f(k as f64 * h)
            })
            .sum::<f64>()
            * h
            / 3.0;
        assert_relative_eq!(arc.length(), simpson, max_relative = 1e-10);
    }
}
