//! Carrying a profile onto another knot vector: interpolation at the Greville abscissae.
//!
//! A finer level's knots are placed by the coarser level's time and do not nest, so the coarser
//! spline g is re-approximated on the new knot vector. Taking cᵢ = g(ξᵢ) (ξᵢ the Greville
//! abscissae) reproduces only straight lines: its error is O(h²·g''), up to 2·10⁻³ of g on a
//! Lissajous at 10k knots, and every overshoot is a violation the level has to repair before it
//! can scan — where that repair fails, the level starts again from the interpolant (see
//! `section`). Interpolating, Σⱼ cⱼ Nⱼ(ξᵢ) = g(ξᵢ) for every i, reproduces quintics: the
//! error is O(h⁶·g⁽⁶⁾) where g is smooth.
//!
//! The collocation matrix Aᵢⱼ = Nⱼ(ξᵢ) is banded (row i has its non-zeros in the six columns of
//! the span holding ξᵢ, within i − 5 … i + 5) and totally positive (Schoenberg–Whitney holds at
//! the Greville abscissae: Nᵢ(ξᵢ) > 0), so Gaussian elimination without pivoting is stable
//! (de Boor, *A Practical Guide to Splines*, XIII); O(n) work.

use crate::planner::spline::basis::{DEGREE, KnotVector, ORDER};

/// Columns stored per row of the band: i − DEGREE … i + DEGREE.
const BAND: usize = 2 * DEGREE + 1;

/// Control points on `kv` of the spline interpolating `f` at `kv`'s Greville abscissae, or
/// None when elimination meets a zero pivot (not for valid clamped knot vectors).
pub(crate) fn interpolate(kv: &KnotVector, f: impl Fn(f64) -> f64) -> Option<Vec<f64>> {
    let n = kv.controls();
    let mut rows = vec![[0.0f64; BAND]; n];
    let mut rhs: Vec<f64> = Vec::with_capacity(n);
    for (i, row) in rows.iter_mut().enumerate() {
        let xi = kv.greville(i);
        let s = kv.span_of(xi);
        let basis = kv.basis_values(s, xi);
        for (j, &v) in basis.iter().enumerate().take(ORDER) {
            // column s + j sits at offset (s + j) − i + DEGREE of row i
            let off = (s + j + DEGREE).checked_sub(i)?;
            if v != 0.0 {
                *row.get_mut(off)? = v;
            }
        }
        rhs.push(f(xi));
    }
    eliminate(&mut rows, &mut rhs)?;
    Some(rhs)
}

/// Solves the banded system in place (`rows[i][k]` is column i + k − DEGREE), leaving the
/// solution in `rhs`.
fn eliminate(rows: &mut [[f64; BAND]], rhs: &mut [f64]) -> Option<()> {
    let n = rows.len();
    for k in 0..n {
        let pivot = rows[k][DEGREE];
        if pivot == 0.0 || !pivot.is_finite() {
            return None;
        }
        for r in k + 1..(k + DEGREE + 1).min(n) {
            // column k in row r sits at offset k − r + DEGREE
            let off = k + DEGREE - r;
            let factor = rows[r][off] / pivot;
            if factor == 0.0 {
                continue;
            }
            for d in 0..=DEGREE {
                // column k + d: offset DEGREE + d in row k, off + d in row r
                let v = rows[k][DEGREE + d];
                rows[r][off + d] -= factor * v;
            }
            rhs[r] -= factor * rhs[k];
        }
    }
    for k in (0..n).rev() {
        let mut x = rhs[k];
        for d in 1..=DEGREE.min(n - 1 - k) {
            x -= rows[k][DEGREE + d] * rhs[k + d];
        }
        rhs[k] = x / rows[k][DEGREE];
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A quintic is reproduced exactly on any knot vector, with its derivatives.
    #[test]
    fn reproduces_a_quintic() {
        let f = |u: f64| 0.3 * u.powi(5) - u.powi(3) + 2.0 * u - 1.0;
        let df = |u: f64| 1.5 * u.powi(4) - 3.0 * u * u + 2.0;
        for kv in [
            KnotVector::clamped(0.0, 3.0, &[0.4, 1.0, 1.7, 2.2, 2.9]),
            KnotVector::uniform(-1.0, 2.0, 17),
            KnotVector::uniform(0.0, 1.0, 1),
        ] {
            let c = interpolate(&kv, f).expect("solvable");
            for k in 0..=30 {
                let u = kv.a() + (kv.b() - kv.a()) * k as f64 / 30.0;
                let g = kv.eval(&c, u, 2);
                assert_relative_eq!(g[0], f(u), epsilon = 1e-10, max_relative = 1e-10);
                assert_relative_eq!(g[1], df(u), epsilon = 1e-8, max_relative = 1e-8);
            }
        }
    }

    /// Carrying a spline onto non-nested knots: interpolation is far closer than the Greville
    /// values, and both keep the clamped ends.
    #[test]
    fn carries_a_spline_closer_than_greville_values() {
        let coarse = KnotVector::uniform(0.0, 1.0, 8);
        let cc: Vec<f64> = (0..coarse.controls())
            .map(|i| {
                if i == 0 || i + 1 == coarse.controls() {
                    0.0
                } else {
                    1.0 + 0.5 * (i as f64).sin()
                }
            })
            .collect();
        let g = |u: f64| coarse.eval(&cc, u, 1)[0];
        let fine = KnotVector::clamped(
            0.0,
            1.0,
            &(1..23)
                .map(|k| (k as f64 / 23.0).powf(1.2))
                .collect::<Vec<_>>(),
        );
        let interp = interpolate(&fine, g).expect("solvable");
        let grev: Vec<f64> = (0..fine.controls()).map(|i| g(fine.greville(i))).collect();
        let err = |c: &[f64]| {
            (0..=400)
                .map(|k| k as f64 / 400.0)
                .map(|u| (fine.eval(c, u, 1)[0] - g(u)).abs())
                .fold(0.0, f64::max)
        };
        assert!(
            err(&interp) * 20.0 < err(&grev),
            "{} vs {}",
            err(&interp),
            err(&grev)
        );
        assert_relative_eq!(interp[0], 0.0, epsilon = 1e-14);
        assert_relative_eq!(interp[fine.controls() - 1], 0.0, epsilon = 1e-14);
    }
}
