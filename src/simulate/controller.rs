//! The discrete servo law of one axis: an optional notch on the position error, then PID.
//!
//! Continuous design (gains in SI on the extension error e = r − y, metres → newtons):
//!
//!   C(s) = N(s)·(kp + ki/s + kd·s/(1 + s/ω_f)),
//!   N(s) = (s² + 2ζ_z·ω_n·s + ω_n²) / (s² + 2ζ_p·ω_n·s + ω_n²)   (identity without a notch)
//!
//! Each part is discretised by Tustin's rule s ← K·(z − 1)/(z + 1): K = 2/T for the integral
//! and the derivative (the integral is the trapezoidal sum i_k = i_{k−1} + ki·T·(e_k + e_{k−1})/2,
//! so a constant error e grows the force by ki·T·e per period exactly), K = ω_n/tan(ω_nT/2) for
//! the notch (prewarped: the discrete notch sits exactly at ω_n).
//!
//! Anti-windup by conditional integration: while the force is saturated the integral does not
//! grow in the direction that deepens the saturation.

use nalgebra::Complex;

/// The gains of one axis (SI, on the extension error).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Gains {
    /// Proportional gain (N/m).
    pub kp_n_per_m: f64,
    /// Integral gain (N/(m·s)).
    pub ki_n_per_m_s: f64,
    /// Derivative gain (N·s/m).
    pub kd_n_s_per_m: f64,
    /// ω_f/2π (Hz).
    pub derivative_filter_hz: f64,
    /// Notch filter in series, when the controller has one.
    pub notch: Option<Notch>,
}

/// N(s) above: centre ω_n = 2π·`hz`, zeros damped by ζ_z, poles by ζ_p.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Notch {
    /// Centre frequency ω_n/2π (Hz).
    pub hz: f64,
    /// Damping ratio ζ_z of the zeros.
    pub zero_damping_ratio: f64,
    /// Damping ratio ζ_p of the poles.
    pub pole_damping_ratio: f64,
}

/// A biquad b₀ + b₁z⁻¹ + b₂z⁻² over 1 + a₁z⁻¹ + a₂z⁻² (direct form II transposed).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    state: [f64; 2],
}

impl Biquad {
    fn notch(n: &Notch, period_s: f64) -> Biquad {
        let w = std::f64::consts::TAU * n.hz;
        let k = w / (w * period_s / 2.0).tan();
        let quad = |zeta: f64| {
            let (k2, w2, m) = (k * k, w * w, 2.0 * zeta * w * k);
            [k2 + m + w2, 2.0 * (w2 - k2), k2 - m + w2]
        };
        let (num, den) = (quad(n.zero_damping_ratio), quad(n.pole_damping_ratio));
        Biquad {
            b: num.map(|c| c / den[0]),
            a: [den[1] / den[0], den[2] / den[0]],
            state: [0.0; 2],
        }
    }

    fn filter(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.state[0];
        self.state[0] = self.b[1] * x - self.a[0] * y + self.state[1];
        self.state[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// Polynomials in z (ascending powers) of b(z)/a(z).
    fn polynomials(&self) -> (Vec<f64>, Vec<f64>) {
        (
            vec![self.b[2], self.b[1], self.b[0]],
            vec![self.a[1], self.a[0], 1.0],
        )
    }
}

/// The running controller of one axis.
#[derive(Debug, Clone)]
pub struct Controller {
    gains: Gains,
    period_s: f64,
    notch: Option<Biquad>,
    /// Tustin derivative: (1 + K/ω_f)·d_k + (1 − K/ω_f)·d_{k−1} = kd·K·(e_k − e_{k−1}).
    d_lead: f64,
    d_lag: f64,
    integral_n: f64,
    derivative_n: f64,
    last_error_m: f64,
}

impl Controller {
    /// A controller at rest whose integral holds `integral_n` (bumpless start).
    pub fn new(gains: Gains, period_s: f64, integral_n: f64) -> Controller {
        let k = 2.0 / period_s;
        let wf = std::f64::consts::TAU * gains.derivative_filter_hz;
        Controller {
            gains,
            period_s,
            notch: gains.notch.as_ref().map(|n| Biquad::notch(n, period_s)),
            d_lead: 1.0 + k / wf,
            d_lag: 1.0 - k / wf,
            integral_n,
            derivative_n: 0.0,
            last_error_m: 0.0,
        }
    }

    /// The feedback force for this period's error; `saturated` is the sign (−1, 0, +1) of
    /// the clipping applied in the previous period (anti-windup).
    pub fn update(&mut self, error_m: f64, saturated: i8) -> f64 {
        let e = match &mut self.notch {
            Some(n) => n.filter(error_m),
            None => error_m,
        };
        let g = &self.gains;
        let step = g.ki_n_per_m_s * self.period_s * 0.5 * (e + self.last_error_m);
        if step * f64::from(saturated) <= 0.0 {
            self.integral_n += step;
        }
        let k = 2.0 / self.period_s;
        self.derivative_n = (g.kd_n_s_per_m * k * (e - self.last_error_m)
            - self.d_lag * self.derivative_n)
            / self.d_lead;
        self.last_error_m = e;
        g.kp_n_per_m * e + self.integral_n + self.derivative_n
    }

    /// C(z) as (numerator, denominator), ascending powers of z.
    pub fn transfer_function(&self) -> (Vec<f64>, Vec<f64>) {
        let g = &self.gains;
        let k = 2.0 / self.period_s;
        let (a, b) = (self.d_lead, self.d_lag);
        // Common denominator (z − 1)(a·z + b).
        let den = poly_mul(&[-1.0, 1.0], &[b, a]);
        let p = poly_scale(&den, g.kp_n_per_m);
        let i = poly_scale(
            &poly_mul(&[1.0, 1.0], &[b, a]),
            g.ki_n_per_m_s * self.period_s / 2.0,
        );
        let d = poly_scale(&[1.0, -2.0, 1.0], g.kd_n_s_per_m * k);
        let num = poly_add(&poly_add(&p, &i), &d);
        match &self.notch {
            Some(n) => {
                let (nn, nd) = n.polynomials();
                (poly_mul(&num, &nn), poly_mul(&den, &nd))
            }
            None => (num, den),
        }
    }
}

/// Product of two polynomials (ascending coefficients).
pub fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// Sum of two polynomials.
pub fn poly_add(a: &[f64], b: &[f64]) -> Vec<f64> {
    (0..a.len().max(b.len()))
        .map(|i| a.get(i).unwrap_or(&0.0) + b.get(i).unwrap_or(&0.0))
        .collect()
}

fn poly_scale(a: &[f64], s: f64) -> Vec<f64> {
    a.iter().map(|c| c * s).collect()
}

/// p(z) at a complex z.
pub fn poly_eval(p: &[f64], z: Complex<f64>) -> Complex<f64> {
    p.iter()
        .rev()
        .fold(Complex::new(0.0, 0.0), |acc, &c| acc * z + c)
}
