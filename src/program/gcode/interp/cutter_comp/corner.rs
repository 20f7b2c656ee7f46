//! The plane geometry of cutter compensation (LinuxCNC's `convert_straight_comp2` /
//! `convert_arc_comp2`), in the XY plane, stage units.
//!
//! At a joint with programmed corner o, the tool's offset direction θ (from o to the
//! compensated end of the previous move) gives the previous tangent t₀ = θ ∓ π/2 (left /
//! right); the next move starts with tangent α. The turn seen from the tool's side is
//!   β = s·(t₀ − α)  normalised to [−π/2, 3π/2),  s = +1 left, −1 right.
//! β > π + ε or β < −ε: a concave (inside) corner, the compensated paths are cut at their
//! intersection; ε < β ≤ π + ε: a convex (outside) corner, an arc of the tool radius around
//! o joins them; |β| ≤ ε: tangent, nothing is added. ε = [`CORNER_TOLERANCE_RAD`]
//! (LinuxCNC's `TOLERANCE_CONCAVE_CORNER`).

use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// LinuxCNC's `TOLERANCE_CONCAVE_CORNER` (radians): turns smaller than this count as tangent.
pub(crate) const CORNER_TOLERANCE_RAD: f64 = 0.05;

/// Which side of the path the tool runs on (G41 left, G42 right).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    Left,
    Right,
}

impl Side {
    /// +1 left, −1 right.
    pub(crate) fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    /// The other side (a negative diameter swaps them, as in LinuxCNC).
    pub(crate) fn flipped(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// Whether the tool runs inside an arc of this direction.
    pub(crate) fn inside(self, ccw: bool) -> bool {
        (self == Side::Left) == ccw
    }
}

/// What a joint needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Corner {
    /// Tangent (within ε): the next move starts where the previous one ended.
    Tangent,
    /// Outside corner: an arc around the programmed corner.
    Convex,
    /// Inside corner with turn β: cut at the intersection.
    Concave(f64),
}

/// The direction from `a` to `b`.
pub(crate) fn direction(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[1] - a[1]).atan2(b[0] - a[0])
}

/// `p` moved by `r` in direction `angle`.
pub(crate) fn toward(p: [f64; 2], r: f64, angle: f64) -> [f64; 2] {
    [p[0] + r * angle.cos(), p[1] + r * angle.sin()]
}

/// β for offset direction `theta` and next tangent `alpha` on `side`.
pub(crate) fn turn(side: Side, theta: f64, alpha: f64) -> f64 {
    let t0 = theta - side.sign() * FRAC_PI_2;
    let beta = side.sign() * (t0 - alpha);
    (beta + FRAC_PI_2).rem_euclid(TAU) - FRAC_PI_2
}

/// Classifies turn `beta`; `h_shape`: the previous move is an arc the tool runs outside of
/// in the direction that makes a near-reversal concave (LinuxCNC's "h" case).
pub(crate) fn classify(beta: f64, h_shape: bool) -> Corner {
    let e = CORNER_TOLERANCE_RAD;
    if beta < -e || beta > PI + e || (beta > PI - e && h_shape) {
        Corner::Concave(beta)
    } else if beta > e {
        Corner::Convex
    } else {
        Corner::Tangent
    }
}

/// How far back along the previous compensated line an inside line-line corner of turn
/// `beta` is cut, for tool radius `r`; `None` for a zero-degree corner.
pub(crate) fn retreat(beta: f64, r: f64) -> Option<f64> {
    let half = (beta + PI) / 2.0;
    (half != 0.0).then(|| r / half.tan())
}

/// A compensated piece of path, as far as intersections need it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Element {
    /// The line through a point with a direction (radians).
    Line([f64; 2], f64),
    /// The circle with a centre and a radius.
    Circle([f64; 2], f64),
}

