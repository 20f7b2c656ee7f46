//! Clamped quintic B-splines over one section [a, b].
//!
//! g(u) = Σᵢ cᵢ Nᵢ,₅(u) with the knot vector t = (a,a,a,a,a,a, t₆ … t_{n−1}, b,b,b,b,b,b)
//! (n control points, n + 6 knots, n − 5 spans). Each Nᵢ is supported on [tᵢ, tᵢ₊₆], i.e. on
//! the six spans i … i+5 (span s is [t_{s+5}, t_{s+6}] in the *span* numbering used here), so
//! changing one control point changes g on six spans only (local support). The spline is C⁴
//! at simple interior knots; clamping gives g(a) = c₀, g(b) = c_{n−1} and
//! g'(a) = 5(c₁ − c₀)/(t₆ − a): with c₀ = 0 < c₁ the profile is linear, not flat, at the rest.
//!
//! Basis values and derivatives come from the Cox–de Boor recursion (derivatives by the
//! standard recursion on lower-degree bases, e.g. Piegl & Tiller, A2.3).

/// Polynomial degree of the profile (quintic: C⁴, so up to crackle is continuous).
pub(crate) const DEGREE: usize = 5;
/// Number of basis functions that are non-zero on one span.
pub(crate) const ORDER: usize = DEGREE + 1;

/// A clamped knot vector of degree 5 over [a, b].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct KnotVector {
    t: Vec<f64>,
}

impl KnotVector {
    /// Clamped knot vector with the given interior break points (strictly inside (a, b),
    /// increasing). Spans = interior.len() + 1, control points = spans + 5.
    pub(crate) fn clamped(a: f64, b: f64, interior: &[f64]) -> Self {
        let mut t = Vec::with_capacity(interior.len() + 2 * ORDER);
        t.extend(std::iter::repeat_n(a, ORDER));
        t.extend_from_slice(interior);
        t.extend(std::iter::repeat_n(b, ORDER));
        KnotVector { t }
    }

    /// Uniform break points: `spans` equal spans over [a, b].
    pub(crate) fn uniform(a: f64, b: f64, spans: usize) -> Self {
        let spans = spans.max(1);
        let h = (b - a) / spans as f64;
        let interior: Vec<f64> = (1..spans).map(|k| a + h * k as f64).collect();
        Self::clamped(a, b, &interior)
    }

    /// The same knot vector with every knot moved by −`origin` (for evaluations close to a
    /// knot far from 0, where u − t would lose the distance to rounding).
    pub(crate) fn shifted(&self, origin: f64) -> KnotVector {
        KnotVector {
            t: self.t.iter().map(|t| t - origin).collect(),
        }
    }

    pub(crate) fn a(&self) -> f64 {
        self.t[0]
    }

