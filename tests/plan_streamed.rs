//! Programs of more than one batch of sections are planned, verified and written batch by
//! batch (`nanofeed::pipeline::stream`). Planned in batches, every section gets the plan it
//! gets planned whole; the streamed file passes `check` on its own, its header, clock and
//! report agree with its rows, it differs from the whole plan only by the rest rows between
//! batches, and a batch that fails after others were written leaves no file.

use nanofeed::pipeline::stream::BATCH_GAP_ROWS;
use nanofeed::pipeline::{self, JobOptions};
use nanofeed::planner::{self, Plan, PlanContext, PlannerOptions};
use nanofeed::stage::Stage;
use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");

/// `legs` moves of 6–14 µm in a zigzag (≤ 60), every third an arc (G61: every joint a corner, so a
/// section each; an arc ends a chain of straight sections), F600 mm/min.
fn zigzag(legs: usize) -> String {
    let mut s = String::from("G21 G90 G61 F600\nG0 X0.020 Y0.020\n");
    let (mut x0, mut y0) = (0.020, 0.020);
    for k in 1..=legs {
        // Rows of 10 legs, 5 µm apart, inside the built-in stage's 100 µm.
        let row = 0.005 * (k / 10) as f64;
        let x = 0.020 + 0.006 * (k % 10) as f64 + 0.001 * (k % 3) as f64;
        let y = row
            + if k % 2 == 1 {
                0.030 + 0.002 * (k % 4) as f64
            } else {
                0.020
            };
        if k % 3 == 0 {
            let r = 0.75 * ((x - x0).powi(2) + (y - y0).powi(2)).sqrt();
            s.push_str(&format!("G2 X{x:.4} Y{y:.4} R{r:.4}\n"));
        } else {
            s.push_str(&format!("G1 X{x:.4} Y{y:.4}\n"));
        }
        (x0, y0) = (x, y);
    }
    s.push_str("M2\n");
    s
}

/// `zigzag(legs)` as `zigzag.ngc` in a new temporary directory.
fn zigzag_in_temp_dir(legs: usize) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let program = dir.path().join("zigzag.ngc");
    std::fs::write(&program, zigzag(legs)).unwrap();
    (dir, program)
}

