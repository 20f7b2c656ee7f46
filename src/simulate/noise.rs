//! Position sensor noise: white Gaussian, seeded (the same seed gives the same run).
//!
//! SplitMix64 (Steele, Lea & Flood 2014) for uniform 64-bit words, Box–Muller for the normal
//! deviates; ample for a noise floor (no statistical test depends on more).

/// A seeded N(0, σ²) source.
#[derive(Debug, Clone)]
pub struct Noise {
    state: u64,
    rms: f64,
    spare: Option<f64>,
}

impl Noise {
    /// A source seeded with `seed`, standard deviation `rms` (stage units).
    pub fn new(seed: u64, rms: f64) -> Noise {
        Noise {
            state: seed,
            rms,
            spare: None,
        }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1] (never 0, so the logarithm is finite).
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// The next sample, σ·N(0, 1).
    pub fn sample(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let phi = std::f64::consts::TAU * self.uniform();
        self.spare = Some(self.rms * r * phi.sin());
        self.rms * r * phi.cos()
    }
}
