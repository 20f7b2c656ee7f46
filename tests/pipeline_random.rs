//! Random smooth paths through the library pipeline (plan, servo-rate check) and the emitter: every file
//! passes the independent check, starts and ends where the path does, and lies on the path.

use nalgebra::Vector3;
use nanofeed::check::check_stream;
use nanofeed::emit::{self, Column, Format};
use nanofeed::path::{BlendMode, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
use nanofeed::pipeline;
use nanofeed::planner::PlannerOptions;
use nanofeed::stage::Stage;
use nanofeed::units::LengthUnit;
use proptest::prelude::*;
use std::sync::atomic::AtomicBool;

fn stage(name: &str) -> Stage {
    let text = std::fs::read_to_string(format!("programs/{name}")).unwrap();
    Stage::from_toml(name, &text).unwrap()
}

/// One Bézier piece (no joints) with control points inside [10, 90]².
fn bezier(points: [(f64, f64); 4], feed_cap: f64) -> Toolpath {
    let p = points.map(|(x, y)| Vector3::new(x, y, 0.0));
    let meta = SegmentMeta {
        line: 1,
        kind: MotionKind::Bezier,
        feed_cap,
        blend: BlendMode::ExactPath,
    };
    let mut b = ToolpathBuilder::new(LengthUnit::Um, p[0]);
    b.push_bezier(p, meta);
    b.finish(1)
}

fn round_trip(tp: &Toolpath, stage: &Stage, format: Format) -> Result<(), TestCaseError> {
    let plan = pipeline::plan_toolpath(tp.clone(), stage, &PlannerOptions::default()).unwrap();
    // The planner's exact time and the trajectory's own integration agree.
    prop_assert!(plan.warnings().is_empty(), "{:?}", plan.warnings());
    prop_assert!(plan.check_report().ok);
    let mut bytes = Vec::new();
    {
        let mut sink = emit::sink(format, &mut bytes);
        let cancel = AtomicBool::new(false);
        let columns = Column::with_extras(&[]);
        emit::emit(&plan, &columns, &mut *sink, &cancel, &mut |_, _| {}).unwrap();
    }
    let report = check_stream("random", Box::new(bytes.as_slice()), stage, Some(tp)).unwrap();
    prop_assert!(report.ok, "{}", report.table("um"));
    // What the pipeline verified is what was emitted: the same peaks, row by row.
    for b in &plan.check_report().rows {
        let a = report
            .rows
            .iter()
            .find(|a| a.axis == b.axis && a.quantity == b.quantity);
        let a = a.expect("the file's check has every row of the in-memory one");
        let tol = 1e-9 * a.peak.abs().max(1.0);
        prop_assert!((a.peak - b.peak).abs() <= tol, "{:?} vs {:?}", a, b);
    }
    prop_assert!(
        report.max_path_deviation.unwrap() < 1e-9,
        "deviation {:?} at {:?}",
        report.max_path_deviation,
        report.max_path_deviation_at_s
    );
    prop_assert_eq!(
        report.samples,
        plan.trajectory().sample_count(stage.period_s())
    );
    Ok(())
}

fn point() -> impl Strategy<Value = (f64, f64)> {
    (10.0f64..90.0, 10.0f64..90.0)
}

proptest! {
    #![proptest_config(crate::util::proptest_config(12))]

    #[test]
    fn random_beziers_pass_the_check_on_the_va_stage(
        a in point(), b in point(), c in point(), d in point(), feed in 200.0f64..5000.0
    ) {
        prop_assume!(((a.0 - d.0).powi(2) + (a.1 - d.1).powi(2)).sqrt() > 5.0);
        round_trip(&bezier([a, b, c, d], feed), &stage("stage-va.toml"), Format::Bin)?;
    }

    #[test]
    fn random_beziers_pass_the_check_on_the_builtin_stage(
        a in point(), b in point(), c in point(), d in point()
    ) {
        prop_assume!(((a.0 - d.0).powi(2) + (a.1 - d.1).powi(2)).sqrt() > 5.0);
        round_trip(&bezier([a, b, c, d], f64::INFINITY), &Stage::builtin_default(), Format::Csv)?;
    }
}
