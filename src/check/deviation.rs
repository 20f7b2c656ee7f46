//! Distance of a sample from the programmed path: the nearest point on the toolpath's pieces.
//!
//! Fast path: samples move along the path, so the nearest point of the previous sample (piece
//! and parameter) is refined by safeguarded Newton for the new one, moving on to the next or
//! previous piece at a piece end; a point found within `ACCEPT_REL` of the path's extent is
//! the answer (the distance cannot be smaller than 0, so a near-zero local minimum is global
//! up to that tolerance).
//! Exact search otherwise, over every piece whose bounding box is nearer than the best point
//! found so far (the fast path's local minimum to start with: a sample a few ulps off an
//! arc fails the fast path's tolerance, and a search of every piece of a 3,000-piece program
//! for every such sample took 90 s): on C(s), s ∈ [0, len], the squared distance is
//! extremal where f(s) = (C(s) − p)·C'(s) = 0, a polynomial of degree 5; its real roots in
//! [0, len] are isolated between the roots of f' (recursively down to degree 1) and found by
//! bisection, so no local minimum is missed however the piece bends (near-cusps included).
//! Pieces that are not cubics (exact arcs, quintic and blend polynomials) bend by at most a
//! quarter turn per [`Curve::derivative_zeros`] grid cell scale: f is sampled on a grid of
//! `SEARCH_GRID_PER_PIECE` points (more on long arcs), each sign change from − to + (a
//! minimum of the distance) refined by bisection.

use crate::path::{Cubic, Curve, Toolpath};
use nalgebra::Vector3;

/// Distances below this fraction of the path's extent are accepted from the fast path.
const ACCEPT_REL: f64 = 1e-12;
/// Newton/bisection steps per root (bisection alone reaches rounding in ~60).
const MAX_STEPS: usize = 80;
/// Grid points per non-cubic piece (per quarter turn for arcs) in the exact search.
const SEARCH_GRID_PER_PIECE: usize = 64;
/// The pieces' bounding boxes are widened by this fraction of the path's extent (rounding of
/// the cubics' extrema and of the coefficient sums, see [`search_box`]).
const BOX_PAD_REL: f64 = 1e-9;

/// Nearest-point distance to a toolpath; remembers the last nearest point (piece and
/// parameter) to start the next search from.
pub struct PathDistance<'a> {
    toolpath: &'a Toolpath,
    piece: usize,
    s: f64,
    accept: f64,
    /// Each piece's bounding box, widened by [`BOX_PAD_REL`].
    boxes: Vec<(Vector3<f64>, Vector3<f64>)>,
}

impl<'a> PathDistance<'a> {
    /// A distance query on `toolpath`, starting at its first piece.
    pub fn new(toolpath: &'a Toolpath) -> Self {
        let boxes: Vec<(Vector3<f64>, Vector3<f64>)> = toolpath
            .segments
            .iter()
            .map(|seg| search_box(&seg.curve))
            .collect();
        let (lo, hi) = boxes
            .iter()
            .fold((toolpath.origin, toolpath.origin), |(lo, hi), (a, b)| {
                (lo.inf(a), hi.sup(b))
            });
        let extent = (hi - lo).norm().max(1.0);
        let pad = Vector3::repeat(BOX_PAD_REL * extent);
        let boxes = boxes.into_iter().map(|(a, b)| (a - pad, b + pad)).collect();
        PathDistance {
            toolpath,
            piece: 0,
            s: 0.0,
            accept: ACCEPT_REL * extent,
            boxes,
        }
    }