/// The intersection of `a` and `b` nearest `near`, if they meet.
pub(crate) fn intersect(a: Element, b: Element, near: [f64; 2]) -> Option<[f64; 2]> {
    let pick = |p: [[f64; 2]; 2]| {
        let d = |q: [f64; 2]| (q[0] - near[0]).hypot(q[1] - near[1]);
        if d(p[0]) <= d(p[1]) { p[0] } else { p[1] }
    };
    match (a, b) {
        (Element::Line(p, t), Element::Circle(c, r))
        | (Element::Circle(c, r), Element::Line(p, t)) => {
            let (u0, u1) = (t.cos(), t.sin());
            // Foot of the perpendicular from c to the line, then ± along it.
            let s = (c[0] - p[0]) * u0 + (c[1] - p[1]) * u1;
            let foot = [p[0] + s * u0, p[1] + s * u1];
            let h2 = r * r - ((c[0] - foot[0]).powi(2) + (c[1] - foot[1]).powi(2));
            (h2 >= 0.0).then(|| {
                let h = h2.sqrt();
                pick([
                    [foot[0] - h * u0, foot[1] - h * u1],
                    [foot[0] + h * u0, foot[1] + h * u1],
                ])
            })
        }
        (Element::Circle(c1, r1), Element::Circle(c2, r2)) => {
            let d = (c2[0] - c1[0]).hypot(c2[1] - c1[1]);
            if d == 0.0 || d > r1 + r2 || d < (r1 - r2).abs() {
                return None;
            }
            let a = (r1 * r1 - r2 * r2 + d * d) / (2.0 * d);
            let h = (r1 * r1 - a * a).max(0.0).sqrt();
            let (ux, uy) = ((c2[0] - c1[0]) / d, (c2[1] - c1[1]) / d);
            let m = [c1[0] + a * ux, c1[1] + a * uy];
            Some(pick([
                [m[0] - h * uy, m[1] + h * ux],
                [m[0] + h * uy, m[1] - h * ux],
            ]))
        }
        (Element::Line(p1, t1), Element::Line(p2, t2)) => {
            let (d1, d2) = ([t1.cos(), t1.sin()], [t2.cos(), t2.sin()]);
            let den = d1[0] * d2[1] - d1[1] * d2[0];
            if den == 0.0 {
                return None;
            }
            let s = ((p2[0] - p1[0]) * d2[1] - (p2[1] - p1[1]) * d2[0]) / den;
            Some([p1[0] + s * d1[0], p1[1] + s * d1[1]])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn corners_of_a_square() {
        // Left of +x the offset points to +y (θ = π/2); turning left (to +y) is inside.
        let table = [
            (
                Side::Left,
                FRAC_PI_2,
                FRAC_PI_2,
                Corner::Concave(-FRAC_PI_2),
            ),
            (Side::Left, FRAC_PI_2, -FRAC_PI_2, Corner::Convex),
            (Side::Left, FRAC_PI_2, 0.0, Corner::Tangent),
            (
                Side::Right,
                -FRAC_PI_2,
                -FRAC_PI_2,
                Corner::Concave(-FRAC_PI_2),
            ),
            (Side::Right, -FRAC_PI_2, FRAC_PI_2, Corner::Convex),
        ];
        for (side, theta, alpha, want) in table {
            let got = classify(turn(side, theta, alpha), false);
            match (got, want) {
                (Corner::Concave(b), Corner::Concave(w)) => {
                    assert_relative_eq!(b, w, epsilon = 1e-12)
                }
                _ => assert_eq!(got, want, "{side:?} θ {theta} α {alpha}"),
            }
        }
    }

    #[test]
    fn a_right_angle_retreats_one_radius() {
        assert_relative_eq!(retreat(-FRAC_PI_2, 2.0).unwrap(), 2.0, epsilon = 1e-12);
        assert_eq!(retreat(-PI, 1.0), None);
    }

    #[test]
    fn intersections() {
        let x = intersect(
            Element::Line([0.0, -1.0], 0.0),
            Element::Circle([15.0, 0.0], 6.0),
            [10.0, -1.0],
        )
        .unwrap();
        assert_relative_eq!(x[0], 15.0 - 35f64.sqrt(), epsilon = 1e-12);
        assert_relative_eq!(x[1], -1.0);
        let c = intersect(
            Element::Circle([0.0, 0.0], 5.0),
            Element::Circle([8.0, 0.0], 5.0),
            [4.0, 4.0],
        )
        .unwrap();
        assert_relative_eq!(c[0], 4.0, epsilon = 1e-12);
        assert_relative_eq!(c[1], 3.0, epsilon = 1e-12);
        assert_eq!(
            intersect(
                Element::Line([0.0, 9.0], 0.0),
                Element::Circle([0.0, 0.0], 5.0),
                [0.0, 0.0]
            ),
            None
        );
        let l = intersect(
            Element::Line([0.0, 1.0], 0.0),
            Element::Line([3.0, 0.0], FRAC_PI_2),
            [0.0, 0.0],
        )
        .unwrap();
        assert_relative_eq!(l[0], 3.0, epsilon = 1e-12);
        assert_relative_eq!(l[1], 1.0, epsilon = 1e-12);
    }
}
