//! Shared helpers of the planner tests: toolpaths (line, circle, airfoil-like spline) and
//! stages with chosen limits, and an independent servo-rate check of a plan.
#![allow(dead_code)]

use nalgebra::Vector3;
use nanofeed::constraints::for_stage;
use nanofeed::path::{BlendMode, Cubic, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
use nanofeed::planner::Plan;
use nanofeed::stage::{Axis, Stage};
use nanofeed::trajectory::Section;
use nanofeed::units::LengthUnit;

pub(crate) fn meta() -> SegmentMeta {
    SegmentMeta {
        line: 1,
        kind: MotionKind::Linear,
        feed_cap: f64::INFINITY,
        blend: BlendMode::ExactPath,
    }
}

pub(crate) fn v3(x: f64, y: f64) -> Vector3<f64> {
    Vector3::new(x, y, 0.0)
}

pub(crate) fn line(p0: Vector3<f64>, p1: Vector3<f64>) -> Toolpath {
    let mut b = ToolpathBuilder::new(LengthUnit::Um, p0);
    b.push_line(p0, p1, meta());
    b.finish(1)
}

/// Full circle of radius r about c from angle 0, as `pieces` cubic Bézier arcs
/// (control distance 4/3·tan(θ/4)·r: tangent-continuous, radius error ~1e-6 r for 8 pieces).
pub(crate) fn circle(c: Vector3<f64>, r: f64, pieces: usize) -> Toolpath {
    let th = std::f64::consts::TAU / pieces as f64;
    let k = 4.0 / 3.0 * (th / 4.0).tan() * r;
    let pt = |a: f64| c + Vector3::new(r * a.cos(), r * a.sin(), 0.0);
    let tan = |a: f64| Vector3::new(-a.sin(), a.cos(), 0.0);
    let mut b = ToolpathBuilder::new(LengthUnit::Um, pt(0.0));
    for i in 0..pieces {
        let (a0, a1) = (th * i as f64, th * (i + 1) as f64);
        b.push_bezier(
            [pt(a0), pt(a0) + tan(a0) * k, pt(a1) - tan(a1) * k, pt(a1)],
            meta(),
        );
    }
    b.finish(1)
}

/// Interpolating closed C2 cubic spline through points (periodic, chord-length parameter u,
/// so the toolpath is C2 in u: P''' alone jumps at the joints).
pub(crate) fn closed_spline(points: &[Vector3<f64>]) -> Toolpath {
    let n = points.len();
    let chord: Vec<f64> = (0..n)
        .map(|i| (points[(i + 1) % n] - points[i]).norm())
        .collect();
    // Solve for derivatives D_i (periodic, non-uniform): standard C2 condition
    // h_i D_{i-1} + 2(h_{i-1}+h_i) D_i + h_{i-1} D_{i+1} = 3(h_i/h_{i-1} Δ_{i-1} + h_{i-1}/h_i Δ_i)
    let mut d = vec![Vector3::zeros(); n];
    for _ in 0..400 {
        for i in 0..n {
            let im = (i + n - 1) % n;
            let ip = (i + 1) % n;
            let (h0, h1) = (chord[im], chord[i]);
            let rhs =
                ((points[i] - points[im]) * (h1 / h0) + (points[ip] - points[i]) * (h0 / h1)) * 3.0;
            d[i] = (rhs - d[im] * h1 - d[ip] * h0) / (2.0 * (h0 + h1));
        }
    }
    // Each piece keeps the spline's own (chord-length) parameter, s ∈ [0, hᵢ], so P' and P''
    // are continuous at the joints (a per-piece rescale to arc length would make |P'| jump).
    let mut b = ToolpathBuilder::new(LengthUnit::Um, points[0]);
    for i in 0..n {
        let ip = (i + 1) % n;
        let h = chord[i];
        let (p0, p1) = (points[i], points[ip]);
        let (d0, d1) = (d[i], d[ip]);
        // Hermite in power basis on s ∈ [0, h]
        let c2 = (3.0 * (p1 - p0) / h - 2.0 * d0 - d1) / h;
        let c3 = (2.0 * (p0 - p1) / h + d0 + d1) / (h * h);
        b.push(
            Some(Cubic {
                c: [p0, d0, c2, c3],
                len: h,
            }),
            meta(),
        );
    }
    b.finish(1)
}

/// A NACA-like symmetric-ish airfoil outline (chord `chord`, thickness 12 %), closed, with
/// points clustered at the leading edge (cosine spacing).
pub(crate) fn airfoil(chord: f64, per_side: usize) -> Toolpath {
    let t = 0.12;
    let y = |x: f64| {
        5.0 * t
            * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3)
                - 0.1036 * x.powi(4))
    };
    let mut pts = Vec::new();
    // upper surface from trailing edge to leading edge, then lower back (leading edge once)
    for k in 0..per_side {
        let beta = std::f64::consts::PI * k as f64 / per_side as f64;
        let x = 0.5 * (1.0 + beta.cos());
        pts.push(v3(
            10.0 + chord * x,
            50.0 + chord * (y(x) + 0.02 * x * (1.0 - x)),
        ));
    }
    for k in 0..per_side {
        let beta = std::f64::consts::PI * k as f64 / per_side as f64;
        let x = 0.5 * (1.0 - beta.cos());
        pts.push(v3(
            10.0 + chord * x,
            50.0 + chord * (-y(x) + 0.02 * x * (1.0 - x)),
        ));
    }
    // trailing edge is thin but not closed: keep it smooth by dropping the duplicate
    closed_spline(&pts)
}