    /// Distance from p to the nearest point of the path (the origin for an empty path).
    pub fn distance(&mut self, p: Vector3<f64>) -> f64 {
        let segs = &self.toolpath.segments;
        if segs.is_empty() {
            return (p - self.toolpath.origin).norm();
        }
        let (found, d) = self.follow(p);
        if d <= self.accept {
            return d;
        }
        // A non-finite point (a diverging simulation) bounds nothing and must not leave the
        // follower at a NaN parameter: the search below then resets it, as for any miss.
        let mut best = if d.is_finite() {
            (d, found.0, found.1)
        } else {
            (f64::INFINITY, 0, 0.0)
        };
        for (i, seg) in segs.iter().enumerate() {
            if box_distance(&self.boxes[i], p) >= best.0
                || arc_distance_bound(&seg.curve, p) >= best.0
            {
                continue;
            }
            let (d, s) = exact_on_piece(&seg.curve, p);
            if d < best.0 {
                best = (d, i, s);
            }
        }
        (self.piece, self.s) = (best.1, best.2);
        best.0
    }

    /// The toolpath distances are measured to.
    pub fn toolpath(&self) -> &'a Toolpath {
        self.toolpath
    }

    /// The piece index and its parameter of the nearest point found by the last
    /// [`Self::distance`] (`None` on an empty path).
    pub fn nearest(&self) -> Option<(usize, f64)> {
        (!self.toolpath.segments.is_empty()).then_some((self.piece, self.s))
    }

    /// Newton from the previous nearest point; a minimum clamped at a piece end moves on to
    /// the neighbouring piece. Returns the point reached (piece, parameter) and its distance;
    /// the caller accepts it when within `accept` (an interior minimum or one at the path's
    /// ends), else it bounds the exact search.
    fn follow(&mut self, p: Vector3<f64>) -> ((usize, f64), f64) {
        let segs = &self.toolpath.segments;
        const MAX_HOPS: usize = 4;
        for _ in 0..MAX_HOPS {
            let c = &segs[self.piece].curve;
            let s = newton(c, p, self.s);
            self.s = s;
            if s >= c.len && self.piece + 1 < segs.len() {
                self.piece += 1;
                self.s = 0.0;
                continue;
            }
            if s <= 0.0 && self.piece > 0 {
                // Back onto the previous piece, unless that is where the last hop came from.
                let prev = &segs[self.piece - 1].curve;
                let back = newton(prev, p, prev.len);
                if back < prev.len {
                    self.piece -= 1;
                    self.s = back;
                    continue;
                }
            }
            return ((self.piece, s), (c.position(s) - p).norm());
        }
        let c = &segs[self.piece].curve;
        ((self.piece, self.s), (c.position(self.s) - p).norm())
    }
}

/// A box that holds the whole piece: exact for cubics (their extrema in closed form) and
/// arcs (one extremum per quarter turn); for higher-degree polynomials a₀ + Σ aₖtᵏ, t ∈ [0, 1],
/// the coefficient sums a₀ + Σ min(aₖ, 0) … a₀ + Σ max(aₖ, 0), since `Curve::bounds` finds
/// their extrema on a grid and can miss a close pair inside one cell.
fn search_box(curve: &Curve) -> (Vector3<f64>, Vector3<f64>) {
    match &curve.shape {
        crate::path::Shape::Poly(p) if curve.as_cubic().is_none() => {
            let zero = Vector3::zeros();
            let higher = &p.a[1..=p.degree];
            let lo = higher.iter().fold(p.a[0], |acc, a| acc + a.inf(&zero));
            let hi = higher.iter().fold(p.a[0], |acc, a| acc + a.sup(&zero));
            (lo, hi)
        }
        _ => curve.bounds(),
    }
}

/// Distance from p to an axis-aligned box (0 inside).
fn box_distance((lo, hi): &(Vector3<f64>, Vector3<f64>), p: Vector3<f64>) -> f64 {
    (lo - p).sup(&(p - hi)).sup(&Vector3::zeros()).norm()
}

