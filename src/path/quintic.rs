//! Interpolating C4 quintic spline through points in 3-D (`@degree 5`), beside the C2 cubic.
//!
//! Unknowns: the first and second derivatives vᵢ = S'(tᵢ), aᵢ = S''(tᵢ) at every knot (same
//! knots tᵢ as the cubic). On [tᵢ, tᵢ₊₁] (h = hᵢ, τ = (t − tᵢ)/h) the piece is the quintic
//! Hermite interpolant of (pᵢ, vᵢ, aᵢ) and (pᵢ₊₁, vᵢ₊₁, aᵢ₊₁):
//!   S = c₀ + c₁τ + … + c₅τ⁵, c₀ = pᵢ, c₁ = h·vᵢ, c₂ = h²·aᵢ/2,
//!   c₃ = 10A − 4B + C/2, c₄ = −15A + 7B − C, c₅ = 6A − 3B + C/2, with
//!   A = pᵢ₊₁ − c₀ − c₁ − c₂, B = h·vᵢ₊₁ − c₁ − 2c₂, C = h²·aᵢ₊₁ − 2c₂,
//! so S is C2 by construction. Continuity of S''' = 6c₃/h³ | (6c₃ + 24c₄ + 60c₅)/h³ and
//! S'''' = 24c₄/h⁴ | (24c₄ + 120c₅)/h⁴ at every interior knot gives two linear equations per
//! knot in (v, a) of it and its two neighbours: a banded system (bandwidths 3 and 3), solved by
//! Gaussian elimination with partial pivoting within the band, the three axes at once.
//!
//! End conditions: the end derivatives (v, a) are those of the cubic spline with the same end
//! condition (natural, not-a-knot, clamped), so `@ends` keeps its meaning. Periodic curves: the
//! points are repeated periodically [`PERIODIC_PADDING`] knots beyond both ends and the open
//! system is solved on that; the influence of the end data decays by a factor of about 0.43
//! per knot (the quintic spline's dominant Euler–Frobenius root), so at the seam it is below
//! rounding and the curve is C4 across it to rounding.
//!
//! Why: a C2 cubic's S''' jumps at every knot, so a stage limited in jounce or crackle must
//! crawl through every knot (the servo samples see ≈ (2/3)·Δj/T); the quintic's first
//! discontinuous derivative is the fifth.

use super::poly::Poly;
use super::spline::{CubicSpline, EndCondition, Parametrisation, SplineError};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Knots of periodic padding on each side (0.43⁴⁸ ≈ 2e-18).
pub(crate) const PERIODIC_PADDING: usize = 48;
/// Lower and upper bandwidth of the continuity system.
const KL: usize = 3;
const KU: usize = 3;
/// Row storage width after pivoting fill-in.
const W: usize = 2 * KL + KU + 1;

/// A quintic spline: knots, points and the derivatives S', S'' at every knot.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct QuinticSpline {
    /// Knots tᵢ (the cubic spline's parameter, ascending).
    pub knots: Vec<f64>,
    /// Points pᵢ = S(tᵢ) (stage units).
    pub points: Vec<V3>,
    /// First derivatives vᵢ = S'(tᵢ).
    pub d1: Vec<V3>,
    /// Second derivatives aᵢ = S''(tᵢ).
    pub d2: Vec<V3>,
}

/// Coefficients of (c₃, c₄, c₅) on (p₀, v₀, a₀, p₁, v₁, a₁) for interval length h.
fn high_coefficients(h: f64) -> [[f64; 6]; 3] {
    let h2 = h * h;
    [
        [-10.0, -6.0 * h, -1.5 * h2, 10.0, -4.0 * h, 0.5 * h2],
        [15.0, 8.0 * h, 1.5 * h2, -15.0, 7.0 * h, -h2],
        [-6.0, -3.0 * h, -0.5 * h2, 6.0, -3.0 * h, 0.5 * h2],
    ]
}