/// A stage with the same limits on x and y (z absent), no piezo, huge travel, servo rate
/// `rate_hz`; `limits` = [v, a, jerk, jounce, crackle] (v and a required).
pub(crate) fn stage(limits: [Option<f64>; 5], rate_hz: f64) -> Stage {
    let axis = Axis {
        travel: [-1.0e6, 1.0e6],
        velocity: limits[0].expect("velocity"),
        acceleration: limits[1].expect("acceleration"),
        jerk: limits[2],
        jounce: limits[3],
        crackle: limits[4],
        piezo: None,
        control: None,
    };
    Stage {
        units: LengthUnit::Um,
        sample_rate_hz: rate_hz,
        feed: None,
        blend_tolerance: None,
        axes: [Some(axis.clone()), Some(axis), None],
        extra_axes: None,
        homes: Default::default(),
        tool: Default::default(),
    }
}

/// Largest utilisation of every stage limit at the servo-rate samples of the plan: the
/// time grid t = k·T is built here independently (t(u) by adaptive Simpson-free midpoint
/// integration of 1/u̇ on a fine u grid, then inverted by interpolation), and each limit is
/// evaluated with the project's constraints on the motion at those u.
pub(crate) fn servo_max_utilisation(toolpath: &Toolpath, plan: &Plan, stage: &Stage) -> f64 {
    let constraints = for_stage(stage);
    let period = stage.period_s();
    let mut worst: f64 = 0.0;
    for s in &plan.sections {
        let Section::Move(p) = s else { continue };
        let (a, b) = p.u_range();
        // fine grid in τ with u = a + (b−a)·(3τ² − 2τ³) clustering points at the rest ends
        let n = 200_000;
        let mut t = 0.0;
        let mut next = 0.0;
        let mut prev_u = a;
        let mut prev_rate = 0.0;
        for k in 1..=n {
            let tau = k as f64 / n as f64;
            let u = a + (b - a) * (3.0 * tau * tau - 2.0 * tau * tau * tau);
            let um = 0.5 * (prev_u + u);
            let ud = p.motion(um).ud();
            let rate = if ud > 0.0 { 1.0 / ud } else { 0.0 };
            let dt = rate * (u - prev_u);
            while next <= t + dt {
                let f = if dt > 0.0 { (next - t) / dt } else { 0.0 };
                let us = prev_u + f * (u - prev_u);
                let m = p.motion(us);
                let path = toolpath.sample(us);
                for c in &constraints {
                    let x = c.utilisation(&path, &m);
                    if x > 1.0 {
                        eprintln!("servo check: {} at u = {us:.6} ({x:.6}× limit)", c.name());
                    }
                    worst = worst.max(x);
                }
                next += period;
            }
            t += dt;
            prev_u = u;
            prev_rate = rate;
        }
        let _ = prev_rate;
    }
    worst
}

/// Test-side time-optimal reference for velocity/acceleration-type limits (bi-directional
/// scan on a uniform grid, constant ü per cell, so the time 2h/(u̇ᵢ + u̇ᵢ₊₁) is exact for it).
/// Returns the traverse time of [a, b]. Independent of the planner and of `src/reference`.
pub(crate) fn reference_time(
    toolpath: &Toolpath,
    stage: &Stage,
    sec: (f64, f64),
    cells: usize,
) -> f64 {
    reference_curve(toolpath, stage, sec, cells).0
}