/// A lower bound of the distance from p to an exact arc (0 for other pieces): its point at
/// angle φ has radius r(φ) and normal coordinate n(φ), so the distance is at least the gaps
/// from p's in-plane radius to [r_min, r_max] and from its normal coordinate to [n_min, n_max]
/// (a pass milled again over an arc is skipped without its grid search). Shrunk by
/// [`BOX_PAD_REL`] relatively, for rounding.
fn arc_distance_bound(curve: &Curve, p: Vector3<f64>) -> f64 {
    let crate::path::Shape::Arc(a) = &curve.shape else {
        return 0.0;
    };
    let q = p - a.center;
    let [ea, eb, en] = a.axes;
    let radius = q.dot(&ea).hypot(q.dot(&eb));
    let gap = |x: f64, (lo, hi): (f64, f64)| (lo - x).max(x - hi).max(0.0);
    let r_end = a.r0 + a.rho * a.sweep;
    let n_end = a.nu * a.sweep;
    let radial = gap(radius, (a.r0.min(r_end), a.r0.max(r_end)));
    let normal = gap(q.dot(&en), (n_end.min(0.0), n_end.max(0.0)));
    radial.hypot(normal) * (1.0 - BOX_PAD_REL)
}

/// Local minimum of |C(s) − p| near s₀: Newton on f = (C − p)·C' (f' = |C'|² + (C − p)·C''),
/// clamped to the piece; stops where f' ≤ 0 (not near a minimum).
fn newton(c: &Curve, p: Vector3<f64>, mut s: f64) -> f64 {
    for _ in 0..MAX_STEPS {
        let d = c.derivatives(s);
        let r = d[0] - p;
        let (f, fp) = (r.dot(&d[1]), d[1].norm_squared() + r.dot(&d[2]));
        if fp <= 0.0 {
            break;
        }
        let next = (s - f / fp).clamp(0.0, c.len);
        if (next - s).abs() <= f64::EPSILON * c.len.max(1.0) {
            return next;
        }
        s = next;
    }
    s
}

/// Nearest point on one piece: (distance, parameter), from the ends and every root of f.
fn exact_on_piece(curve: &Curve, p: Vector3<f64>) -> (f64, f64) {
    let candidates = match curve.as_cubic() {
        Some(c) => roots(&gradient_polynomial(&c, p), 0.0, c.len),
        None => grid_minima(curve, p),
    };
    let c = curve;
    let mut best = (f64::INFINITY, 0.0);
    for s in candidates.into_iter().chain([0.0, c.len]) {
        let d = (c.position(s) - p).norm();
        if d < best.0 {
            best = (d, s);
        }
    }
    best
}

/// Parameters where f = (C − p)·C' crosses from − to + on a grid (minima of |C − p|),
/// refined by bisection.
fn grid_minima(c: &Curve, p: Vector3<f64>) -> Vec<f64> {
    let f = |s: f64| {
        let d = c.derivatives(s);
        (d[0] - p).dot(&d[1])
    };
    let quarters = match &c.shape {
        crate::path::Shape::Arc(a) => (a.sweep.abs() / std::f64::consts::FRAC_PI_2).ceil() as usize,
        crate::path::Shape::Poly(_) => 1,
    };
    let n = SEARCH_GRID_PER_PIECE * quarters.max(1);
    let mut out = Vec::new();
    let mut prev = (0.0, f(0.0));
    for i in 1..=n {
        let s = c.len * i as f64 / n as f64;
        let v = f(s);
        if prev.1 < 0.0 && v >= 0.0 {
            let (mut a, mut b) = (prev.0, s);
            for _ in 0..MAX_STEPS {
                let m = 0.5 * (a + b);
                if m <= a || m >= b {
                    break;
                }
                if f(m) < 0.0 { a = m } else { b = m }
            }
            out.push(0.5 * (a + b));
        }
        prev = (s, v);
    }
    out
}

/// Coefficients (ascending powers) of f(s) = (C(s) − p)·C'(s), degree 5.
fn gradient_polynomial(c: &Cubic, p: Vector3<f64>) -> Vec<f64> {
    let mut f = vec![0.0; 6];
    for k in 0..3 {
        let a = [c.c[0][k] - p[k], c.c[1][k], c.c[2][k], c.c[3][k]];
        let b = [c.c[1][k], 2.0 * c.c[2][k], 3.0 * c.c[3][k]];
        for (i, ai) in a.iter().enumerate() {
            for (j, bj) in b.iter().enumerate() {
                f[i + j] += ai * bj;
            }
        }
    }
    f
}

