//! The servo-rate verification that stands between the planner and the emitter: a trajectory
//! whose samples exceed a limit is slowed until they pass, and what leaves `verify` passes the
//! independent checker.

use approx::assert_relative_eq;
use nalgebra::Vector3;
use nanofeed::path::{BlendMode, MotionKind, SegmentMeta, Toolpath, ToolpathBuilder};
use nanofeed::pipeline::{self, JobOptions, verify_sections};
use nanofeed::stage::Stage;
use nanofeed::trajectory::Section;
use nanofeed::trajectory::closed_form::Trapezoid;
use nanofeed::units::LengthUnit;

const VA_STAGE: &str = r#"
units = "um"
sample_rate_hz = 20000
[axes.x]
travel = [0.0, 100.0]
velocity = 3000.0
acceleration = 2.0e5
"#;

/// An 80 µm line along x on a velocity/acceleration-only stage.
fn line_on_va_stage() -> (Stage, Toolpath) {
    let stage = Stage::from_toml("va.toml", VA_STAGE).unwrap();
    let mut b = ToolpathBuilder::new(LengthUnit::Um, Vector3::new(10.0, 0.0, 0.0));
    let meta = SegmentMeta {
        line: 1,
        kind: MotionKind::Linear,
        feed_cap: f64::INFINITY,
        blend: BlendMode::ExactPath,
    };
    b.push_line(
        Vector3::new(10.0, 0.0, 0.0),
        Vector3::new(90.0, 0.0, 0.0),
        meta,
    );
    (stage, b.finish(1))
}

#[test]
fn too_fast_a_trapezoid_is_slowed_by_the_square_root_of_its_acceleration_excess() {
    let (stage, toolpath) = line_on_va_stage();
    // Twice the acceleration limit at a cruise speed within the velocity limit: √2 in time fixes it.
    let too_fast = Trapezoid {
        u0: 0.0,
        u1: 80.0,
        a: 4.0e5,
        v: 2000.0,
    };
    let verified =
        verify_sections(vec![Section::Move(Box::new(too_fast))], toolpath, &stage).unwrap();
    assert!(
        verified.check_report().ok,
        "{:?}",
        verified.check_report().rows
    );
    assert_eq!(verified.repairs().len(), 1, "{:?}", verified.repairs());
    let slowdown = verified.duration_s() / too_fast.duration_s();
    assert_relative_eq!(slowdown, 2f64.sqrt(), max_relative = 2e-3);
}

#[test]
fn a_feasible_trajectory_passes_untouched() {
    let (stage, toolpath) = line_on_va_stage();
    let gentle = Trapezoid {
        u0: 0.0,
        u1: 80.0,
        a: 1.0e5,
        v: 2000.0,
    };
    let verified =
        verify_sections(vec![Section::Move(Box::new(gentle))], toolpath, &stage).unwrap();
    assert!(verified.check_report().ok);
    assert_relative_eq!(
        verified.duration_s(),
        gentle.duration_s(),
        max_relative = 1e-9
    );
    assert!(verified.repairs().is_empty());
}

#[test]
fn the_airfoil_on_the_built_in_stage_passes_the_servo_rate_check() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let name = root.join("programs/naca2412.txt");
    let source = std::fs::read_to_string(&name).unwrap();
    let stage = Stage::builtin_default();
    let verified =
        pipeline::plan_program("naca2412.txt", &source, &stage, &JobOptions::default()).unwrap();
    assert!(
        verified.check_report().ok,
        "{:?}",
        verified.check_report().rows
    );
    // The trajectory's own ∫du/u̇ agrees with the planner's time (else a warning says so).
    assert!(verified.warnings().is_empty(), "{:?}", verified.warnings());
    assert!(verified.duration_s() >= verified.plan().optimal_s);
}

/// Local repair: of two rest-to-rest sections, only the one whose samples exceed a limit is
/// slowed (by √2 for twice the acceleration); the feasible one keeps its time exactly.
#[test]
fn only_the_offending_section_is_slowed() {
    let (stage, toolpath) = line_on_va_stage();
    let gentle = Trapezoid {
        u0: 0.0,
        u1: 40.0,
        a: 1.0e5,
        v: 2000.0,
    };
    let too_fast = Trapezoid {
        u0: 40.0,
        u1: 80.0,
        a: 4.0e5,
        v: 2000.0,
    };
    let sections = vec![
        Section::Move(Box::new(gentle)),
        Section::Move(Box::new(too_fast)),
    ];
    let verified = verify_sections(sections, toolpath, &stage).unwrap();
    assert!(verified.check_report().ok);
    let first = verified.trajectory().section_duration_s(0);
    let second = verified.trajectory().section_duration_s(1);
    assert_relative_eq!(first, gentle.duration_s(), max_relative = 1e-9);
    assert_relative_eq!(
        second / too_fast.duration_s(),
        2f64.sqrt(),
        max_relative = 2e-3
    );
    assert!(
        verified.repairs().iter().all(|r| r.contains("(local)")),
        "{:?}",
        verified.repairs()
    );
}