/// (S''' at the start, S''' at the end, S'''' at the start, S'''' at the end) as coefficient
/// rows on (p₀, v₀, a₀, p₁, v₁, a₁).
fn end_rows(h: f64) -> [[f64; 6]; 4] {
    let [c3, c4, c5] = high_coefficients(h);
    let (h3, h4) = (h * h * h, h * h * h * h);
    let mut out = [[0.0; 6]; 4];
    for k in 0..6 {
        out[0][k] = 6.0 * c3[k] / h3;
        out[1][k] = (6.0 * c3[k] + 24.0 * c4[k] + 60.0 * c5[k]) / h3;
        out[2][k] = 24.0 * c4[k] / h4;
        out[3][k] = (24.0 * c4[k] + 120.0 * c5[k]) / h4;
    }
    out
}

impl QuinticSpline {
    /// The interpolating quintic through `points` (same conventions as
    /// [`CubicSpline::interpolate`]).
    pub(crate) fn interpolate(
        points: &[V3],
        parametrisation: Parametrisation,
        ends: EndCondition,
    ) -> Result<Self, SplineError> {
        let cubic = CubicSpline::interpolate(points, parametrisation, ends)?;
        let n = cubic.pieces();
        let end_data = |i: usize, t: f64| {
            let e = cubic.evaluate(i, t);
            (e[1], e[2])
        };
        if ends != EndCondition::Periodic {
            let start = end_data(0, cubic.knots[0]);
            let end = end_data(n - 1, cubic.knots[n]);
            let (d1, d2) = solve(&cubic.knots, &cubic.points, start, end)?;
            return Ok(QuinticSpline {
                knots: cubic.knots,
                points: cubic.points,
                d1,
                d2,
            });
        }
        // Periodic: one period is points 0..n (points[n] = points[0]).
        let pad = PERIODIC_PADDING;
        let h: Vec<f64> = cubic.knots.windows(2).map(|w| w[1] - w[0]).collect();
        let total = n + 2 * pad;
        let mut t = Vec::with_capacity(total + 1);
        let mut p = Vec::with_capacity(total + 1);
        t.push(0.0);
        for k in 0..=total {
            let idx = (k + n * pad - pad) % n;
            p.push(cubic.points[idx]);
            if k < total {
                let next = t[k] + h[idx];
                t.push(next);
            }
        }
        let wrap = |k: usize| (k + n * pad - pad) % n;
        let start = end_data(wrap(0), cubic.knots[wrap(0)]);
        let end = end_data(wrap(total) % n, cubic.knots[wrap(total) % n]);
        let (d1, d2) = solve(&t, &p, start, end)?;
        let mut v: Vec<V3> = d1[pad..=pad + n].to_vec();
        let mut a: Vec<V3> = d2[pad..=pad + n].to_vec();
        v[n] = v[0];
        a[n] = a[0];
        Ok(QuinticSpline {
            knots: cubic.knots,
            points: cubic.points,
            d1: v,
            d2: a,
        })
    }

    /// Number of pieces (points − 1).
    pub(crate) fn pieces(&self) -> usize {
        self.points.len() - 1
    }

    /// Piece i as a polynomial in τ = (t − tᵢ)/hᵢ ∈ [0, 1].
    pub(crate) fn piece(&self, i: usize) -> Poly {
        let h = self.knots[i + 1] - self.knots[i];
        let data = [
            self.points[i],
            self.d1[i],
            self.d2[i],
            self.points[i + 1],
            self.d1[i + 1],
            self.d2[i + 1],
        ];
        let high = high_coefficients(h);
        let comb = |row: &[f64; 6]| {
            row.iter()
                .zip(&data)
                .fold(V3::zeros(), |acc, (c, d)| acc + d * *c)
        };
        Poly::new(&[
            data[0],
            data[1] * h,
            data[2] * (0.5 * h * h),
            comb(&high[0]),
            comb(&high[1]),
            comb(&high[2]),
        ])
    }
}