fn eval(poly: &[f64], s: f64) -> f64 {
    poly.iter().rev().fold(0.0, |acc, &c| acc * s + c)
}

/// Real roots of a polynomial in [lo, hi]: the roots of its derivative split the interval
/// into monotonic pieces, each holding at most one root, found by bisection.
fn roots(poly: &[f64], lo: f64, hi: f64) -> Vec<f64> {
    let degree = poly.iter().rposition(|&c| c != 0.0).unwrap_or(0);
    if degree == 0 {
        return Vec::new();
    }
    let derivative: Vec<f64> = (1..=degree).map(|i| i as f64 * poly[i]).collect();
    let mut cuts = vec![lo];
    cuts.extend(roots(&derivative, lo, hi));
    cuts.push(hi);
    let mut out = Vec::new();
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (fa, fb) = (eval(poly, a), eval(poly, b));
        if fa == 0.0 {
            out.push(a);
        } else if fa.signum() != fb.signum() {
            out.push(bisect(poly, a, b, fa));
        }
    }
    out
}

fn bisect(poly: &[f64], mut a: f64, mut b: f64, fa: f64) -> f64 {
    for _ in 0..MAX_STEPS {
        let m = 0.5 * (a + b);
        let fm = eval(poly, m);
        if fm == 0.0 || m <= a || m >= b {
            return m;
        }
        if fm.signum() == fa.signum() {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::exact_arc::ArcShape;
    use crate::path::{BlendMode, MotionKind, SegmentMeta, ToolpathBuilder};
    use crate::units::LengthUnit;
    use approx::assert_relative_eq;

    fn meta() -> SegmentMeta {
        SegmentMeta {
            line: 1,
            kind: MotionKind::Linear,
            feed_cap: f64::INFINITY,
            blend: BlendMode::ExactPath,
        }
    }

    #[test]
    fn distance_to_an_l_shaped_path() {
        let p = |x, y| Vector3::new(x, y, 0.0);
        let mut b = ToolpathBuilder::new(LengthUnit::Um, p(0.0, 0.0));
        b.push_line(p(0.0, 0.0), p(10.0, 0.0), meta());
        b.push_line(p(10.0, 0.0), p(10.0, 10.0), meta());
        let tp = b.finish(2);
        let mut d = PathDistance::new(&tp);
        assert_relative_eq!(d.distance(p(5.0, 0.3)), 0.3, epsilon = 1e-12);
        assert_relative_eq!(d.distance(p(9.0, 5.0)), 1.0, epsilon = 1e-12);
        assert_relative_eq!(d.distance(p(12.0, -1.0)), 5f64.sqrt(), epsilon = 1e-12);
        assert_relative_eq!(d.distance(p(3.0, 0.0)), 0.0, epsilon = 1e-12);
        // A non-finite point (a diverging simulation) is infinitely far, and the next one is
        // measured as before.
        assert_eq!(d.distance(p(f64::NAN, 1.0)), f64::INFINITY);
        assert_eq!(d.distance(p(f64::INFINITY, 1.0)), f64::INFINITY);
        assert_relative_eq!(d.distance(p(9.0, 5.0)), 1.0, epsilon = 1e-12);
    }

    /// Two identical passes of lines joined by quarter arcs (a contour milled twice, as the
    /// corpus's looping programs do): the pruned search (fast path, then only pieces whose
    /// box is nearer than the best so far) gives the exhaustive minimum over every piece, for
    /// points along the path, off it by up to 3 µm, inside the corners and far away; the same
    /// on a spiral helix (the arc bound's radius and height ranges).
    #[test]
    fn pruned_search_equals_every_piece() {
        let p = |x, y| Vector3::new(x, y, 0.0);
        let arc = |cx: f64, cy: f64, theta0: f64| ArcShape {
            center: p(cx, cy),
            axes: [Vector3::x(), Vector3::y(), Vector3::z()],
            theta0,
            sweep: std::f64::consts::FRAC_PI_2,
            r0: 5.0,
            rho: 0.0,
            nu: 0.0,
        };
        use std::f64::consts::PI;
        let mut b = ToolpathBuilder::new(LengthUnit::Um, p(5.0, 0.0));
        for _ in 0..2 {
            b.push_line(p(5.0, 0.0), p(45.0, 0.0), meta());
            b.push_arc(arc(45.0, 5.0, -0.5 * PI), meta());
            b.push_line(p(50.0, 5.0), p(50.0, 45.0), meta());
            b.push_arc(arc(45.0, 45.0, 0.0), meta());
            b.push_line(p(45.0, 50.0), p(5.0, 50.0), meta());
            b.push_arc(arc(5.0, 45.0, 0.5 * PI), meta());
            b.push_line(p(0.0, 45.0), p(0.0, 5.0), meta());
            b.push_arc(arc(5.0, 5.0, PI), meta());
        }
        let tp = b.finish(1);
        let mut d = PathDistance::new(&tp);
        let every = |q: Vector3<f64>| every_in(&tp, q);
        let mut checked = 0;
        for k in 0..400 {
            let u = tp.length() * k as f64 / 400.0;
            let on = tp.sample(u).d[0];
            let off = 3.0 * ((k * 37 % 17) as f64 / 16.0 - 0.5);
            for q in [
                on,
                on + p(off, -0.5 * off),
                p(25.0, 25.0),
                p(2.0, 2.0),
                p(90.0, -40.0),
            ] {
                assert_relative_eq!(d.distance(q), every(q), epsilon = 1e-9);
                checked += 1;
            }
        }
        assert_eq!(checked, 2000);
        // A spiral helix (radius 5 → 5.5, rising 1) between two lines, twice.
        let r_end = 5.5;
        let spiral = ArcShape {
            rho: 0.5 / PI,
            nu: 1.0 / PI,
            sweep: PI,
            ..arc(20.0, 20.0, -0.5 * PI)
        };
        let q = |x, y, z| Vector3::new(x, y, z);
        let mut b = ToolpathBuilder::new(LengthUnit::Um, p(5.0, 15.0));
        for _ in 0..2 {
            b.push_line(p(5.0, 15.0), p(20.0, 15.0), meta());
            b.push_arc(spiral, meta());
            b.push_line(
                q(20.0, 20.0 + r_end, 1.0),
                q(5.0, 20.0 + r_end, 1.0),
                meta(),
            );
        }
        let tp = b.finish(1);
        // The arc bound is a lower bound, and tight for points on the arc's cylinder band.
        let helix = &tp.segments[1].curve;
        let mut tight = 0;
        for i in 0..20 {
            for j in 0..20 {
                for z in [-2.0, 0.0, 0.4, 1.0, 3.0] {
                    let pt = q(10.0 + i as f64, 10.0 + j as f64, z);
                    let (exact, bound) =
                        (exact_on_piece(helix, pt).0, arc_distance_bound(helix, pt));
                    assert!(bound <= exact + 1e-12, "{pt:?}: bound {bound} > {exact}");
                    tight += usize::from(bound > 0.5 * exact);
                }
            }
        }
        assert!(tight > 100, "the bound prunes: {tight}");
        let end = tp.segments[1].curve.end();
        assert_relative_eq!(
            (end - q(20.0, 20.0 + r_end, 1.0)).norm(),
            0.0,
            epsilon = 1e-9
        );
        let mut d = PathDistance::new(&tp);
        for k in 0..300 {
            let on = tp.sample(tp.length() * k as f64 / 300.0).d[0];
            let off = 2.0 * ((k * 29 % 13) as f64 / 12.0 - 0.5);
            for q in [
                on + q(off, 0.3 * off, -0.7 * off),
                q(20.0, 20.0, 0.5),
                q(27.0, 20.0, -1.0),
            ] {
                assert_relative_eq!(d.distance(q), every_in(&tp, q), epsilon = 1e-9);
            }
        }
    }

    /// The smallest distance from q over every piece of `tp` (each searched exactly).
    fn every_in(tp: &crate::path::Toolpath, q: Vector3<f64>) -> f64 {
        tp.segments
            .iter()
            .map(|s| exact_on_piece(&s.curve, q).0)
            .fold(f64::INFINITY, f64::min)
    }

    /// The search box holds every point of a quartic whose y has a minimum–maximum–minimum
    /// triple within 0.01 of t (inside one cell of `Curve::bounds`' grid, whose box misses the
    /// bump's top) and of a degree-9 piece with mixed-sign coefficients.
    #[test]
    fn search_boxes_hold_their_pieces() {
        use crate::path::poly::Poly;
        let v = Vector3::new;
        // y = 10⁸·(t − 0.51)²(t − 0.52)²: a bump 6.25·10⁻⁶ high at t = 0.515
        let (a, b, k) = (0.51f64, 0.52f64, 1e8);
        let quartic = [
            v(0.0, k * a * a * b * b, 0.0),
            v(10.0, -2.0 * k * a * b * (a + b), 0.0),
            v(0.0, k * (a * a + 4.0 * a * b + b * b), 0.0),
            v(0.0, -2.0 * k * (a + b), 0.0),
            v(0.0, k, 0.0),
        ];
        let wavy: Vec<Vector3<f64>> = (0..10)
            .map(|j| v(1.0 + j as f64, (-1.5f64).powi(j), 0.3 * (j as f64).sin()))
            .collect();
        for coefficients in [quartic.to_vec(), wavy] {
            let poly = Poly::new(&coefficients);
            let curve = Curve::poly(poly).expect("a curve");
            let (lo, hi) = search_box(&curve);
            for i in 0..=100_000 {
                let x = poly.position_t(i as f64 / 100_000.0);
                for k in 0..3 {
                    assert!(
                        lo[k] <= x[k] && x[k] <= hi[k],
                        "{x:?} outside {lo:?} … {hi:?}"
                    );
                }
            }
        }
    }

    /// A Bézier that nearly doubles back on itself (|P'| ≈ 0.1 at the turn): every point on
    /// it is at distance 0, in any order, and an offset point at its offset.
    #[test]
    fn near_cusp_bezier() {
        let pts = [
            (65.98, 71.03),
            (34.58, 32.40),
            (61.93, 48.33),
            (48.55, 87.78),
        ];
        let ctrl = pts.map(|(x, y)| Vector3::new(x, y, 0.0));
        let mut b = ToolpathBuilder::new(LengthUnit::Um, ctrl[0]);
        b.push_bezier(ctrl, meta());
        let tp = b.finish(1);
        let mut d = PathDistance::new(&tp);
        for i in (0..=997).map(|i| (i * 577) % 998) {
            let u = tp.length() * i as f64 / 997.0;
            assert!(d.distance(tp.position(u)) < 1e-9, "u = {u}");
        }
        let s = tp.length() * 0.3;
        let n = {
            let t = tp.sample(s).d[1];
            Vector3::new(-t.y, t.x, 0.0).normalize()
        };
        let off = tp.position(s) + n * 1e-3;
        assert_relative_eq!(d.distance(off), 1e-3, max_relative = 1e-6);
    }

    #[test]
    fn polynomial_roots() {
        // (s − 1)(s − 2)(s − 4) = s³ − 7s² + 14s − 8.
        let r = roots(&[-8.0, 14.0, -7.0, 1.0], 0.0, 5.0);
        assert_eq!(r.len(), 3);
        for (got, want) in r.iter().zip([1.0, 2.0, 4.0]) {
            assert_relative_eq!(*got, want, epsilon = 1e-12);
        }
    }
}
