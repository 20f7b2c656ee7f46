//! The one source of Gauss–Legendre (and Gauss–Lobatto) rules: the tabulated 8-point rules for
//! arc lengths and the time integral of the trajectory tables, and N-point Gauss–Legendre on
//! [0, 1] ([`gauss_legendre_01`]) for the planner's per-span time.
//!
//! The 8-point rule is exact for polynomials of degree 15; the table builder (see
//! [`crate::trajectory::table`]) splits pieces until the rule on a piece agrees with the rule on its two
//! halves, so the rule on any sub-interval [0, τ] of a piece is at least as accurate.

/// Nodes and weights on [-1, 1], 8 points (digits as tabulated).
#[allow(clippy::excessive_precision)]
pub(crate) const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// Gauss–Lobatto nodes and weights on [-1, 1], 8 points (exact for degree 13), end points
/// included: used only to cross-check a piece, because its end nodes see a kink of the
/// integrand close to a piece end that every Gauss node misses.
#[allow(clippy::excessive_precision)]
const LOBATTO8: [(f64, f64); 8] = [
    (-1.0, 1.0 / 28.0),
    (-0.871_740_148_509_606_6, 0.210_704_227_143_506_04),
    (-0.591_700_181_433_142_3, 0.341_122_692_483_504_4),
    (-0.209_299_217_902_478_87, 0.412_458_794_658_703_9),
    (0.209_299_217_902_478_87, 0.412_458_794_658_703_9),
    (0.591_700_181_433_142_3, 0.341_122_692_483_504_4),
    (0.871_740_148_509_606_6, 0.210_704_227_143_506_04),
    (1.0, 1.0 / 28.0),
];

/// ∫ₐᵇ f(τ) dτ by the 8-point Gauss–Lobatto rule (evaluates f at a and b).
pub(crate) fn lobatto8(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> f64 {
    rule(&LOBATTO8, f, a, b)
}

fn rule(nodes: &[(f64, f64)], f: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> f64 {
    let mid = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let mut sum = 0.0;
    for &(x, w) in nodes {
        sum += w * f(mid + half * x);
    }
    sum * half
}

/// ∫ₐᵇ f(τ) dτ by the 8-point Gauss–Legendre rule. The end points themselves are never
/// evaluated, which is what makes the rest-end substitution usable (f is 0/0 there).
pub(crate) fn gauss8(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> f64 {
    rule(&GL8, f, a, b)
}

/// Gauss–Legendre nodes and weights mapped onto [0, 1], N points (exact for degree 2N − 1):
/// the roots of P_N by Newton's method from Tricomi's initial guesses (no table, any N).
pub(crate) fn gauss_legendre_01<const N: usize>() -> [(f64, f64); N] {
    /// Newton stops when its step is below this (the roots are then exact to rounding).
    const ROOT_STEP_TOL: f64 = 1e-16;
    /// Newton iterations at most (it converges in about five from these guesses).
    const MAX_NEWTON: usize = 100;
    let n = N;
    let mut out = [(0.0, 0.0); N];
    for (k, slot) in out.iter_mut().enumerate() {
        let mut x = (std::f64::consts::PI * (k as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..MAX_NEWTON {
            let (mut p0, mut p1) = (1.0, x);
            for j in 2..=n {
                let p2 = ((2 * j - 1) as f64 * x * p1 - (j - 1) as f64 * p0) / j as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < ROOT_STEP_TOL {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        *slot = (0.5 * (1.0 - x), 0.5 * w);
    }
    out
}

#[cfg(test)]
mod tests {
    /// The generated 8-point rule is the tabulated one.
    #[test]
    fn generated_rule_matches_the_table() {
        let mut rule = gauss_legendre_01::<8>();
        rule.sort_by(|a, b| a.0.total_cmp(&b.0));
        for ((x, w), (tx, tw)) in rule.iter().zip(GL8.iter()) {
            assert_relative_eq!(*x, 0.5 * (1.0 + tx), epsilon = 1e-15);
            assert_relative_eq!(*w, 0.5 * tw, epsilon = 1e-15);
        }
    }

    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn exact_for_degree_fifteen() {
        let mut f = |x: f64| x.powi(15) + 3.0 * x.powi(7) - 1.0;
        let (a, b) = (0.25_f64, 1.75_f64);
        let exact = |x: f64| x.powi(16) / 16.0 + 3.0 * x.powi(8) / 8.0 - x;
        assert_relative_eq!(
            gauss8(&mut f, a, b),
            exact(b) - exact(a),
            max_relative = 1e-13
        );
    }

    #[test]
    fn lobatto_exact_for_degree_thirteen() {
        let mut f = |x: f64| x.powi(13) - 2.0 * x.powi(4);
        let exact = |x: f64| x.powi(14) / 14.0 - 0.4 * x.powi(5);
        assert_relative_eq!(
            lobatto8(&mut f, 0.5, 2.0),
            exact(2.0) - exact(0.5),
            max_relative = 1e-13
        );
    }

    #[test]
    fn smooth_function() {
        let mut f = |x: f64| x.cos();
        assert_relative_eq!(
            gauss8(&mut f, 0.0, 1.0),
            1.0_f64.sin(),
            max_relative = 1e-15
        );
    }
}
