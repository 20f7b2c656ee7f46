//! Interpolating C2 cubic spline through points in 3-D, handed to the toolpath as Bézier pieces.
//!
//! Knots t₀ < t₁ < … < tₙ come from the points pᵢ by the parametrisation
//! (hᵢ = tᵢ₊₁ − tᵢ): chord length hᵢ = |pᵢ₊₁ − pᵢ|, centripetal hᵢ = |pᵢ₊₁ − pᵢ|^½, uniform hᵢ = 1.
//!
//! On [tᵢ, tᵢ₊₁], with a = tᵢ₊₁ − t, b = t − tᵢ and the moments Mᵢ = S''(tᵢ):
//!   S(t) = Mᵢa³/(6hᵢ) + Mᵢ₊₁b³/(6hᵢ) + (pᵢ/hᵢ − Mᵢhᵢ/6)a + (pᵢ₊₁/hᵢ − Mᵢ₊₁hᵢ/6)b.
//! S interpolates and S'' is continuous by construction; continuity of S' at every interior knot
//! gives the tridiagonal system (one vector equation per knot, the three axes at once)
//!   hᵢ₋₁Mᵢ₋₁ + 2(hᵢ₋₁ + hᵢ)Mᵢ + hᵢMᵢ₊₁ = 6[(pᵢ₊₁ − pᵢ)/hᵢ − (pᵢ − pᵢ₋₁)/hᵢ₋₁].
//! End conditions close it:
//! - natural: M₀ = Mₙ = 0;
//! - not-a-knot: S''' continuous at t₁ and tₙ₋₁, i.e. M₀ = M₁ + h₀(M₁ − M₂)/h₁ (and mirrored),
//!   eliminated into the first and last rows, which keeps the system tridiagonal and diagonally
//!   dominant; with 3 points this is the interpolating parabola, with 2 the line;
//! - clamped: given S'(t₀) = d₀ and S'(tₙ) = dₙ, i.e. 2h₀M₀ + h₀M₁ = 6[(p₁ − p₀)/h₀ − d₀] and
//!   hₙ₋₁Mₙ₋₁ + 2hₙ₋₁Mₙ = 6[dₙ − (pₙ − pₙ₋₁)/hₙ₋₁] (all n + 1 moments unknown);
//! - periodic (closed curves): pₙ = p₀, Mₙ = M₀, S' continuous at t₀ too: a cyclic tridiagonal
//!   system, solved by Sherman–Morrison on top of the Thomas algorithm.
//!
//! Every piece is exactly the cubic Bézier b₀ = pᵢ, b₁ = pᵢ + hᵢS'(tᵢ⁺)/3,
//! b₂ = pᵢ₊₁ − hᵢS'(tᵢ₊₁⁻)/3, b₃ = pᵢ₊₁ (`@degree 3`; the default is the C4 quintic of
//! `path::quintic`). The builder ([`ToolpathBuilder`](crate::path::ToolpathBuilder)) gives each piece a parameter
//! length proportional to its knot interval at smooth joints (so |dP/du| is continuous and the
//! pieces, C2 in t, stay C2 in u) and then scales each smooth run as a whole so that its
//! parameter length equals its arc length: u is the knot parameter t of the run, rescaled, and
//! u ≈ arc length only to the extent that |S'| ≈ const.
//!
//! Preconditions: consecutive points distinct (zero knot intervals are rejected), finite
//! coordinates. The systems are strictly diagonally dominant, so no pivoting is needed.

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// How knots are spaced from the points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Parametrisation {
    /// hᵢ = |pᵢ₊₁ − pᵢ|: t is about arc length.
    #[default]
    ChordLength,
    /// hᵢ = |pᵢ₊₁ − pᵢ|^½: avoids cusps and loops on unevenly spaced points.
    Centripetal,
    /// hᵢ = 1.
    Uniform,
}

/// How the spline ends.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum EndCondition {
    /// S'' = 0 at both ends.
    Natural,
    /// S''' continuous at the second and the second-to-last knot.
    #[default]
    NotAKnot,
    /// Closed curve, C2 across the seam pₙ = p₀.
    Periodic,
    /// Given first derivatives S'(t₀) = start, S'(tₙ) = end (with respect to the knot
    /// parameter t; see [`unit_speed_tangent`]).
    Clamped {
        /// S'(t₀).
        start: V3,
        /// S'(tₙ).
        end: V3,
    },
}

