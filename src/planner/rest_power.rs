//! u̇ = g^r for the rest exponents r = 1/m = (k − 1)/k, without `powf` where a cheaper exact
//! route exists: r = ½ is √g, ¾ is (√√g)³, ⅔ is (∛g)², and ⅘ is g·g^(−⅕) with the inverse fifth
//! root by Newton's iteration z ← z·(6 − g·z⁵)/5 (no division) from a bit-level first guess (the
//! exponent divided by −5, centred: within 3.5 %; the error squares each step, 4 steps reach the rounding
//! of f64). This is the one transcendental per constraint sample in the search (perf: `pow` was
//! 18 % of a plan).
//!
//! Preconditions: g > 0 and finite; other values (and subnormal g) go through `powf`.

/// Newton steps for the inverse fifth root (relative error after each: 3.5e-2 → 4e-3 → 4e-5 →
/// 5e-9 → ε).
const FIFTH_ROOT_STEPS: usize = 4;
/// The bit-level guess of g^(−1/5) is 0 … 7.3 % high (the mantissa's log₂ is linearised);
/// this factor centres it to ±3.5 %.
const GUESS_CENTRE: f64 = 0.9647;
/// Two exponents closer than this are the same.
const EXPONENT_EPS: f64 = 1e-12;

/// How g^r is evaluated for one exponent r.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RestPower {
    /// r = 1/2.
    Half,
    /// r = 2/3.
    TwoThirds,
    /// r = 3/4.
    ThreeQuarters,
    /// r = 4/5.
    FourFifths,
    /// Any other r.
    General(f64),
}

impl RestPower {
    /// The evaluation route for g^r.
    pub(crate) fn new(r: f64) -> Self {
        let near = |x: f64| (r - x).abs() < EXPONENT_EPS;
        if near(0.5) {
            RestPower::Half
        } else if near(2.0 / 3.0) {
            RestPower::TwoThirds
        } else if near(0.75) {
            RestPower::ThreeQuarters
        } else if near(0.8) {
            RestPower::FourFifths
        } else {
            RestPower::General(r)
        }
    }

    /// g^r.
    pub(crate) fn of(self, g: f64) -> f64 {
        if !(g.is_normal() && g > 0.0) {
            return g.powf(self.exponent());
        }
        match self {
            RestPower::Half => g.sqrt(),
            RestPower::TwoThirds => {
                let c = g.cbrt();
                c * c
            }
            RestPower::ThreeQuarters => {
                let q = g.sqrt().sqrt();
                q * q * q
            }
            RestPower::FourFifths => g * inverse_fifth_root(g),
            RestPower::General(r) => g.powf(r),
        }
    }

    fn exponent(self) -> f64 {
        match self {
            RestPower::Half => 0.5,
            RestPower::TwoThirds => 2.0 / 3.0,
            RestPower::ThreeQuarters => 0.75,
            RestPower::FourFifths => 0.8,
            RestPower::General(r) => r,
        }
    }
}

/// g^(−1/5) for a positive normal g.
fn inverse_fifth_root(g: f64) -> f64 {
    // The bit pattern is ≈ 2^52·(1023 + log₂ g): multiplying log₂ g by −1/5 is multiplying the
    // offset from 1.0's pattern by −1/5.
    let one = 1.0f64.to_bits() as i64;
    let bits = g.to_bits() as i64;
    let mut z = GUESS_CENTRE * f64::from_bits((one - (bits - one) / 5) as u64);
    for _ in 0..FIFTH_ROOT_STEPS {
        let z2 = z * z;
        z *= 0.2 * (6.0 - g * (z2 * z2 * z));
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Every route agrees with `powf` over 600 orders of magnitude (to 1e-13: `powf` itself is
    /// off by |ln g|·δr, δr the rounding of 2/3 in f64, ≈ 1e-14 at g = 1e100).
    #[test]
    fn routes_match_powf() {
        let rs = [0.5, 2.0 / 3.0, 0.75, 0.8, 0.3];
        let gs = [
            1e-300, 3.7e-200, 1e-20, 2.2e-9, 0.01, 0.5, 1.0, 7.0, 1e5, 4.4e100, 1e300,
        ];
        for r in rs {
            let p = RestPower::new(r);
            for g in gs {
                assert_relative_eq!(p.of(g), g.powf(r), max_relative = 1e-13);
            }
        }
    }

    /// The exponents of the rest exponents m = k/(k−1), k = 2 … 5, get their exact routes.
    #[test]
    fn rest_exponents_get_their_routes() {
        let cases = [
            (2.0, RestPower::Half),
            (1.5, RestPower::TwoThirds),
            (4.0 / 3.0, RestPower::ThreeQuarters),
            (1.25, RestPower::FourFifths),
        ];
        for (m, want) in cases {
            assert_eq!(RestPower::new(1.0 / m), want, "m = {m}");
        }
    }

    /// Zero, subnormal, infinite and NaN inputs behave as `powf`.
    #[test]
    fn edge_values_follow_powf() {
        let p = RestPower::new(0.8);
        assert_eq!(p.of(0.0), 0.0);
        assert_eq!(p.of(f64::INFINITY), f64::INFINITY);
        assert!(p.of(f64::NAN).is_nan());
        let sub = 1e-310;
        assert_relative_eq!(p.of(sub), sub.powf(0.8), max_relative = 1e-15);
    }
}