/// Knot derivatives (v, a) for points `p` on knots `t` with the end values given.
fn solve(
    t: &[f64],
    p: &[V3],
    start: (V3, V3),
    end: (V3, V3),
) -> Result<(Vec<V3>, Vec<V3>), SplineError> {
    let n = p.len() - 1;
    let mut v = vec![V3::zeros(); n + 1];
    let mut a = vec![V3::zeros(); n + 1];
    (v[0], a[0]) = start;
    (v[n], a[n]) = end;
    if n < 2 {
        return Ok((v, a));
    }
    let m = 2 * (n - 1);
    // Row r covers columns r − KL .. r − KL + W (as isize); unknown j ↦ (v_{j/2+1} | a_{j/2+1}).
    let mut rows: Vec<(isize, [f64; W])> = (0..m)
        .map(|r| (r as isize - KL as isize, [0.0; W]))
        .collect();
    let mut rhs = vec![V3::zeros(); m];
    for i in 1..n {
        let (hl, hr) = (t[i] - t[i - 1], t[i + 1] - t[i]);
        let (left, right) = (end_rows(hl), end_rows(hr));
        let scale = 0.5 * (hl + hr);
        // Knots i−1, i, i+1 carry (p, v, a) coefficient triples; left uses (i−1, i), right (i, i+1).
        for (eq, (l, r), sc) in [(0, (1, 0), scale.powi(3)), (1, (3, 2), scale.powi(4))] {
            let row = 2 * (i - 1) + eq;
            let mut coef = [[0.0; 3]; 3]; // [knot offset][p, v, a]
            for k in 0..3 {
                coef[0][k] += left[l][k];
                coef[1][k] += left[l][3 + k] - right[r][k];
                coef[2][k] -= right[r][3 + k];
            }
            let mut b = V3::zeros();
            for (off, c) in coef.iter().enumerate() {
                let knot = i + off - 1;
                b -= p[knot] * (c[0] * sc);
                if knot == 0 || knot == n {
                    b -= v[knot] * (c[1] * sc) + a[knot] * (c[2] * sc);
                } else {
                    let col = 2 * (knot - 1);
                    let (start, data) = &mut rows[row];
                    for (k, &value) in [c[1], c[2]].iter().enumerate() {
                        let j = (col + k) as isize - *start;
                        data[j as usize] += value * sc;
                    }
                }
            }
            rhs[row] = b;
        }
    }
    let x = banded_solve(rows, rhs).ok_or(SplineError::Singular)?;
    for i in 1..n {
        v[i] = x[2 * (i - 1)];
        a[i] = x[2 * (i - 1) + 1];
    }
    Ok((v, a))
}

/// Gaussian elimination with partial pivoting on a banded system whose row r holds columns
/// `start_r .. start_r + W`; `None` if a pivot vanishes.
fn banded_solve(mut rows: Vec<(isize, [f64; W])>, mut rhs: Vec<V3>) -> Option<Vec<V3>> {
    let m = rows.len();
    for k in 0..m {
        let last = (k + KL).min(m - 1);
        for row in rows.iter_mut().take(last + 1).skip(k) {
            rebase(row, k as isize);
        }
        let p = (k..=last)
            .max_by(|&x, &y| rows[x].1[0].abs().total_cmp(&rows[y].1[0].abs()))
            .unwrap_or(k);
        if rows[p].1[0] == 0.0 || !rows[p].1[0].is_finite() {
            return None;
        }
        rows.swap(k, p);
        rhs.swap(k, p);
        let pivot = rows[k].1;
        for r in k + 1..=last {
            let f = rows[r].1[0] / pivot[0];
            if f != 0.0 {
                for (x, p) in rows[r].1.iter_mut().zip(&pivot) {
                    *x -= f * p;
                }
                let pk = rhs[k];
                rhs[r] -= pk * f;
            }
        }
    }
    let mut x = vec![V3::zeros(); m];
    for k in (0..m).rev() {
        let (_, row) = &rows[k];
        let mut acc = rhs[k];
        for j in 1..W {
            if k + j < m {
                acc -= x[k + j] * row[j];
            }
        }
        x[k] = acc / row[0];
    }
    Some(x)
}

