//! Blend or stop, chosen by planned time (`pipeline` plans the blended path, the path with its
//! G0 ↔ feed joints stopped and the exact path, and keeps the fastest combination of their
//! sections): a plan with blending is never slower than the same program with `--exact`, and
//! where blending wins in one part of a program and stopping in another, the plan takes each
//! where it wins.

use nanofeed::pipeline::{JobOptions, Scaling, plan_program, plan_toolpath, program_toolpath};
use nanofeed::program::ParseOptions;
use nanofeed::stage::Stage;

fn options(exact: bool) -> JobOptions {
    JobOptions {
        parse: ParseOptions {
            exact,
            ..ParseOptions::default()
        },
        ..JobOptions::default()
    }
}

fn duration(name: &str, src: &str, options: &JobOptions) -> f64 {
    let stage = Stage::builtin_default();
    let plan = plan_program(name, src, &stage, options).unwrap_or_else(|e| panic!("{e}"));
    assert!(plan.check_report().ok, "{name}: servo check");
    plan.duration_s()
}

/// The blended path as parsed, planned without the choice.
fn blended_only(name: &str, src: &str, options: &JobOptions) -> f64 {
    let stage = Stage::builtin_default();
    let (toolpath, _) = program_toolpath(name, src, &stage, options).unwrap();
    plan_toolpath(toolpath, &stage, &options.planner)
        .unwrap()
        .duration_s()
}

fn square(p_mm: &str) -> String {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/programs/square_g64.ngc"
    ))
    .unwrap();
    assert!(src.contains("G64 P0.0001\n"));
    src.replace("G64 P0.0001\n", &format!("G64 P{p_mm}\n"))
}

#[test]
fn square_g64_is_never_slower_than_exact_stops() {
    let exact = duration("square.ngc", &square("0.0001"), &options(true));
    for p in ["0.00001", "0.0001", "0.001"] {
        let src = square(p);
        let chosen = duration("square.ngc", &src, &options(false));
        assert!(
            chosen <= exact * (1.0 + 1e-9),
            "P{p}: {chosen} s vs exact {exact} s"
        );
        // Never slower than the blended path either.
        let blended = blended_only("square.ngc", &src, &options(false));
        assert!(
            chosen <= blended * (1.0 + 1e-9),
            "P{p}: {chosen} s vs blended {blended} s"
        );
    }
    // At 1 µm the blends win clearly (a stop costs its jerk…crackle ramps at every corner).
    let wide = duration("square.ngc", &square("0.001"), &options(false));
    assert!(wide < 0.9 * exact, "P1 µm: {wide} s vs exact {exact} s");
}

#[test]
fn each_part_of_a_program_gets_the_faster_of_blend_and_stop() {
    // Two squares, a dwell between: the first blended within 10 nm (slower than stopping, the
    // blends are far narrower than the knot spacing), the second within 1 µm (faster).
    let part = |p: &str, x0: f64| {
        let (a, b) = (x0, x0 + 0.04);
        format!(
            "G64 P{p}\nG1 X{a} Y0.02 F210\nG1 X{b} Y0.02\nG1 X{b} Y0.06\nG1 X{a} Y0.06\nG1 X{a} Y0.02\n"
        )
    };
    let src = format!(
        "G21 G90 G17 G94\nG0 X0.005 Y0.02\n{}G4 P0.01\n{}M2\n",
        part("0.00001", 0.005),
        part("0.001", 0.05)
    );
    let chosen = duration("two.ngc", &src, &options(false));
    let exact = duration("two.ngc", &src, &options(true));
    let blended = blended_only("two.ngc", &src, &options(false));
    assert!(
        chosen < exact * (1.0 - 1e-3),
        "{chosen} s vs exact {exact} s"
    );
    assert!(
        chosen < blended * (1.0 - 1e-3),
        "{chosen} s vs blended {blended} s"
    );
}

#[test]
fn nothing_blended_plans_once_and_unchanged() {
    // G61: nothing to choose; the plan is the exact one.
    let src = "G21 G90 G61\nG1 X0.02 Y0.02 F210\nG1 X0.06 Y0.02\nG1 X0.06 Y0.05\nM2\n";
    let chosen = duration("g61.ngc", src, &options(false));
    let exact = duration("g61.ngc", src, &options(true));
    assert_eq!(chosen, exact);
}

/// Real CAM output fitted into the stage: blended (with the program's own G64 P, scaled) is
/// never slower than `--exact`. A few of the smaller corpus programs (the whole corpus takes
/// minutes; `dxf2gcode_join` was 1.170 s blended vs 1.110 s exact before the choice).
mod corner_corpus {
    use super::*;
    use crate::util::corpus_dir;

    #[test]
    #[ignore = "needs ../shared/corpus"]
    fn fitted_corpus_programs_are_never_slower_than_exact() {
        let dir = corpus_dir();
        for file in [
            "gcoders_dxf2gcode_join.ngc",
            "gcoders_viaconstructor_simple.ngc",
            "freecad_fanuc_drilling_peck.gcode",
            "pygcode_random_sample_1.gcode",
        ] {
            let src = std::fs::read_to_string(dir.join(file)).unwrap();
            let with = |exact| JobOptions {
                parse: ParseOptions {
                    exact,
                    extra_axes: nanofeed::program::ExtraAxes::Tool,
                    ..ParseOptions::default()
                },
                scaling: Scaling::Fit(None),
                ..JobOptions::default()
            };
            let chosen = duration(file, &src, &with(false));
            let exact = duration(file, &src, &with(true));
            eprintln!("{file}: {chosen:.6} s, exact {exact:.6} s");
            assert!(
                chosen <= exact * (1.0 + 1e-9),
                "{file}: {chosen} s vs exact {exact} s"
            );
        }
    }
}
