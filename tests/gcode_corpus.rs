//! The corpus of real CAM output against LinuxCNC: every program of `../shared/corpus/` is
//! read as `nanofeed plan FILE --fit --extra-axes tool` reads it on the built-in XY stage
//! (interpreted, scaled into the travel, travel-checked: `pipeline::program_toolpath`), and
//! whatever we reject, LinuxCNC's `rs274` must reject too; and everything we read plans and
//! passes the independent check (timings with the release binary: docs/benchmarks.md).
//! Ignored by default (a clone has neither); run with `--ignored corpus::`, each test fails
//! when the corpus (or, for the first, rs274) is absent.

use crate::gcode_linuxcnc::{for_linuxcnc, rs274, run};
use nanofeed::pipeline::{JobOptions, Scaling, program_toolpath};
use nanofeed::program::{ExtraAxes, ParseOptions};
use nanofeed::stage::Stage;
use std::path::PathBuf;

fn corpus() -> Vec<PathBuf> {
    let dir = crate::util::corpus_dir();
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != "README.md"))
        .collect();
    files.sort();
    files
}

/// The options of `nanofeed plan FILE --fit --extra-axes tool` on `stage`.
fn fit_with_tool(stage: &Stage) -> JobOptions {
    JobOptions {
        parse: ParseOptions {
            stage_unit: stage.units,
            extra_axes: ExtraAxes::Tool,
            ..ParseOptions::default()
        },
        scaling: Scaling::Fit(None),
        ..JobOptions::default()
    }
}

#[test]
#[ignore = "needs ../shared/corpus and rs274 (LinuxCNC)"]
fn what_we_reject_linuxcnc_rejects() {
    let files = corpus();
    let rs274 = rs274();
    let stage = Stage::builtin_default();
    let options = fit_with_tool(&stage);
    let mut accepted = 0;
    let mut disagreements = Vec::new();
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let text = String::from_utf8_lossy(&std::fs::read(path).unwrap()).into_owned();
        let ours = program_toolpath(&name, &text, &stage, &options);
        let theirs = run(&rs274, &for_linuxcnc(&text));
        let verdict = |ok: bool| if ok { "accepts" } else { "rejects" };
        eprintln!(
            "{name}: we {}, rs274 {}{}",
            verdict(ours.is_ok()),
            verdict(theirs.is_ok()),
            match (&ours, &theirs) {
                (Err(e), _) => format!(" — ours: {}", e.to_string().lines().next().unwrap_or("")),
                (Ok((tp, _)), Err(t)) => format!(
                    " — we read {} segments; rs274: {}",
                    tp.segments.len(),
                    t.chars().take(100).collect::<String>()
                ),
                (Ok((tp, _)), Ok(_)) => format!(" ({} segments)", tp.segments.len()),
            }
        );
        match (&ours, &theirs) {
            (Ok((tp, _)), _) => {
                accepted += 1;
                assert!(tp.length() > 0.0, "{name}: empty toolpath");
            }
            (Err(e), Ok(_)) => {
                disagreements.push(format!("{name}: LinuxCNC accepts it; we say {e}"))
            }
            (Err(_), Err(_)) => {}
        }
    }
    assert!(disagreements.is_empty(), "\n{}", disagreements.join("\n"));
    assert!(
        accepted * 2 > files.len(),
        "only {accepted} of {} read",
        files.len()
    );
}

/// Every corpus program we read plans on the built-in stage as `nanofeed plan FILE --fit
/// --extra-axes tool` plans it, and its servo-rate samples pass the independent check (the
/// pen plotter `inkscape_unicorn_plotter_owl`, refused by rs274 for its M300, is now read with
/// the built-in plotter mapping; its `G4 P150` dwells are 150 s each in seconds), with no
/// uniform slow-down of a finished profile, neither the planner's last resort (`global:`) nor
/// the servo check's (a profile slowed and then searched again is not one: its scans raise it
/// back). This is the slow half of the corpus test (about 1.5 min here):
/// planning a 400-line program took minutes before the planner-speed work.
#[test]
#[ignore = "needs ../shared/corpus"]
fn every_program_we_read_plans_and_passes_check() {
    plans_and_passes_check_with_local_repairs(&Stage::builtin_default(), "built-in stage");
}

/// The same on `programs/stage-va.toml` (velocity and acceleration only), where until this
/// release three programs (9 sections) were slowed uniformly: peaks at the bottom of braking
/// ramps at the acceleration limit, which no narrow dip repairs.
#[test]
#[ignore = "needs ../shared/corpus"]
fn every_program_we_read_plans_on_stage_va_with_local_repairs() {
    let text = std::fs::read_to_string("programs/stage-va.toml").unwrap();
    let stage = Stage::from_toml("stage-va.toml", &text).unwrap();
    plans_and_passes_check_with_local_repairs(&stage, "stage-va");
}

/// Plans every corpus program we read on `stage` (`label` names it in messages) and asserts
/// the plan passes the independent check, is no faster than the optimum, and was not slowed
/// uniformly at the end.
fn plans_and_passes_check_with_local_repairs(stage: &Stage, label: &str) {
    let files = corpus();
    let options = fit_with_tool(stage);
    let mut planned = 0;
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let text = String::from_utf8_lossy(&std::fs::read(path).unwrap()).into_owned();
        if program_toolpath(&name, &text, stage, &options).is_err() {
            continue;
        }
        let plan = nanofeed::pipeline::plan_program(&name, &text, stage, &options)
            .unwrap_or_else(|e| panic!("{name} on the {label}: {e}"));
        let report = plan.check_report();
        assert!(report.ok, "{name} on the {label}: {:?}", report.rows);
        assert!(
            plan.duration_s() >= plan.plan().optimal_s * (1.0 - 1e-9),
            "{name} on the {label}: faster than the optimum"
        );
        let uniform: Vec<&String> = plan
            .repairs()
            .iter()
            .filter(|r| r.contains("global:") || r.contains("last resort"))
            .collect();
        assert!(uniform.is_empty(), "{name} on the {label}: {uniform:?}");
        eprintln!(
            "{name} on the {label}: {:.3} s, {:.3} × the v/a optimum",
            plan.duration_s(),
            plan.duration_s() / plan.plan().optimal_s
        );
        planned += 1;
    }
    assert!(
        planned + 1 >= files.len(),
        "{planned} of {} planned",
        files.len()
    );
}
