//! u̇ = g^r for the rest exponents r = 1/m = (k − 1)/k, and back g = u̇^m, without `powf` where
//! a cheaper exact route exists: r = ½ is √g, ¾ is (√√g)³, ⅔ is (∛g)², ⅘ is g·g^(−⅕), and
//! m = 2, 3/2, 4/3, 5/4 are u̇², u̇·√u̇, u̇·∛u̇, u̇·√√u̇. The inverse fifth
//! root splits g = 2^e·f (f ∈ [1, 2)) and e = 5q + ρ (ρ ∈ 0 … 4): g^(−⅕) = 2^(−q)·2^(−ρ/5)·f^(−⅕),
//! the last factor from a degree-9 polynomial in f − 1.5 (Chebyshev interpolant, relative error
//! 2e-9, evaluated by Estrin's scheme: four dependent steps, not nine), then one Newton step
//! z ← z·(6 − g·z⁵)/5 (no division; the error e becomes ≈ 3e², 2e-9 → 1.1e-17, below the
//! rounding of f64). This is the one transcendental per constraint sample in the search (perf:
//! `pow` was 18 % of a plan; four Newton steps from a bit-level guess 16 %, two after a quartic
//! 15–18 %).
//!
//! Preconditions: g > 0 and finite; other values (and subnormal g) go through `powf`.

/// f^(−1/5) ≈ Σ cᵢ (f − 1.5)ⁱ on [1, 2] (the degree-9 Chebyshev interpolant in monomial
/// form; relative error at most 2e-9).
const FIFTH_ROOT_POLY: [f64; 10] = [
    0.922_107_912_823_562_7,
    -0.122_947_722_362_893_8,
    0.049_178_820_764_421,
    -0.024_042_943_914_278_19,
    0.012_831_476_135_818_32,
    -0.007_186_135_338_003_387,
    0.004_056_048_443_476_358_5,
    -0.002_392_275_831_698_498_4,
    0.001_873_697_829_432_785_6,
    -0.001_142_955_916_293_431,
];
/// 2^(−ρ/5), ρ = 0 … 4.
const FIFTH_ROOT_OF_HALF_POWERS: [f64; 5] = [
    1.0,
    0.870_550_563_296_123,
    0.757_858_283_255_199,
    0.659_753_955_386_447,
    0.574_349_177_498_517,
];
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
    /// r = 2 (g = u̇^m for m = 2 …).
    Two,
    /// r = 3/2.
    ThreeHalves,
    /// r = 4/3.
    FourThirds,
    /// r = 5/4.
    FiveQuarters,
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
        } else if near(2.0) {
            RestPower::Two
        } else if near(1.5) {
            RestPower::ThreeHalves
        } else if near(4.0 / 3.0) {
            RestPower::FourThirds
        } else if near(1.25) {
            RestPower::FiveQuarters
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
            RestPower::Two => g * g,
            RestPower::ThreeHalves => g * g.sqrt(),
            RestPower::FourThirds => g * g.cbrt(),
            RestPower::FiveQuarters => g * g.sqrt().sqrt(),
            RestPower::General(r) => g.powf(r),
        }
    }

    fn exponent(self) -> f64 {
        match self {
            RestPower::Half => 0.5,
            RestPower::TwoThirds => 2.0 / 3.0,
            RestPower::ThreeQuarters => 0.75,
            RestPower::FourFifths => 0.8,
            RestPower::Two => 2.0,
            RestPower::ThreeHalves => 1.5,
            RestPower::FourThirds => 4.0 / 3.0,
            RestPower::FiveQuarters => 1.25,
            RestPower::General(r) => r,
        }
    }
}

/// g^(−1/5) for a positive normal g.
fn inverse_fifth_root(g: f64) -> f64 {
    const MANTISSA: u64 = (1 << 52) - 1;
    let bits = g.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let f = f64::from_bits((bits & MANTISSA) | 1.0f64.to_bits());
    let (q, rho) = (e.div_euclid(5), e.rem_euclid(5) as usize);
    let two_to_minus_q = f64::from_bits(((1023 - q) as u64) << 52);
    let [c0, c1, c2, c3, c4, c5, c6, c7, c8, c9] = FIFTH_ROOT_POLY;
    let t = f - 1.5;
    let t2 = t * t;
    let t4 = t2 * t2;
    let low = (c0 + c1 * t) + t2 * (c2 + c3 * t);
    let mid = (c4 + c5 * t) + t2 * (c6 + c7 * t);
    let poly = low + t4 * (mid + t4 * (c8 + c9 * t));
    let z = two_to_minus_q * FIFTH_ROOT_OF_HALF_POWERS[rho] * poly;
    let z2 = z * z;
    z * (0.2 * (6.0 - g * (z2 * z2 * z)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Every route agrees with `powf` over 600 orders of magnitude (to 1e-13: `powf` itself is
    /// off by |ln g|·δr, δr the rounding of 2/3 in f64, ≈ 1e-14 at g = 1e100).
    #[test]
    fn routes_match_powf() {
        let rs = [0.5, 2.0 / 3.0, 0.75, 0.8, 0.3, 2.0, 1.5, 4.0 / 3.0, 1.25];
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

    /// The inverse fifth root is exact to rounding across whole binades and every residue of
    /// the exponent mod 5 (the polynomial guess and its Newton steps): g·z⁵ = 1 to the few ulps
    /// of the product itself. (`powf(-0.2)` is no reference here: −0.2 is not exact in f64, and
    /// at g = 2^±1000 that alone moves the result by 8e-15.)
    #[test]
    fn inverse_fifth_root_is_exact_across_binades() {
        for e in [-1000, -7, -1, 0, 1, 2, 3, 4, 5, 700] {
            for k in 0..2000 {
                let g = (1.0 + k as f64 / 2000.0) * 2f64.powi(e);
                let z = inverse_fifth_root(g);
                assert_relative_eq!(g * z.powi(5), 1.0, max_relative = 2e-15);
            }
        }
    }

    /// The rest exponents m = k/(k−1), k = 2 … 5, and their inverses get their exact routes.
    #[test]
    fn rest_exponents_get_their_routes() {
        let cases = [
            (2.0, RestPower::Half, RestPower::Two),
            (1.5, RestPower::TwoThirds, RestPower::ThreeHalves),
            (4.0 / 3.0, RestPower::ThreeQuarters, RestPower::FourThirds),
            (1.25, RestPower::FourFifths, RestPower::FiveQuarters),
        ];
        for (m, speed, back) in cases {
            assert_eq!(RestPower::new(1.0 / m), speed, "m = {m}");
            assert_eq!(RestPower::new(m), back, "m = {m}");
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
