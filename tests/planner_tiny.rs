//! Tiny sections (issue 13 "Hangs" and "sub-nm move", issue 9 "many tiny sections"): a move of a
//! few nm gets a finite time close to its closed form, a sub-nm move plans, and a move of a few
//! float spacings ends (the dense verification used to step by less than the spacing of u and
//! never finish).

use approx::assert_relative_eq;
use nanofeed::pipeline::{self, JobOptions, VerifiedPlan};
use nanofeed::program::ParseOptions;
use nanofeed::stage::Stage;

const VA_STAGE: &str = r#"
units = "um"
sample_rate_hz = 20000
[axes.x]
travel = [0.0, 100.0]
velocity = 3000.0
acceleration = 2.0e5
[axes.y]
travel = [0.0, 100.0]
velocity = 3000.0
acceleration = 2.0e5
"#;

/// 50 µm up y, then a move of `dx_mm` along x (a 90° corner: its own section).
fn corner_then(dx_mm: &str, stage: &Stage) -> VerifiedPlan {
    let source = format!("G21 G90\nG1 Y0.05 F6000\nG1 X{dx_mm}\nM2\n");
    // The corner is a stop (no G64 blend), so the tiny move is a section of its own.
    let options = JobOptions {
        parse: ParseOptions {
            exact: true,
            ..Default::default()
        },
        ..Default::default()
    };
    let plan = pipeline::plan_program("tiny.ngc", &source, stage, &options)
        .unwrap_or_else(|e| panic!("{dx_mm} mm: {e}"));
    assert!(plan.check_report().ok, "{:?}", plan.check_report().rows);
    assert!(plan.duration_s().is_finite());
    plan
}

/// A 5 nm move on a velocity/acceleration stage: rest to rest on a line without reaching the
/// velocity limit takes T = 2√(d/a) (bang-bang). The reference and the heuristic both get it.
#[test]
fn a_five_nanometre_move_gets_its_closed_form_time() {
    let stage = Stage::from_toml("va.toml", VA_STAGE).unwrap();
    let plan = corner_then("0.000005", &stage);
    let stats = &plan.plan().section_stats;
    assert_eq!(stats.len(), 2);
    let tiny = &stats[1];
    let d_um = 0.005;
    let exact = 2.0 * (d_um / 2.0e5_f64).sqrt();
    assert_relative_eq!(tiny.optimal_s, exact, max_relative = 1e-3);
    assert!(
        tiny.duration_s >= exact * (1.0 - 1e-9),
        "{} < {exact}",
        tiny.duration_s
    );
    assert!(
        tiny.duration_s <= exact * 1.01,
        "{} vs {exact}",
        tiny.duration_s
    );
}

/// Sub-nm and few-nm moves on the built-in stage (jerk, jounce, crackle, piezo): every section
/// gets a finite time (before, the cold search could not lift a knot from 0 and the plan failed
/// with "∫du/u̇ not finite").
#[test]
fn sub_nanometre_moves_plan_on_the_built_in_stage() {
    let stage = Stage::builtin_default();
    for dx in ["0.0000005", "0.000002", "0.00001"] {
        let plan = corner_then(dx, &stage);
        for s in &plan.plan().section_stats {
            assert!(
                s.duration_s.is_finite() && s.duration_s > 0.0,
                "{dx}: {s:?}"
            );
            assert!(s.duration_s >= s.optimal_s * (1.0 - 1e-9), "{dx}: {s:?}");
        }
    }
}

/// A 1e-9 µm move: a few hundred thousand float spacings of u. It must end (plan or refuse
/// clearly), never hang in the verification march.
#[test]
fn a_move_of_a_few_float_spacings_ends() {
    let stage = Stage::builtin_default();
    let source = "G21 G90\nG1 Y0.05 F6000\nG1 X0.000000000001\nM2\n";
    match pipeline::plan_program("femto.ngc", source, &stage, &JobOptions::default()) {
        Ok(plan) => {
            assert!(plan.check_report().ok);
            assert!(plan.duration_s().is_finite());
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}
