//! Stability and margins of the sampled loop L(z) = C(z)·P(z), P the exact ZOH plant.
//!
//! - Closed-loop poles: the roots of d_C·d_P + n_C·n_P (eigenvalues of its companion matrix);
//!   the loop is stable when all lie inside the unit circle.
//! - Frequency response on z = e^{jωT}, ω on a log grid from `LOWEST_HZ` to just below
//!   Nyquist: every crossover |L| = 1 gives a phase margin PM = 180° − |arg L| (the least is
//!   reported, the highest crossover frequency is the bandwidth); every phase crossing
//!   arg L = ±180° above the bandwidth gives a gain margin −20·log₁₀|L| (the least reported).
//!   Margins are read on the grid (`GRID_POINTS` points, interpolated between neighbours).

use super::controller::{poly_add, poly_eval, poly_mul};
use nalgebra::{Complex, DMatrix};

/// Lowest frequency of the margin grid (Hz).
const LOWEST_HZ: f64 = 0.1;
/// Points of the log frequency grid.
const GRID_POINTS: usize = 6000;
/// The grid stops this fraction below the Nyquist frequency (where arg P is singular).
const NYQUIST_FRACTION: f64 = 0.999;

/// What the loop analysis found (reported per axis).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LoopMargins {
    /// Highest open-loop crossover |L| = 1 (Hz); `None` when |L| never crosses 1.
    pub crossover_hz: Option<f64>,
    /// Least phase margin over the crossovers (degrees).
    pub phase_margin_deg: Option<f64>,
    /// Least gain margin over the phase crossings above the crossover (dB).
    pub gain_margin_db: Option<f64>,
    /// Largest |pole| of the closed loop (< 1: stable).
    pub spectral_radius: f64,
    /// True when the sampled closed loop is stable (spectral radius < 1).
    pub stable: bool,
}

/// The open loop as polynomials in z.
#[derive(Debug, Clone)]
pub struct OpenLoop {
    /// Numerator coefficients, ascending powers of z.
    pub num: Vec<f64>,
    /// Denominator coefficients, ascending powers of z.
    pub den: Vec<f64>,
}

impl OpenLoop {
    /// C·P from the controller's and the plant's (num, den).
    pub fn new(controller: (Vec<f64>, Vec<f64>), plant: (Vec<f64>, Vec<f64>)) -> OpenLoop {
        OpenLoop {
            num: poly_mul(&controller.0, &plant.0),
            den: poly_mul(&controller.1, &plant.1),
        }
    }

    /// L(e^{jωT}).
    pub fn at_hz(&self, hz: f64, period_s: f64) -> Complex<f64> {
        let z = Complex::from_polar(1.0, std::f64::consts::TAU * hz * period_s);
        poly_eval(&self.num, z) / poly_eval(&self.den, z)
    }

    /// Poles, margins and bandwidth.
    pub fn margins(&self, period_s: f64) -> LoopMargins {
        let spectral_radius = spectral_radius(&poly_add(&self.den, &self.num));
        let nyquist = NYQUIST_FRACTION * 0.5 / period_s;
        let ratio = (nyquist / LOWEST_HZ).powf(1.0 / (GRID_POINTS - 1) as f64);
        let grid: Vec<(f64, Complex<f64>)> = (0..GRID_POINTS)
            .map(|i| {
                let hz = LOWEST_HZ * ratio.powi(i as i32);
                (hz, self.at_hz(hz, period_s))
            })
            .collect();
        let mut crossover_hz = None;
        let mut phase_margin_deg: Option<f64> = None;
        for w in grid.windows(2) {
            let (m0, m1) = (w[0].1.norm().ln(), w[1].1.norm().ln());
            if (m0 >= 0.0) != (m1 >= 0.0) {
                let f = m0 / (m0 - m1);
                let hz = w[0].0 * (w[1].0 / w[0].0).powf(f);
                let l = self.at_hz(hz, period_s);
                let pm = 180.0 - l.arg().abs().to_degrees();
                crossover_hz = Some(hz);
                phase_margin_deg = Some(phase_margin_deg.map_or(pm, |p| p.min(pm)));
            }
        }
        let above = crossover_hz.unwrap_or(0.0);
        let mut gain_margin_db: Option<f64> = None;
        for w in grid.windows(2).filter(|w| w[0].0 >= above) {
            // arg L crosses ±180° where Im L changes sign with Re L < 0.
            let (a, b) = (w[0].1, w[1].1);
            if (a.im >= 0.0) != (b.im >= 0.0) && a.re < 0.0 && b.re < 0.0 {
                let f = a.im / (a.im - b.im);
                let mag = a.norm() + f * (b.norm() - a.norm());
                let gm = -20.0 * mag.log10();
                gain_margin_db = Some(gain_margin_db.map_or(gm, |g| g.min(gm)));
            }
        }
        LoopMargins {
            crossover_hz,
            phase_margin_deg,
            gain_margin_db,
            spectral_radius,
            stable: spectral_radius < 1.0,
        }
    }
}

/// Sum of modal transfer functions n₁/d₁ + n₂/d₂ + … as one (num, den).
pub fn sum_of_modes(modes: &[(Vec<f64>, Vec<f64>)]) -> (Vec<f64>, Vec<f64>) {
    let mut acc = (vec![0.0], vec![1.0]);
    for (n, d) in modes {
        acc = (
            poly_add(&poly_mul(&acc.0, d), &poly_mul(n, &acc.1)),
            poly_mul(&acc.1, d),
        );
    }
    acc
}

/// Iteration cap of the Schur decomposition behind the closed-loop poles. Its QR sweeps
/// converge in a few per eigenvalue on a well-scaled matrix (the loops here are of degree
/// ≤ 10); nalgebra's own `complex_eigenvalues` has no cap, and a companion matrix of
/// non-finite or wildly scaled coefficients never converges, so it would spin forever.
pub const MAX_SCHUR_ITERATIONS: usize = 10_000;

/// Largest |root| of a polynomial (ascending coefficients), from its companion matrix;
/// infinite (the loop is not known to be stable) when the coefficients are not finite or the
/// decomposition does not converge within [`MAX_SCHUR_ITERATIONS`].
pub fn spectral_radius(p: &[f64]) -> f64 {
    if p.iter().any(|c| !c.is_finite()) {
        return f64::INFINITY;
    }
    let degree = p.iter().rposition(|&c| c != 0.0).unwrap_or(0);
    if degree == 0 {
        return 0.0;
    }
    let lead = p[degree];
    let mut companion = DMatrix::<f64>::zeros(degree, degree);
    for i in 1..degree {
        companion[(i, i - 1)] = 1.0;
    }
    for i in 0..degree {
        companion[(i, degree - 1)] = -p[i] / lead;
    }
    match nalgebra::linalg::Schur::try_new(companion, f64::EPSILON, MAX_SCHUR_ITERATIONS) {
        Some(schur) => schur
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max),
        None => f64::INFINITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn spectral_radius_of_known_roots() {
        // (z − 0.5)(z + 0.25) = z² − 0.25z − 0.125; z² + 1 (roots ±j); 2z − 1.
        let table: [(&[f64], f64); 3] = [
            (&[-0.125, -0.25, 1.0], 0.5),
            (&[1.0, 0.0, 1.0], 1.0),
            (&[-1.0, 2.0], 0.5),
        ];
        for (p, radius) in table {
            assert_relative_eq!(spectral_radius(p), radius, epsilon = 1e-12);
        }
    }

    #[test]
    fn non_finite_coefficients_have_no_known_poles() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(spectral_radius(&[1.0, bad, 1.0]), f64::INFINITY);
        }
    }
}
