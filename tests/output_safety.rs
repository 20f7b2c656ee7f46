//! Output targets of `nanofeed plan`: devices and FIFOs are written through (never replaced),
//! symlinks are followed, colliding paths are refused before any work, all outputs are
//! committed together or none, and a signal in any output phase exits non-zero with nothing
//! at the targets.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");
/// A short line: plans in well under a second.
const LINE: &str = "G21 G90\nG0 X0.010 Y0.010\nG1 X0.030 Y0.020 F60\nM2\n";

fn plan(args: &[&str]) -> Output {
    Command::new(BIN)
        .arg("plan")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

fn program(dir: &Path) -> PathBuf {
    let p = dir.join("line.ngc");
    std::fs::write(&p, LINE).unwrap();
    p
}

use crate::util::{entries, s};

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[cfg(unix)]
#[test]
fn dev_null_is_written_through_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let out = plan(&[s(&program(dir.path())), "-o", "/dev/null", "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(meta.file_type().is_char_device(), "/dev/null was replaced");
}

#[cfg(unix)]
#[test]
fn a_fifo_receives_the_setpoints_and_stays_a_fifo() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    if !Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        crate::util::skip("mkfifo is not available");
        return;
    }
    let child = Command::new(BIN)
        .args(["plan", s(&program(dir.path())), "-o", s(&fifo), "--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut text = String::new();
    std::fs::File::open(&fifo)
        .unwrap()
        .read_to_string(&mut text)
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(text.starts_with("t,x,y,z\n") && text.lines().count() > 10);
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[cfg(unix)]
#[test]
fn a_symlink_is_followed_and_stays_a_link() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.csv");
    std::fs::write(&real, "old").unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink("real.csv", &link).unwrap();
    let out = plan(&[s(&program(dir.path())), "-o", s(&link), "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(&real)
            .unwrap()
            .starts_with("t,x,y,z\n")
    );
    assert_eq!(entries(dir.path()), ["line.ngc", "link.csv", "real.csv"]);
}

#[test]
fn a_directory_target_is_refused_before_planning() {
    let dir = tempfile::tempdir().unwrap();
    let out = plan(&[s(&program(dir.path())), "-o", s(dir.path())]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("is a directory"), "{}", stderr(&out));
}

#[test]
fn colliding_paths_are_refused_and_the_program_survives() {
    let dir = tempfile::tempdir().unwrap();
    let prog = program(dir.path());
    let out_csv = dir.path().join("out.csv");
    let spelled = format!("{}/./out.csv", s(dir.path()));
    let cases: [(Vec<&str>, &str); 4] = [
        (vec!["-o", s(&prog)], "is the input program"),
        (
            vec!["-o", s(&out_csv), "--report", s(&out_csv)],
            "name the same file",
        ),
        (
            vec!["-o", s(&out_csv), "--report", &spelled],
            "name the same file",
        ),
        (vec!["-o", s(&out_csv), "--rerun", s(&out_csv)], ""),
    ];
    for (extra, message) in cases {
        let mut args = vec![s(&prog)];
        args.extend(extra.iter().copied());
        let out = plan(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr(&out).contains(message), "{args:?}: {}", stderr(&out));
        assert_eq!(std::fs::read_to_string(&prog).unwrap(), LINE);
        assert_eq!(entries(dir.path()), ["line.ngc"], "{args:?}");
    }
}

#[test]
fn an_unwritable_report_leaves_no_setpoint_file() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.csv");
    let report = dir.path().join("missing/report.json");
    let out = plan(&[
        s(&program(dir.path())),
        "-o",
        s(&target),
        "--report",
        s(&report),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--report"), "{}", stderr(&out));
    assert_eq!(entries(dir.path()), ["line.ngc"]);
}

#[test]
fn report_and_setpoints_are_committed_together() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.csv");
    let report = dir.path().join("out.json");
    let out = plan(&[
        s(&program(dir.path())),
        "-o",
        s(&target),
        "--report",
        s(&report),
        "-q",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(entries(dir.path()), ["line.ngc", "out.csv", "out.json"]);
}

/// A signal while the report is being written (the process blocks opening a FIFO as its
/// report target until the test reads it) ends with exit 2 and no setpoint file: the defect of
/// issue 12 exited 0 with the setpoints committed.
#[cfg(unix)]
#[test]
fn sigint_during_the_report_phase_commits_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("report.fifo");
    if !Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        crate::util::skip("mkfifo is not available");
        return;
    }
    let target = dir.path().join("out.csv");
    let child = Command::new(BIN)
        .args([
            "plan",
            s(&program(dir.path())),
            "-o",
            s(&target),
            "--report",
            s(&fifo),
        ])
        .args(["--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The setpoints are written (to a temporary file) before the report is opened; the empty
    // probe of the directory before planning does not count.
    let started = Instant::now();
    let written = |e: std::fs::DirEntry| {
        e.file_name().to_string_lossy().ends_with(".tmp") && e.metadata().is_ok_and(|m| m.len() > 0)
    };
    while !std::fs::read_dir(dir.path())
        .unwrap()
        .any(|e| written(e.unwrap()))
    {
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "no temporary file"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(300));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let mut report = String::new();
    std::fs::File::open(&fifo)
        .unwrap()
        .read_to_string(&mut report)
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("interrupted"), "{}", stderr(&out));
    assert_eq!(entries(dir.path()), ["line.ngc", "report.fifo"]);
}

/// A SIGKILLed run leaves a clearly named temporary file; the next run for the same target
/// removes it.
#[cfg(target_os = "linux")]
#[test]
fn stale_temporary_files_of_killed_runs_are_cleaned() {
    let dir = tempfile::tempdir().unwrap();
    let dwell = dir.path().join("dwell.ngc");
    std::fs::write(&dwell, "G21 G90\nG1 X0.020 Y0.020 F60\nG4 P3000\nM2\n").unwrap();
    let target = dir.path().join("out.csv");
    let mut child = Command::new(BIN)
        .args(["plan", s(&dwell), "-o", s(&target), "--quiet"])
        .spawn()
        .unwrap();
    let started = Instant::now();
    let temp = loop {
        if let Some(t) = entries(dir.path())
            .into_iter()
            .find(|e| e.ends_with(".tmp"))
        {
            break t;
        }
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "no temporary file"
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        temp.starts_with(&format!(".out.csv.nanofeed-{}-", child.id())),
        "{temp}"
    );
    std::fs::write(&dwell, LINE).unwrap();
    let out = plan(&[s(&dwell), "-o", s(&target), "--quiet"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(entries(dir.path()), ["dwell.ngc", "out.csv"]);
}

/// Every subcommand that writes files: its input roles (the positional one first), its output
/// flags and the other arguments it needs to run. A new subcommand with file outputs gets a row
/// here.
type Writer = (
    &'static str,
    &'static [&'static str],
    &'static [&'static str],
    &'static [&'static str],
);
const WRITERS: &[Writer] = &[
    (
        "plan",
        &["program", "--stage"],
        &["-o", "--report", "--rerun"],
        &[],
    ),
    (
        "simulate",
        &["setpoints", "--stage", "--program"],
        &["--trace", "--report", "--rerun"],
        &[],
    ),
    (
        "tune",
        &["program", "--stage"],
        &["-o", "--report", "--plot"],
        &["--max-contour-error", "1"],
    ),
];

/// A path spelled so that it is the same file as `target` without being the same string.
#[derive(Debug, Clone, Copy)]
enum Spelling {
    Plain,
    DotDir,
    UpAndBack,
    Symlink,
    HardLink,
}

/// A second name for `target` in `dir` (creating the link or the subdirectory it needs).
fn spell(dir: &Path, target: &Path, how: Spelling) -> PathBuf {
    let name = target.file_name().unwrap().to_str().unwrap();
    match how {
        Spelling::Plain => target.to_path_buf(),
        Spelling::DotDir => dir.join(".").join(name),
        Spelling::UpAndBack => {
            std::fs::create_dir_all(dir.join("sub")).unwrap();
            dir.join("sub").join("..").join(name)
        }
        Spelling::Symlink => {
            let link = dir.join(format!("link-{name}"));
            #[cfg(unix)]
            std::os::unix::fs::symlink(target, &link).unwrap();
            link
        }
        Spelling::HardLink => {
            let link = dir.join(format!("hard-{name}"));
            if target.exists() {
                std::fs::hard_link(target, &link).unwrap();
                link
            } else {
                target.to_path_buf()
            }
        }
    }
}

/// The inputs of one subcommand, written into `dir`: role → file.
fn write_inputs(dir: &Path) -> Vec<(&'static str, PathBuf, Vec<u8>)> {
    let stage = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/programs/stage-servo.toml"
    ))
    .unwrap();
    // Two samples at the stage's 20 kHz: a setpoint file `simulate` runs.
    let setpoints = b"t,x,y,z\n0,10,10,0\n0.00005,10,10,0\n".to_vec();
    let files = [
        ("program", "line.ngc", LINE.as_bytes().to_vec()),
        ("--program", "prog.ngc", LINE.as_bytes().to_vec()),
        ("--stage", "stage.toml", stage),
        ("setpoints", "sp.csv", setpoints),
    ];
    files
        .into_iter()
        .map(|(role, name, bytes)| {
            let path = dir.join(name);
            std::fs::write(&path, &bytes).unwrap();
            (role, path, bytes)
        })
        .collect()
}

proptest::proptest! {
    #![proptest_config(crate::util::proptest_config(24))]

    /// For any output flag of any subcommand, an output that is one of the inputs or another
    /// output (however spelled) is refused before any work: exit 2, the inputs unchanged,
    /// nothing created.
    #[test]
    fn an_output_colliding_with_an_input_or_an_output_is_refused(
        writer in 0..WRITERS.len(),
        flag in 0usize..3,
        victim in 0usize..6,
        how in proptest::sample::select(vec![
            Spelling::Plain, Spelling::DotDir, Spelling::UpAndBack, Spelling::Symlink,
            Spelling::HardLink,
        ]),
    ) {
        let (command, input_roles, output_flags, needed) = WRITERS[writer];
        // Without the feature --rerun is refused before anything else: nothing to test.
        let flags: Vec<&str> = output_flags
            .iter()
            .copied()
            .filter(|f| cfg!(feature = "rerun") || *f != "--rerun")
            .collect();
        let flag = flags[flag % flags.len()];
        let dir = tempfile::tempdir().unwrap();
        let inputs = write_inputs(dir.path());
        let role_file = |role: &str| inputs.iter().find(|(r, ..)| *r == role).unwrap().1.clone();
        let mut args: Vec<String> = vec![command.into()];
        args.extend(needed.iter().map(|a| a.to_string()));
        for role in input_roles.iter() {
            if !role.starts_with('-') {
                args.push(s(&role_file(role)).into());
            } else {
                args.extend([role.to_string(), s(&role_file(role)).into()]);
            }
        }
        // The victim: one of the inputs, or another output flag writing a fresh file.
        let others: Vec<&str> = flags.iter().copied().filter(|f| *f != flag).collect();
        let victims = input_roles.len() + others.len();
        let victim = victim % victims;
        let (target, expected) = if victim < input_roles.len() {
            (role_file(input_roles[victim]), "refusing to overwrite")
        } else {
            let other = others[victim - input_roles.len()];
            let fresh = dir.path().join("out.dat");
            args.extend([other.to_string(), s(&fresh).into()]);
            (fresh, "name the same file")
        };
        let spelled = spell(dir.path(), &target, how);
        args.extend([flag.to_string(), s(&spelled).into()]);
        let before = entries(dir.path());
        let out = Command::new(BIN).args(&args).stdin(Stdio::null()).output().unwrap();
        proptest::prop_assert_eq!(out.status.code(), Some(2), "{:?}: {}", args, stderr(&out));
        proptest::prop_assert!(stderr(&out).contains(expected), "{:?}: {}", args, stderr(&out));
        for (_, path, bytes) in &inputs {
            proptest::prop_assert_eq!(&std::fs::read(path).unwrap(), bytes, "{:?}", args);
        }
        proptest::prop_assert_eq!(entries(dir.path()), before, "{:?}", args);
    }
}

#[test]
fn simulate_refuses_a_directory_output_before_simulating() {
    let dir = tempfile::tempdir().unwrap();
    let inputs = write_inputs(dir.path());
    let setpoints = s(&inputs[3].1).to_string();
    let missing = format!("{}/nowhere/", s(dir.path()));
    let file_as_dir = format!("{setpoints}/");
    for target in [s(dir.path()), missing.as_str(), file_as_dir.as_str()] {
        let out = Command::new(BIN)
            .args(["simulate", &setpoints, "--trace", target])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{target}");
        assert!(
            stderr(&out).contains("--trace"),
            "{target}: {}",
            stderr(&out)
        );
        // Refused before the simulation: no summary was printed.
        assert!(
            !stderr(&out).contains("samples,"),
            "{target}: {}",
            stderr(&out)
        );
    }
    assert_eq!(
        entries(dir.path()),
        ["line.ngc", "prog.ngc", "sp.csv", "stage.toml"]
    );
}