    pub(crate) fn b(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    pub(crate) fn spans(&self) -> usize {
        self.t.len() - 2 * ORDER + 1
    }

    pub(crate) fn controls(&self) -> usize {
        self.t.len() - ORDER
    }

    /// Knot tᵢ of the full clamped vector.
    pub(crate) fn knot(&self, i: usize) -> f64 {
        self.t[i]
    }

    /// Break points: span s covers [breaks[s], breaks[s+1]].
    pub(crate) fn breaks(&self) -> &[f64] {
        &self.t[DEGREE..self.t.len() - DEGREE]
    }

    /// Span s = [t_{s+5}, t_{s+6}].
    pub(crate) fn span_range(&self, s: usize) -> (f64, f64) {
        (self.t[s + DEGREE], self.t[s + ORDER])
    }

    /// The span holding u (clamped to the range; the last span for u = b).
    pub(crate) fn span_of(&self, u: f64) -> usize {
        let br = self.breaks();
        let k = br.partition_point(|&x| x <= u);
        k.saturating_sub(1).min(self.spans() - 1)
    }

    /// [`KnotVector::span_of`] for u, searched forward from span `from` (≤ that span): O(1)
    /// for points in u order.
    pub(crate) fn span_from(&self, from: usize, u: f64) -> usize {
        let last = self.spans() - 1;
        let mut s = from.min(last);
        while s < last && self.span_range(s).1 <= u {
            s += 1;
        }
        s
    }

    /// Greville abscissa of control point i: ξᵢ = (tᵢ₊₁ + … + tᵢ₊₅)/5, where Nᵢ peaks roughly.
    pub(crate) fn greville(&self, i: usize) -> f64 {
        self.t[i + 1..i + ORDER].iter().sum::<f64>() / DEGREE as f64
    }

    /// Spans on which control point i acts: max(i−5, 0) … min(i, spans−1).
    pub(crate) fn spans_of_control(&self, i: usize) -> std::ops::RangeInclusive<usize> {
        i.saturating_sub(DEGREE)..=i.min(self.spans() - 1)
    }

    /// `ders[k][j]` = k-th derivative at u of the basis N_{s+j}, j = 0 … 5, for span s,
    /// k = 0 … nd−1 (nd ≤ 6).
    pub(crate) fn basis_ders(&self, s: usize, u: f64, nd: usize) -> [[f64; ORDER]; ORDER] {
        let t = &self.t;
        let span = s + DEGREE; // index into t with t[span] ≤ u < t[span+1]
        let mut ndu = [[0.0; ORDER]; ORDER];
        let mut left = [0.0; ORDER];
        let mut right = [0.0; ORDER];
        ndu[0][0] = 1.0;
        for j in 1..=DEGREE {
            left[j] = u - t[span + 1 - j];
            right[j] = t[span + j] - u;
            let mut saved = 0.0;
            for r in 0..j {
                ndu[j][r] = right[r + 1] + left[j - r];
                let temp = ndu[r][j - 1] / ndu[j][r];
                ndu[r][j] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            ndu[j][j] = saved;
        }
        let mut ders = [[0.0; ORDER]; ORDER];
        for j in 0..=DEGREE {
            ders[0][j] = ndu[j][DEGREE];
        }
        if nd == 2 {
            first_derivatives(&ndu, &mut ders[1]);
            return ders;
        }
        let mut a = [[0.0; ORDER]; 2];
        for r in 0..=DEGREE {
            let (mut s1, mut s2) = (0usize, 1usize);
            a[0] = [0.0; ORDER];
            a[0][0] = 1.0;
            for k in 1..nd.min(ORDER) {
                let mut d = 0.0;
                let rk = r as isize - k as isize;
                let pk = DEGREE - k;
                a[s2] = [0.0; ORDER];
                if r >= k {
                    a[s2][0] = a[s1][0] / ndu[pk + 1][rk as usize];
                    d = a[s2][0] * ndu[rk as usize][pk];
                }
                let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
                let j2 = if r as isize - 1 <= pk as isize {
                    k - 1
                } else {
                    DEGREE - r
                };
                for j in j1..=j2 {
                    let idx = (rk + j as isize) as usize;
                    a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][idx];
                    d += a[s2][j] * ndu[idx][pk];
                }
                if r <= pk {
                    a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                    d += a[s2][k] * ndu[r][pk];
                }
                ders[k][r] = d;
                std::mem::swap(&mut s1, &mut s2);
            }
        }
        let mut factor = DEGREE as f64;
        for (k, row) in ders.iter_mut().enumerate().take(nd.min(ORDER)).skip(1) {
            for v in row.iter_mut() {
                *v *= factor;
            }
            factor *= (DEGREE - k) as f64;
        }
        ders
    }

    /// `basis_ders(s, u, 1)[0]`, the values N_{s+j}(u), j = 0 … 5, bit for bit (the same
    /// triangle, kept one degree at a time), without the derivative tables.
    pub(crate) fn basis_values(&self, s: usize, u: f64) -> [f64; ORDER] {
        let t = &self.t;
        let span = s + DEGREE;
        let mut n = [0.0; ORDER];
        let mut left = [0.0; ORDER];
        let mut right = [0.0; ORDER];
        n[0] = 1.0;
        for j in 1..=DEGREE {
            left[j] = u - t[span + 1 - j];
            right[j] = t[span + j] - u;
            let mut saved = 0.0;
            for r in 0..j {
                let temp = n[r] / (right[r + 1] + left[j - r]);
                n[r] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            n[j] = saved;
        }
        n
    }

    /// g and its first nd−1 derivatives at u for control points c.
    pub(crate) fn eval(&self, c: &[f64], u: f64, nd: usize) -> [f64; ORDER] {
        self.eval_in(self.span_of(u), c, u, nd)
    }

    /// [`KnotVector::eval`] on span s (the one [`KnotVector::span_of`] gives for u).
    pub(crate) fn eval_in(&self, s: usize, c: &[f64], u: f64, nd: usize) -> [f64; ORDER] {
        if nd == 1 {
            let n = self.basis_values(s, u);
            let mut out = [0.0; ORDER];
            out[0] = n.iter().zip(&c[s..s + ORDER]).map(|(n, c)| n * c).sum();
            return out;
        }
        let ders = self.basis_ders(s, u, nd);
        let mut out = [0.0; ORDER];
        for (k, row) in ders.iter().enumerate().take(nd) {
            out[k] = row.iter().zip(&c[s..s + ORDER]).map(|(n, c)| n * c).sum();
        }
        out
    }
}

/// Row k = 1 of [`KnotVector::basis_ders`] from its triangle `ndu`, bit for bit: the
/// general recurrence at k = 1 reduces to Nⱼ' = p·(N_{j−1,p−1}/Δⱼ₋₁ − N_{j,p−1}/Δⱼ) (the
/// velocity/acceleration stages' samples need g and g' only).
fn first_derivatives(ndu: &[[f64; ORDER]; ORDER], out: &mut [f64; ORDER]) {
    for (r, o) in out.iter_mut().enumerate() {
        let mut d = 0.0;
        if r >= 1 {
            d = (1.0 / ndu[DEGREE][r - 1]) * ndu[r - 1][DEGREE - 1];
        }
        if r < DEGREE {
            d += (-1.0 / ndu[DEGREE][r]) * ndu[r][DEGREE - 1];
        }
        *o = d * DEGREE as f64;
    }
}

/// Relative tolerance for matching break points of nested knot vectors.
const SAME_KNOT_REL: f64 = 1e-12;

impl KnotVector {
    /// Every `step`-th break point of this vector (always keeping both ends): the coarser
    /// vector whose breaks are a subset of these, so [`KnotVector::refine`] is exact.
    #[cfg(test)]
    pub(crate) fn coarsened(&self, step: usize) -> KnotVector {
        let br = self.breaks();
        let last = br.len() - 1;
        let interior: Vec<f64> = (1..last)
            .filter(|k| k % step.max(1) == 0)
            .map(|k| br[k])
            .collect();
        KnotVector::clamped(br[0], br[last], &interior)
    }

    /// Control points on `fine` of the same spline g (knot insertion, Piegl & Tiller A5.4):
    /// exact when `fine`'s breaks contain this vector's breaks. Returns None otherwise.
    pub(crate) fn refine(&self, c: &[f64], fine: &KnotVector) -> Option<Vec<f64>> {
        let tol = SAME_KNOT_REL * (self.b() - self.a()).abs().max(1.0);
        // inserted knots X = fine \ self (as multisets of interior breaks)
        let mut x = Vec::new();
        let (old, new) = (self.breaks(), fine.breaks());
        let mut k = 0;
        for &u in &new[1..new.len() - 1] {
            while k < old.len() && old[k] < u - tol {
                k += 1;
            }
            if k < old.len() && (old[k] - u).abs() <= tol {
                k += 1;
            } else {
                x.push(u);
            }
        }
        if x.len() + self.t.len() != fine.t.len() {
            return None;
        }
        if x.is_empty() {
            return Some(c.to_vec());
        }
        let p = DEGREE;
        let u = &self.t;
        let n = c.len() - 1;
        let m = n + p + 1;
        let r = x.len() - 1;
        let find = |v: f64| -> usize { self.span_of(v) + DEGREE };
        let a = find(x[0]);
        let b = find(x[r]) + 1;
        let mut q = vec![0.0; c.len() + x.len()];
        let mut ub = vec![0.0; u.len() + x.len()];
        q[..=(a - p)].copy_from_slice(&c[..=(a - p)]);
        for j in (b - 1)..=n {
            q[j + r + 1] = c[j];
        }
        ub[..=a].copy_from_slice(&u[..=a]);
        for j in (b + p)..=m {
            ub[j + r + 1] = u[j];
        }
        let mut i = b + p - 1;
        let mut k = b + p + r;
        for j in (0..=r).rev() {
            while x[j] <= u[i] && i > a {
                q[k - p - 1] = c[i - p - 1];
                ub[k] = u[i];
                k -= 1;
                i -= 1;
            }
            q[k - p - 1] = q[k - p];
            for l in 1..=p {
                let ind = k - p + l;
                let mut alfa = ub[k + l] - x[j];
                if alfa.abs() == 0.0 {
                    q[ind - 1] = q[ind];
                } else {
                    alfa /= ub[k + l] - u[i + l - p];
                    q[ind - 1] = alfa * q[ind - 1] + (1.0 - alfa) * q[ind];
                }
            }
            ub[k] = x[j];
            k -= 1;
        }
        Some(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A quintic B-spline reproduces polynomials exactly: with control points from the blossom
    /// of f(u) = u³ − 2u (blossom of uᵏ in degree 5 = elementary symmetric e_k / C(5,k)),
    /// g and its derivatives equal f and its derivatives.
    #[test]
    fn reproduces_cubic_with_derivatives() {
        let kv = KnotVector::clamped(0.0, 3.0, &[0.4, 1.0, 1.7, 2.2, 2.9]);
        let c: Vec<f64> = (0..kv.controls())
            .map(|i| {
                let x = &kv.t[i + 1..i + 6];
                let e1: f64 = x.iter().sum();
                let mut e3 = 0.0;
                for a in 0..5 {
                    for b in a + 1..5 {
                        for d in b + 1..5 {
                            e3 += x[a] * x[b] * x[d];
                        }
                    }
                }
                e3 / 10.0 - 2.0 * e1 / 5.0
            })
            .collect();
        for &u in &[0.0, 0.1, 0.4, 0.99, 1.5, 2.2, 2.95, 3.0] {
            let g = kv.eval(&c, u, 5);
            assert_relative_eq!(g[0], u * u * u - 2.0 * u, epsilon = 1e-12);
            assert_relative_eq!(g[1], 3.0 * u * u - 2.0, epsilon = 1e-11);
            assert_relative_eq!(g[2], 6.0 * u, epsilon = 1e-10);
            assert_relative_eq!(g[3], 6.0, epsilon = 1e-9);
            assert_relative_eq!(g[4], 0.0, epsilon = 1e-8);
        }
    }

    /// The values alone are the derivative table's first row bit for bit, `eval` with one row is
    /// the full evaluation's value, and the two-row table is the first two rows of the general
    /// one, on every span of a non-uniform vector (ends included).
    #[test]
    fn basis_values_are_the_first_row_of_the_derivatives() {
        let kv = KnotVector::clamped(-1.0, 3.0, &[-0.7, 0.1, 0.15, 1.2, 2.9]);
        let c: Vec<f64> = (0..kv.controls()).map(|i| (1.3 * i as f64).cos()).collect();
        for s in 0..kv.spans() {
            let (u0, u1) = kv.span_range(s);
            for k in 0..=16 {
                let u = u0 + (u1 - u0) * k as f64 / 16.0;
                assert_eq!(
                    kv.basis_values(s, u),
                    kv.basis_ders(s, u, 1)[0],
                    "span {s}, u {u}"
                );
                assert_eq!(kv.eval_in(s, &c, u, 1)[0], kv.eval_in(s, &c, u, 3)[0]);
                // two rows take the short path; three the general recurrence for row 1
                let (two, three) = (kv.basis_ders(s, u, 2), kv.basis_ders(s, u, 3));
                assert_eq!(two[..2], three[..2], "span {s}, u {u}");
                assert!(two[1].iter().any(|&d| d != 0.0));
            }
        }
    }

    /// Knot insertion keeps the function: refine a random-ish spline and compare values.
    #[test]
    fn refinement_is_exact() {
        let fine = KnotVector::clamped(0.0, 2.0, &[0.2, 0.3, 0.5, 0.9, 1.1, 1.4, 1.8]);
        let coarse = fine.coarsened(2);
        assert_eq!(coarse.spans(), 4);
        let c: Vec<f64> = (0..coarse.controls())
            .map(|i| ((i * 7 % 5) as f64).sin() + 2.0)
            .collect();
        let cf = coarse.refine(&c, &fine).expect("nested");
        assert_eq!(cf.len(), fine.controls());
        for k in 0..=40 {
            let u = 2.0 * k as f64 / 40.0;
            let g0 = coarse.eval(&c, u, 5);
            let g1 = fine.eval(&cf, u, 5);
            for d in 0..5 {
                assert!(
                    (g0[d] - g1[d]).abs() <= 1e-9 * (1.0 + g0[d].abs()),
                    "u {u} d {d}: {} vs {}",
                    g0[d],
                    g1[d]
                );
            }
        }
    }

    #[test]
    fn partition_of_unity_and_clamped_ends() {
        let kv = KnotVector::uniform(1.0, 2.0, 7);
        assert_eq!(kv.spans(), 7);
        assert_eq!(kv.controls(), 12);
        let ones = vec![1.0; kv.controls()];
        for k in 0..=20 {
            let u = 1.0 + k as f64 / 20.0;
            assert_relative_eq!(kv.eval(&ones, u, 1)[0], 1.0, epsilon = 1e-13);
        }
        let mut c = vec![0.0; kv.controls()];
        c[1] = 1.0;
        let g = kv.eval(&c, 1.0, 2);
        assert_relative_eq!(g[0], 0.0);
        assert_relative_eq!(g[1], 5.0 / (1.0 / 7.0), epsilon = 1e-10);
    }
}