/// The derivative S' with direction `direction` and the magnitude the end chord has in the
/// knot parameter: |pᵢ₊₁ − pᵢ|/hᵢ (1 for chord-length knots). Zero for a zero direction.
pub fn unit_speed_tangent(direction: V3, chord: f64, parametrisation: Parametrisation) -> V3 {
    let h = knots(&[V3::zeros(), V3::new(chord, 0.0, 0.0)], parametrisation)[1];
    direction.try_normalize(0.0).unwrap_or_default() * (chord / h)
}

/// Why points cannot be interpolated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplineError {
    /// Fewer points than the end condition needs.
    #[error("a spline needs at least {need} points, got {got}")]
    TooFewPoints {
        /// The minimum for the end condition.
        need: usize,
        /// Points given.
        got: usize,
    },
    /// Two consecutive points coincide (a zero knot interval).
    #[error("points {index} and {next} coincide (zero knot interval)")]
    CoincidentPoints {
        /// Index of the first of the two points (from 0).
        index: usize,
        /// Index of the point equal to it.
        next: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {index} is not finite")]
    NotFinite {
        /// Index of the point (from 0).
        index: usize,
    },
    /// The quintic spline's linear system has no unique solution for these points.
    #[error("the quintic spline's system is singular for these points")]
    Singular,
}

/// A solved spline: knots, interpolated points and moments (S'' at the knots), n + 1 of each
/// for n pieces (for a periodic spline the last point and moment repeat the first).
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    /// Knot values t₀ … tₙ.
    pub knots: Vec<f64>,
    /// Interpolated points S(tᵢ) (stage units).
    pub points: Vec<V3>,
    /// Moments S''(tᵢ).
    pub moments: Vec<V3>,
}

/// Knot values t₀ = 0, tᵢ₊₁ = tᵢ + hᵢ for consecutive points.
pub fn knots(points: &[V3], parametrisation: Parametrisation) -> Vec<f64> {
    let mut t = Vec::with_capacity(points.len());
    let mut acc = 0.0;
    t.push(acc);
    for w in points.windows(2) {
        let chord = (w[1] - w[0]).norm();
        acc += match parametrisation {
            Parametrisation::ChordLength => chord,
            Parametrisation::Centripetal => chord.sqrt(),
            Parametrisation::Uniform => 1.0,
        };
        t.push(acc);
    }
    t
}

impl CubicSpline {
    /// The interpolating spline through `points`. For [`EndCondition::Periodic`] the points are
    /// one period (the seam piece back to `points[0]` is added; do not repeat the first point).
    pub fn interpolate(
        points: &[V3],
        parametrisation: Parametrisation,
        ends: EndCondition,
    ) -> Result<Self, SplineError> {
        if let Some(index) = points.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(SplineError::NotFinite { index });
        }
        let periodic = ends == EndCondition::Periodic;
        let need = if periodic { 3 } else { 2 };
        if points.len() < need {
            return Err(SplineError::TooFewPoints {
                need,
                got: points.len(),
            });
        }
        let mut pts = points.to_vec();
        if periodic {
            pts.push(points[0]);
        }
        if let Some(i) = pts.windows(2).position(|w| w[0] == w[1]) {
            let next = if i + 1 == points.len() { 0 } else { i + 1 };
            return Err(SplineError::CoincidentPoints { index: i, next });
        }
        let knots = knots(&pts, parametrisation);
        let moments = match ends {
            EndCondition::Natural => natural_moments(&pts, &knots),
            EndCondition::NotAKnot => not_a_knot_moments(&pts, &knots),
            EndCondition::Periodic => periodic_moments(&pts, &knots),
            EndCondition::Clamped { start, end } => clamped_moments(&pts, &knots, start, end),
        };
        Ok(CubicSpline {
            knots,
            points: pts,
            moments,
        })
    }

    /// Number of cubic pieces n.
    pub fn pieces(&self) -> usize {
        self.points.len() - 1
    }

    /// `[S, S', S'', S''']` (derivatives with respect to the knot parameter t) on piece `i` at
    /// t (t may lie outside the piece: the piece's polynomial is extended).
    pub fn evaluate(&self, i: usize, t: f64) -> [V3; 4] {
        let h = self.knots[i + 1] - self.knots[i];
        let (a, b) = (self.knots[i + 1] - t, t - self.knots[i]);
        let (m0, m1) = (self.moments[i], self.moments[i + 1]);
        let (p0, p1) = (self.points[i], self.points[i + 1]);
        let c0 = p0 / h - m0 * (h / 6.0);
        let c1 = p1 / h - m1 * (h / 6.0);
        [
            m0 * (a * a * a / (6.0 * h)) + m1 * (b * b * b / (6.0 * h)) + c0 * a + c1 * b,
            -m0 * (a * a / (2.0 * h)) + m1 * (b * b / (2.0 * h)) - c0 + c1,
            m0 * (a / h) + m1 * (b / h),
            (m1 - m0) / h,
        ]
    }

    /// Piece `i` as Bézier control points over τ = (t − tᵢ)/hᵢ ∈ [0, 1].
    pub fn bezier(&self, i: usize) -> [V3; 4] {
        let h = self.knots[i + 1] - self.knots[i];
        let d0 = self.evaluate(i, self.knots[i])[1];
        let d1 = self.evaluate(i, self.knots[i + 1])[1];
        let (p0, p1) = (self.points[i], self.points[i + 1]);
        [p0, p0 + d0 * (h / 3.0), p1 - d1 * (h / 3.0), p1]
    }
}