/// Shifts a row's window to start at column `to` (the entries left of it are eliminated).
fn rebase(row: &mut (isize, [f64; W]), to: isize) {
    let shift = (to - row.0) as usize;
    if shift == 0 {
        return;
    }
    let mut out = [0.0; W];
    let keep = W.saturating_sub(shift);
    out[..keep].copy_from_slice(&row.1[shift..shift + keep]);
    *row = (to, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn check_c4(s: &QuinticSpline, tol: f64) {
        for i in 1..s.pieces() {
            let (hl, hr) = (s.knots[i] - s.knots[i - 1], s.knots[i + 1] - s.knots[i]);
            let l = s.piece(i - 1).derivatives_t(1.0);
            let r = s.piece(i).derivatives_t(0.0);
            for k in 0..5 {
                let scale = l[k].norm().max(1.0);
                assert_relative_eq!(
                    l[k] / hl.powi(k as i32),
                    r[k] / hr.powi(k as i32),
                    epsilon = tol * scale / hl.min(hr).powi(k as i32)
                );
            }
        }
    }

    #[test]
    fn reproduces_a_quintic_polynomial() {
        // Points of a quintic curve on uneven knots, with its own end derivatives: the spline
        // is the polynomial itself.
        let f = |t: f64| {
            V3::new(
                t.powi(5) - 2.0 * t * t,
                3.0 * t.powi(4) + t,
                0.5 * t.powi(3),
            )
        };
        let df = |t: f64| {
            V3::new(
                5.0 * t.powi(4) - 4.0 * t,
                12.0 * t.powi(3) + 1.0,
                1.5 * t * t,
            )
        };
        let ddf = |t: f64| V3::new(20.0 * t.powi(3) - 4.0, 36.0 * t * t, 3.0 * t);
        let t = [0.0, 0.3, 0.5, 1.1, 1.4, 2.0];
        let p: Vec<V3> = t.iter().map(|&x| f(x)).collect();
        let (v, a) = solve(&t, &p, (df(0.0), ddf(0.0)), (df(2.0), ddf(2.0))).unwrap();
        for i in 0..t.len() {
            assert_relative_eq!(v[i], df(t[i]), epsilon = 1e-9);
            assert_relative_eq!(a[i], ddf(t[i]), epsilon = 1e-8);
        }
    }

    #[test]
    fn open_and_periodic_splines_are_c4() {
        let pts: Vec<V3> = (0..30)
            .map(|k| {
                let a = k as f64 * 0.21;
                V3::new(40.0 * a.cos() + k as f64, 30.0 * (2.0 * a).sin(), 0.0)
            })
            .collect();
        let s =
            QuinticSpline::interpolate(&pts, Parametrisation::ChordLength, EndCondition::NotAKnot)
                .unwrap();
        check_c4(&s, 1e-9);
        for (i, p) in pts.iter().enumerate() {
            assert_relative_eq!(
                s.piece(i.min(28))
                    .position_t(if i == 29 { 1.0 } else { 0.0 }),
                p,
                epsilon = 1e-10
            );
        }
        let ring: Vec<V3> = (0..12)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 12.0;
                V3::new(30.0 * a.cos(), 20.0 * a.sin(), 0.0)
            })
            .collect();
        let s =
            QuinticSpline::interpolate(&ring, Parametrisation::ChordLength, EndCondition::Periodic)
                .unwrap();
        check_c4(&s, 1e-9);
        // Across the seam too.
        let n = s.pieces();
        let (hl, hr) = (s.knots[n] - s.knots[n - 1], s.knots[1] - s.knots[0]);
        let l = s.piece(n - 1).derivatives_t(1.0);
        let r = s.piece(0).derivatives_t(0.0);
        for k in 0..5 {
            assert_relative_eq!(
                l[k] / hl.powi(k as i32),
                r[k] / hr.powi(k as i32),
                epsilon = 1e-9 * 30.0 / hl.min(hr).powi(k as i32)
            );
        }
    }
}