fn nanofeed(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn report(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The frames of a binary setpoint file, and its header's count and period.
fn frames(path: &Path) -> (Vec<Vec<f64>>, u64, f64) {
    let bytes = std::fs::read(path).unwrap();
    let mut r = nanofeed::emit::bin::read(bytes.as_slice()).unwrap();
    let (count, period_s) = (r.header.count, r.header.period_s);
    let mut frame = vec![0.0; r.header.columns.len()];
    let mut out = Vec::new();
    while r.next_frame(&mut frame).unwrap() {
        out.push(frame.clone());
    }
    (out, count, period_s)
}

#[test]
fn batches_plan_every_section_as_the_whole_plan_does() {
    let stage = Stage::builtin_default();
    let source = zigzag(9);
    let (toolpath, _) =
        pipeline::program_toolpath("zigzag.ngc", &source, &stage, &JobOptions::default()).unwrap();
    let ctx = PlanContext::from_stage(&stage);
    let options = PlannerOptions {
        record_scans: false,
        ..PlannerOptions::default()
    };
    let whole = planner::plan_with(&toolpath, &ctx, &options).unwrap();
    let mut batches: Vec<Plan> = Vec::new();
    planner::plan_batched(
        &toolpath,
        &ctx,
        &PlannerOptions {
            batch_sections: 2,
            ..options
        },
        &std::sync::atomic::AtomicBool::new(false),
        &mut |b: Plan| {
            batches.push(b);
            Ok::<(), planner::PlanError>(())
        },
    )
    .unwrap();
    // Whole chains: at least 2 sections a batch, and more than one batch.
    assert!(batches.len() > 1 && batches.len() <= 5, "{}", batches.len());
    let mut joined = Plan::default();
    for b in batches {
        joined.append(b);
    }
    assert_eq!(joined.sections.len(), whole.sections.len());
    assert_eq!(joined.section_stats, whole.section_stats);
    assert_eq!(joined.knot_count, whole.knot_count);
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(rel(joined.duration_s, whole.duration_s) < 1e-12);
    assert!(rel(joined.optimal_s, whole.optimal_s) < 1e-12);
    assert_eq!(joined.scans.len(), whole.scans.len());
    for (a, b) in joined.scans.iter().zip(&whole.scans) {
        assert!(rel(a.duration_s, b.duration_s) < 1e-12, "scan {}", a.scan);
    }
}

#[test]
fn a_streamed_file_passes_check_and_agrees_with_its_header_clock_and_report() {
    let (dir, program) = zigzag_in_temp_dir(9);
    let plan = |name: &str, batch: &str| {
        let out = dir.path().join(format!("{name}.bin"));
        let rep = dir.path().join(format!("{name}.json"));
        let o = nanofeed(&[
            "plan",
            program.to_str().unwrap(),
            "-q",
            "--format",
            "bin",
            "-o",
            out.to_str().unwrap(),
            "--report",
            rep.to_str().unwrap(),
            "--batch-sections",
            batch,
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        (out, report(&rep))
    };
    let (streamed, r_s) = plan("streamed", "2");
    let (whole, r_w) = plan("whole", "4096");
    let check = nanofeed(&["check", streamed.to_str().unwrap()]);
    assert_eq!(
        check.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );
    let (rows, count, period_s) = frames(&streamed);
    assert_eq!(count, rows.len() as u64, "the header's count is the rows'");
    assert_eq!(r_s["samples"].as_u64(), Some(count));
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(
            row[0],
            k as f64 * period_s,
            "one clock across batches, row {k}"
        );
    }
    assert_eq!(r_s["knots"], r_w["knots"]);
    // The same sections and holds, plus at most one period of rounding and the gap rows
    // per batch boundary (at most 4 boundaries: 9 sections, whole chains of ≥ 2).
    let (d_s, d_w) = (
        r_s["duration_s"].as_f64().unwrap(),
        r_w["duration_s"].as_f64().unwrap(),
    );
    let most = 4.0 * (BATCH_GAP_ROWS + 1) as f64 * period_s;
    assert!(d_s > d_w && d_s <= d_w + most + 1e-12, "{d_s} vs {d_w}");
    let (whole_rows, _, _) = frames(&whole);
    assert!(rows.len() > whole_rows.len());
    // Between batches the stage stands still for the gap: some run of ≥ BATCH_GAP_ROWS + 1
    // identical positions exists in the streamed file.
    let longest_still = rows
        .windows(2)
        .fold((0, 0), |(run, best), w| {
            let run = if w[0][1..] == w[1][1..] { run + 1 } else { 0 };
            (run, best.max(run))
        })
        .1;
    assert!(longest_still >= BATCH_GAP_ROWS as usize, "{longest_still}");
    let peak = |r: &serde_json::Value| r["max_utilisation"].as_f64().unwrap();
    assert!(peak(&r_s) <= 1.0 + 1e-9 && (peak(&r_s) - peak(&r_w)).abs() < 0.02);
}

#[test]
fn a_later_batch_over_the_sample_bound_leaves_no_file() {
    let (dir, program) = zigzag_in_temp_dir(9);
    let out = dir.path().join("out.csv");
    let plan = |limit: &str| {
        nanofeed(&[
            "plan",
            program.to_str().unwrap(),
            "-q",
            "-o",
            out.to_str().unwrap(),
            "--batch-sections",
            "2",
            "--max-samples",
            limit,
        ])
    };
    let streamed = plan("1000000000");
    assert!(streamed.status.success());
    let rows = std::fs::read_to_string(&out).unwrap().lines().count() - 1;
    std::fs::remove_file(&out).unwrap();
    // The bound is exact: the rows of the streamed file, gaps included, are allowed, one less
    // is not (the servo check's slow-downs counted).
    assert!(plan(&rows.to_string()).status.success());
    std::fs::remove_file(&out).unwrap();
    // The first batches fit, the whole does not; the bound before planning (length / feed:
    // 1 ms a leg) is far below either.
    for limit in [rows - 1, rows * 3 / 5] {
        let limit = limit.to_string();
        let o = plan(&limit);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains(&format!("more than the {limit} allowed")),
            "{err}"
        );
        assert!(err.contains("out.csv was not written"), "{err}");
        assert_eq!(
            crate::util::entries(dir.path()),
            ["zigzag.ngc"],
            "no output, no temporary file"
        );
    }
}

#[test]
fn sigint_while_a_later_batch_is_planned_leaves_no_file() {
    let (dir, program) = zigzag_in_temp_dir(60);
    let target = dir.path().join("out.csv");
    let mut child = Command::new(BIN)
        .args(["plan", program.to_str().unwrap(), "-q", "-o"])
        .arg(&target)
        .args(["--batch-sections", "2"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Once the first batch's rows are in the temporary file, the next batches are planning.
    let started = std::time::Instant::now();
    while !std::fs::read_dir(dir.path()).unwrap().any(|e| {
        let e = e.unwrap();
        e.file_name().to_string_lossy().ends_with(".tmp") && e.metadata().unwrap().len() > 1000
    }) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before it could be interrupted"
        );
        assert!(started.elapsed().as_secs() < 300, "no rows were written");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("interrupted by a signal"), "{err}");
    assert_eq!(
        crate::util::entries(dir.path()),
        ["zigzag.ngc"],
        "no output, no temporary file"
    );
}

/// A run with the signal test hook (`NANOFEED_TEST_RAISE=POINT[:N]`: SIGINT raised N times at
/// the named moment; debug builds only) on a streamed plan of `zigzag(60)` into `out.csv`;
/// `ignore_sigint` starts it with SIGINT ignored (as `nohup` or a background job would).
#[cfg(unix)]
fn raised_at(point: &str, ignore_sigint: bool) -> (tempfile::TempDir, Output) {
    use std::os::unix::process::CommandExt;
    let (dir, program) = zigzag_in_temp_dir(60);
    let mut command = Command::new(BIN);
    command
        .args(["plan", program.to_str().unwrap(), "-q", "-o"])
        .arg(dir.path().join("out.csv"))
        .args(["--batch-sections", "2"])
        .env(nanofeed::emit::interrupt::TEST_RAISE_VAR, point);
    if ignore_sigint {
        // SAFETY: signal is async-signal-safe, as pre_exec requires.
        unsafe {
            command.pre_exec(|| {
                libc::signal(libc::SIGINT, libc::SIG_IGN);
                Ok(())
            });
        }
    }
    let out = command.output().unwrap();
    (dir, out)
}

/// How a run with the test hook ends: killed by SIGINT, or with an exit code.
#[cfg(unix)]
#[derive(Debug, PartialEq)]
enum End {
    KilledBySigint,
    Exit(i32),
}

/// Runs [`raised_at`] and asserts how it ends and what its directory holds afterwards.
#[cfg(unix)]
fn assert_run(point: &str, ignore_sigint: bool, want: End, want_entries: &[&str]) -> String {
    use std::os::unix::process::ExitStatusExt;
    let (dir, out) = raised_at(point, ignore_sigint);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    let end = match out.status.signal() {
        Some(libc::SIGINT) => End::KilledBySigint,
        _ => End::Exit(out.status.code().unwrap_or(-1)),
    };
    assert_eq!(end, want, "{point}: {err}");
    assert_eq!(crate::util::entries(dir.path()), want_entries, "{point}");
    err
}

/// Issue 34 item 5: a second signal (the one that ends the process at once, for a write that
/// blocks) while the streamed plan's temporary file exists. It exited 130 and left
/// `.out.csv.nanofeed-<pid>-*.tmp`; the handler now removes the temporary files before it
/// takes the default action.
#[cfg(unix)]
#[cfg_attr(
    not(debug_assertions),
    ignore = "the signal test hook is in debug builds only"
)]
#[test]
fn a_second_signal_while_streaming_ends_at_once_and_leaves_no_file() {
    assert_run("stream-open:2", false, End::KilledBySigint, &["zigzag.ngc"]);
}