/// Right-hand side 6[(pᵢ₊₁ − pᵢ)/hᵢ − (pᵢ − pᵢ₋₁)/hᵢ₋₁] for interior knot i.
fn rhs(p: &[V3], h: &[f64], i: usize) -> V3 {
    ((p[i + 1] - p[i]) / h[i] - (p[i] - p[i - 1]) / h[i - 1]) * 6.0
}

fn intervals(t: &[f64]) -> Vec<f64> {
    t.windows(2).map(|w| w[1] - w[0]).collect()
}

fn natural_moments(p: &[V3], t: &[f64]) -> Vec<V3> {
    let n = p.len() - 1;
    let h = intervals(t);
    let mut m = vec![V3::zeros(); n + 1];
    if n < 2 {
        return m;
    }
    let sub: Vec<f64> = (1..n).map(|i| h[i - 1]).collect();
    let diag: Vec<f64> = (1..n).map(|i| 2.0 * (h[i - 1] + h[i])).collect();
    let sup: Vec<f64> = (1..n).map(|i| h[i]).collect();
    let r: Vec<V3> = (1..n).map(|i| rhs(p, &h, i)).collect();
    let inner = solve_tridiagonal(&sub, &diag, &sup, &r);
    m[1..n].copy_from_slice(&inner);
    m
}

fn not_a_knot_moments(p: &[V3], t: &[f64]) -> Vec<V3> {
    let n = p.len() - 1;
    let h = intervals(t);
    match n {
        1 => return vec![V3::zeros(); 2],
        // One cubic through three points is underdetermined; not-a-knot's usual reading
        // (MATLAB, de Boor) is the parabola: constant S'' = 2·(second divided difference).
        2 => return vec![rhs(p, &h, 1) / (3.0 * (h[0] + h[1])); 3],
        _ => {}
    }
    let mut sub: Vec<f64> = (1..n).map(|i| h[i - 1]).collect();
    let mut diag: Vec<f64> = (1..n).map(|i| 2.0 * (h[i - 1] + h[i])).collect();
    let mut sup: Vec<f64> = (1..n).map(|i| h[i]).collect();
    let r: Vec<V3> = (1..n).map(|i| rhs(p, &h, i)).collect();
    // M₀ = M₁(1 + h₀/h₁) − (h₀/h₁)M₂ substituted into row 1.
    let (a, b) = (h[0], h[1]);
    diag[0] = (a + b) * (a + 2.0 * b) / b;
    sup[0] = (b * b - a * a) / b;
    // Mₙ = Mₙ₋₁(1 + hₙ₋₁/hₙ₋₂) − (hₙ₋₁/hₙ₋₂)Mₙ₋₂ substituted into row n − 1.
    let (a, b) = (h[n - 2], h[n - 1]);
    let last = n - 2;
    diag[last] = (a + b) * (2.0 * a + b) / a;
    sub[last] = (a * a - b * b) / a;
    // With n = 3 the two eliminations touch different rows (0 and 1): no special case.
    let inner = solve_tridiagonal(&sub, &diag, &sup, &r);
    let mut m = vec![V3::zeros(); n + 1];
    m[1..n].copy_from_slice(&inner);
    m[0] = m[1] + (m[1] - m[2]) * (h[0] / h[1]);
    m[n] = m[n - 1] + (m[n - 1] - m[n - 2]) * (h[n - 1] / h[n - 2]);
    m
}

