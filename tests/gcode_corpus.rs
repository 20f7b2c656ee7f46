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
/// the built-in plotter mapping; its `G4 P150` dwells, 150 s each in LinuxCNC's seconds, are
/// planned as the 150 ms the program means: see [`DWELLS_IN_MS`]), with no
/// uniform slow-down of a finished profile, neither the planner's last resort (`global:`) nor
/// the servo check's (a profile slowed and then searched again is not one: its scans raise it
/// back). `NANOFEED_CORPUS_ONLY=NAME` plans only the programs whose file name contains NAME
/// (the others are still read). This is the slow half of the corpus test (about 1.5 min here):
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

/// Corpus programs whose `G4 P` dwells are in milliseconds (their comments say so: `G4 P150
/// (wait 150ms)`, the Marlin/grbl-plotter dialect), where LinuxCNC and nanofeed read seconds.
/// Planned as written, the owl's 57 dwells of 150 s are 8,550 s of rest, 171 M samples at the
/// built-in stage's rate, which no CI run can afford. The test plans these programs with every
/// dwell word `P<ms>` rewritten to `P<ms / 1000>` (a transformation of the text in memory; the
/// corpus file is neither copied nor changed), and first asserts what it changes: the
/// program as written has the dwells in seconds (each a 150 s dwell rest point, with its line),
/// and the rewritten one has the same pieces, the same output events and the same rest points,
/// only with each dwell 1000 times shorter.
const DWELLS_IN_MS: &[&str] = &["inkscape_unicorn_plotter_owl.gcode"];

/// `text` with each `G4 P<n>` word rewritten to `P<n / 1000>` (see [`DWELLS_IN_MS`]); the
/// number of dwells rewritten.
fn dwells_in_seconds(text: &str) -> (String, usize) {
    let mut count = 0;
    let lines: Vec<String> = text
        .lines()
        .map(|line| {
            let upper = line.to_ascii_uppercase();
            let Some(rest) = upper.trim_start().strip_prefix("G4 P") else {
                return line.to_string();
            };
            let digits: String = rest
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect();
            let ms: f64 = digits.parse().expect("a dwell time");
            count += 1;
            let start = upper.find("G4 P").unwrap() + 4;
            format!(
                "{}{}{}",
                &line[..start],
                ms / 1000.0,
                &line[start + digits.len()..]
            )
        })
        .collect();
    (lines.join("\n") + "\n", count)
}

/// The dwell rest points of `toolpath`: (u, seconds, line).
fn dwells(toolpath: &nanofeed::path::Toolpath) -> Vec<(f64, f64, usize)> {
    toolpath
        .rest_points
        .iter()
        .filter_map(|r| match r.kind {
            nanofeed::path::RestKind::Dwell { seconds } => Some((r.u, seconds, r.line)),
            _ => None,
        })
        .collect()
}

/// The text to plan for corpus program `name` (see [`DWELLS_IN_MS`]), after asserting that
/// the rewrite changes only the dwells' durations.
fn as_meant(name: &str, text: String, stage: &Stage, options: &JobOptions) -> String {
    if !DWELLS_IN_MS.contains(&name) {
        return text;
    }
    let (meant, count) = dwells_in_seconds(&text);
    let (written, _) = program_toolpath(name, &text, stage, options).unwrap();
    let (rewritten, _) = program_toolpath(name, &meant, stage, options).unwrap();
    let (before, after) = (dwells(&written), dwells(&rewritten));
    assert!(
        count > 0 && before.len() == count,
        "{name}: {count} dwells, {before:?}"
    );
    assert!(before.iter().all(|d| d.1 == 150.0), "{name}: {before:?}");
    assert_eq!(before.len(), after.len(), "{name}");
    for (b, a) in before.iter().zip(&after) {
        assert_eq!((b.0, b.2), (a.0, a.2), "{name}: same place and line");
        assert!((a.1 - b.1 / 1000.0).abs() < 1e-12, "{name}: {b:?} → {a:?}");
    }
    assert_eq!(written.segments, rewritten.segments, "{name}: same pieces");
    assert_eq!(written.outputs, rewritten.outputs, "{name}: same switches");
    let others = |t: &nanofeed::path::Toolpath| -> Vec<_> {
        t.rest_points
            .iter()
            .filter(|r| !matches!(r.kind, nanofeed::path::RestKind::Dwell { .. }))
            .copied()
            .collect()
    };
    assert_eq!(
        others(&written),
        others(&rewritten),
        "{name}: same other rests"
    );
    eprintln!("{name}: planned with its {count} dwells of 150 s as 150 ms");
    meant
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
        if std::env::var("NANOFEED_CORPUS_ONLY").is_ok_and(|only| !name.contains(&only)) {
            planned += 1;
            continue;
        }
        let text = as_meant(&name, text, stage, &options);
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