/// The reference's time and its (u, u̇) curve.
pub(crate) fn reference_curve(
    toolpath: &Toolpath,
    stage: &Stage,
    (a, b): (f64, f64),
    cells: usize,
) -> (f64, Vec<(f64, f64)>) {
    let constraints: Vec<_> = for_stage(stage)
        .into_iter()
        .filter(|c| c.order() <= 2)
        .collect();
    let h = (b - a) / cells as f64;
    let samples: Vec<_> = (0..=cells)
        .map(|i| toolpath.sample(a + h * i as f64))
        .collect();
    let bounds = |i: usize, ud: f64| -> (f64, f64) {
        let mut lo = f64::NEG_INFINITY;
        let mut hi = f64::INFINITY;
        for c in &constraints {
            if let Some((l, u)) = c.ddu_bounds(&samples[i], ud) {
                lo = lo.max(l);
                hi = hi.min(u);
            }
        }
        (lo, hi)
    };
    // limit curve by bisection on u̇
    let cap: Vec<f64> = (0..=cells)
        .map(|i| {
            let (mut lo, mut hi) = (0.0, 1.0);
            while {
                let (l, u) = bounds(i, hi);
                l <= u
            } && hi < 1e12
            {
                hi *= 2.0;
            }
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                let (l, u) = bounds(i, mid);
                if l <= u { lo = mid } else { hi = mid }
            }
            lo
        })
        .collect();
    let mut fwd = vec![0.0; cells + 1];
    for i in 0..cells {
        let (_, acc) = bounds(i, fwd[i]);
        let v2 = fwd[i] * fwd[i] + 2.0 * h * acc.max(0.0);
        fwd[i + 1] = v2.sqrt().min(cap[i + 1]);
    }
    fwd[cells] = 0.0;
    let mut bwd = vec![0.0; cells + 1];
    for i in (1..=cells).rev() {
        let (dec, _) = bounds(i, bwd[i]);
        let v2 = bwd[i] * bwd[i] + 2.0 * h * (-dec).max(0.0);
        bwd[i - 1] = v2.sqrt().min(fwd[i - 1]);
    }
    bwd[0] = 0.0;
    let t = (0..cells).map(|i| 2.0 * h / (bwd[i] + bwd[i + 1])).sum();
    let curve = (0..=cells).map(|i| (a + h * i as f64, bwd[i])).collect();
    (t, curve)
}

/// A profile stand-in for the test reference (only its curve is used by the planner's warm
/// start; `--planner optimal` is not exercised with it).
struct CurveProfile((f64, f64));
impl nanofeed::trajectory::Profile for CurveProfile {
    fn u_range(&self) -> (f64, f64) {
        self.0
    }
    fn motion(&self, _u: f64) -> nanofeed::kinematics::UMotion {
        nanofeed::kinematics::UMotion::at_rest()
    }
    fn rest_exponent(&self) -> f64 {
        2.0
    }
}

/// The planner context of a stage with the test reference plugged in (for warm starts).
pub(crate) fn context_with_reference(stage: &Stage) -> nanofeed::planner::PlanContext {
    let mut ctx = nanofeed::planner::PlanContext::from_stage(stage);
    let st = stage.clone();
    ctx.reference = Some(Box::new(
        move |tp: &Toolpath,
              sec: (f64, f64),
              _c: &[Box<dyn nanofeed::constraints::Constraint>],
              step: f64| {
            let cells = (((sec.1 - sec.0) / step).ceil() as usize).max(16);
            let (t, curve) = reference_curve(tp, &st, sec, cells);
            (
                t,
                curve,
                Some(Box::new(CurveProfile(sec)) as Box<dyn nanofeed::trajectory::Profile>),
            )
        },
    ));
    ctx
}

/// A closed Lissajous figure x = 50 + 40 sin(3θ), y = 50 + 40 sin(2θ + π/4), as an
/// interpolating closed spline through `points` points.
pub(crate) fn lissajous(points: usize) -> Toolpath {
    let pts: Vec<_> = (0..points)
        .map(|k| {
            let th = std::f64::consts::TAU * k as f64 / points as f64;
            v3(
                50.0 + 40.0 * (3.0 * th).sin(),
                50.0 + 40.0 * (2.0 * th + std::f64::consts::FRAC_PI_4).sin(),
            )
        })
        .collect();
    closed_spline(&pts)
}

/// A C2 circle: the closed interpolating spline through `points` equally spaced points.
pub(crate) fn c2_circle(c: Vector3<f64>, r: f64, points: usize) -> Toolpath {
    let pts: Vec<_> = (0..points)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / points as f64;
            c + Vector3::new(r * a.cos(), r * a.sin(), 0.0)
        })
        .collect();
    closed_spline(&pts)
}