fn clamped_moments(p: &[V3], t: &[f64], d0: V3, dn: V3) -> Vec<V3> {
    // All n + 1 moments unknown; the end rows come from S'(t₀) = d₀, S'(tₙ) = dₙ:
    //   2h₀M₀ + h₀M₁ = 6[(p₁ − p₀)/h₀ − d₀],  hₙ₋₁Mₙ₋₁ + 2hₙ₋₁Mₙ = 6[dₙ − (pₙ − pₙ₋₁)/hₙ₋₁].
    let n = p.len() - 1;
    let h = intervals(t);
    let mut sub = vec![0.0; n + 1];
    let mut diag = vec![0.0; n + 1];
    let mut sup = vec![0.0; n + 1];
    let mut r = vec![V3::zeros(); n + 1];
    (diag[0], sup[0]) = (2.0 * h[0], h[0]);
    r[0] = ((p[1] - p[0]) / h[0] - d0) * 6.0;
    for i in 1..n {
        (sub[i], diag[i], sup[i]) = (h[i - 1], 2.0 * (h[i - 1] + h[i]), h[i]);
        r[i] = rhs(p, &h, i);
    }
    (sub[n], diag[n]) = (h[n - 1], 2.0 * h[n - 1]);
    r[n] = (dn - (p[n] - p[n - 1]) / h[n - 1]) * 6.0;
    solve_tridiagonal(&sub, &diag, &sup, &r)
}

fn periodic_moments(p: &[V3], t: &[f64]) -> Vec<V3> {
    // p has n + 1 entries with p[n] = p[0]; unknowns M₀ … Mₙ₋₁, indices mod n.
    let n = p.len() - 1;
    let h = intervals(t);
    let prev = |i: usize| (i + n - 1) % n;
    let diag: Vec<f64> = (0..n).map(|i| 2.0 * (h[prev(i)] + h[i])).collect();
    let sub: Vec<f64> = (0..n).map(|i| h[prev(i)]).collect();
    let sup: Vec<f64> = h.clone();
    let r: Vec<V3> = (0..n)
        .map(|i| {
            let before = p[if i == 0 { n - 1 } else { i - 1 }];
            ((p[i + 1] - p[i]) / h[i] - (p[i] - before) / h[prev(i)]) * 6.0
        })
        .collect();
    let mut m = solve_cyclic_tridiagonal(&sub, &diag, &sup, &r);
    m.push(m[0]);
    m
}

/// Solves the tridiagonal system `sub[i]·x[i−1] + diag[i]·x[i] + sup[i]·x[i+1] = r[i]`
/// (`sub[0]` and `sup[last]` unused) by the Thomas algorithm. Precondition: diagonally dominant.
pub fn solve_tridiagonal(sub: &[f64], diag: &[f64], sup: &[f64], r: &[V3]) -> Vec<V3> {
    let n = diag.len();
    let mut c = vec![0.0; n];
    let mut d = vec![V3::zeros(); n];
    if n == 0 {
        return d;
    }
    c[0] = sup[0] / diag[0];
    d[0] = r[0] / diag[0];
    for i in 1..n {
        let denom = diag[i] - sub[i] * c[i - 1];
        c[i] = sup[i] / denom;
        d[i] = (r[i] - d[i - 1] * sub[i]) / denom;
    }
    for i in (0..n - 1).rev() {
        d[i] = d[i] - d[i + 1] * c[i];
    }
    d
}

/// Solves the cyclic tridiagonal system where row 0 also has `sub[0]` at column n−1 and row n−1
/// has `sup[n−1]` at column 0 (Sherman–Morrison on a tridiagonal correction). Needs n ≥ 3.
pub fn solve_cyclic_tridiagonal(sub: &[f64], diag: &[f64], sup: &[f64], r: &[V3]) -> Vec<V3> {
    let n = diag.len();
    let (alpha, beta) = (sup[n - 1], sub[0]); // A[n−1][0], A[0][n−1]
    let gamma = -diag[0];
    let mut bb = diag.to_vec();
    bb[0] -= gamma;
    bb[n - 1] -= alpha * beta / gamma;
    let x = solve_tridiagonal(sub, &bb, sup, r);
    let mut u = vec![V3::zeros(); n];
    u[0] = V3::repeat(gamma);
    u[n - 1] = V3::repeat(alpha);
    let z = solve_tridiagonal(sub, &bb, sup, &u);
    // Componentwise: each axis is its own scalar system with the same matrix.
    let mut out = x.clone();
    for axis in 0..3 {
        let fact = (x[0][axis] + beta * x[n - 1][axis] / gamma)
            / (1.0 + z[0][axis] + beta * z[n - 1][axis] / gamma);
        for i in 0..n {
            out[i][axis] = x[i][axis] - fact * z[i][axis];
        }
    }
    out
}