/// One signal at the same moment: exit 2, the error, nothing on disk.
#[cfg(unix)]
#[cfg_attr(
    not(debug_assertions),
    ignore = "the signal test hook is in debug builds only"
)]
#[test]
fn one_signal_once_the_stream_opened_its_file_is_an_error_and_leaves_no_file() {
    let err = assert_run("stream-open", false, End::Exit(2), &["zigzag.ngc"]);
    assert!(err.contains("interrupted by a signal"), "{err}");
}

/// A signal while the directory probe's temporary file exists (before planning, before the
/// output phase): the process ends at once, as during planning, without leaving the probe's
/// file (it left it: no handler was installed yet).
#[cfg(unix)]
#[cfg_attr(
    not(debug_assertions),
    ignore = "the signal test hook is in debug builds only"
)]
#[test]
fn a_signal_during_the_output_probe_leaves_no_file() {
    assert_run("probe", false, End::KilledBySigint, &["zigzag.ngc"]);
}

/// A signal the parent ignores (`nohup`, a background job of a script) stays ignored: the run
/// completes.
#[cfg(unix)]
#[cfg_attr(
    not(debug_assertions),
    ignore = "the signal test hook is in debug builds only"
)]
#[test]
fn an_ignored_sigint_stays_ignored() {
    assert_run(
        "stream-open:2",
        true,
        End::Exit(0),
        &["out.csv", "zigzag.ngc"],
    );
}
