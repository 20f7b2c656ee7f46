//! Property test of the arc approximation over random arcs: any centre, radius, start and end
//! angle, direction, turns and helix height, at several tolerances, every sampled point of the
//! cubic pieces lies within the tolerance of the true circle (radially) and the path ends at
//! the programmed end point.

use nanofeed::program::ParseOptions;
use nanofeed::program::gcode;
use proptest::prelude::*;

/// Written with 9 decimals, a coordinate is off by ≤ 5e-10: the programmed circle itself is
/// known to about this much.
const WRITE_ROUNDING: f64 = 2e-9;

proptest! {
    #![proptest_config(crate::util::proptest_config(200))]

    #[test]
    fn random_arcs_stay_within_tolerance(
        cx in -100.0..100.0f64,
        cy in -100.0..100.0f64,
        r in 0.1..200.0f64,
        a0 in -3.2..3.2f64,
        a1 in -3.2..3.2f64,
        cw in any::<bool>(),
        turns in 1i64..3,
        dz in -10.0..10.0f64,
        tol_exp in 2i32..7,
    ) {
        let tol = 10f64.powi(-tol_exp);
        let (x0, y0) = (cx + r * a0.cos(), cy + r * a0.sin());
        let (x1, y1) = (cx + r * a1.cos(), cy + r * a1.sin());
        let src = format!(
            "G0 X{x0:.9} Y{y0:.9}\nG{} X{x1:.9} Y{y1:.9} Z{dz:.9} I{:.9} J{:.9} P{turns} F60\n",
            if cw { 2 } else { 3 },
            cx - x0,
            cy - y0,
        );
        let opts = ParseOptions { program_in_stage_units: true, arc_tolerance: tol, ..ParseOptions::default() };
        let p = gcode::parse("arc.ngc", &src, &opts).unwrap_or_else(|d| panic!("{d}\n{src}"));
        let tp = &p.toolpath;
        let first_arc = tp.segments.iter().position(|s| s.meta.line == 2).unwrap();
        let u0 = tp.segments[first_arc].u_start;
        let n = 4000;
        for i in 0..=n {
            let q = tp.position(u0 + (tp.length() - u0) * i as f64 / n as f64);
            let radial = ((q.x - cx).hypot(q.y - cy) - r).abs();
            prop_assert!(radial <= tol + WRITE_ROUNDING, "radial error {radial} > {tol}\n{src}");
            prop_assert!(q.z >= dz.min(0.0) - tol && q.z <= dz.max(0.0) + tol);
        }
        let end = tp.segments.last().unwrap().curve.end();
        prop_assert!((end.x - x1).abs() < 1e-8 && (end.y - y1).abs() < 1e-8 && (end.z - dz).abs() < 1e-8);
    }
}
