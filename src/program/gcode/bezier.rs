//! G5 (cubic Bézier) and G5.1 (quadratic B-spline) control points, in the XY plane.
//!
//! G5 X Y I J P Q from p₀ to p₃: b₁ = p₀ + (I, J), b₂ = p₃ + (P, Q) (LinuxCNC). A G5 right after
//! a G5 may omit I and J: then (I, J) = −(P, Q) of the previous one, continuing its tangent
//! direction (and speed) through the joint.
//! G5.1 X Y I J: a quadratic with control point c = p₀ + (I, J), written exactly as the cubic
//! b₁ = p₀ + ⅔(c − p₀), b₂ = p₃ + ⅔(c − p₃) (degree elevation; the same curve).

use nalgebra::Vector3;

pub(crate) fn cubic(
    p0: Vector3<f64>,
    ij: [f64; 2],
    pq: [f64; 2],
    p3: Vector3<f64>,
) -> [Vector3<f64>; 4] {
    [
        p0,
        p0 + Vector3::new(ij[0], ij[1], 0.0),
        p3 + Vector3::new(pq[0], pq[1], 0.0),
        p3,
    ]
}

pub(crate) fn quadratic(p0: Vector3<f64>, ij: [f64; 2], p3: Vector3<f64>) -> [Vector3<f64>; 4] {
    let c = p0 + Vector3::new(ij[0], ij[1], 0.0);
    [
        p0,
        p0 + (c - p0) * (2.0 / 3.0),
        p3 + (c - p3) * (2.0 / 3.0),
        p3,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn quadratic_elevation_is_exact() {
        let p0 = Vector3::new(0.0, 0.0, 0.0);
        let p3 = Vector3::new(4.0, 0.0, 0.0);
        let b = quadratic(p0, [2.0, 3.0], p3);
        let c = Vector3::new(2.0, 3.0, 0.0);
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            let s = 1.0 - t;
            let q = p0 * (s * s) + c * (2.0 * s * t) + p3 * (t * t);
            let got = crate::program::gcode::arc::bezier_point(&b, t);
            assert_relative_eq!(got, q, epsilon = 1e-14);
        }
    }
}
