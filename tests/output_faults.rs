//! Output faults of `nanofeed plan` on real file systems: a full disk (a small tmpfs) while
//! the setpoints or the report are written, and a read-only directory. Each ends with exit 2,
//! an error naming the cause, and nothing at the targets (no temporary file either). Mounting
//! needs root (CAP_SYS_ADMIN); without it the tmpfs cases are skipped with a printed line.

use crate::util::{entries, s, skip};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_nanofeed");
/// A short line: 886 samples at the built-in 20 kHz (about 47 kB of CSV, 28 kB binary).
const LINE: &str = "G21 G90\nG0 X0.010 Y0.010\nG1 X0.030 Y0.020 F60\nM2\n";
/// tmpfs allocates whole pages.
const PAGE: u64 = 4096;

fn plan(program: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .arg("plan")
        .arg(program)
        .args(args)
        .arg("-q")
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A tmpfs mounted for one test, unmounted when dropped.
struct Tmpfs {
    dir: tempfile::TempDir,
}

impl Tmpfs {
    /// `None` (after a printed skip) where mounting is not allowed.
    fn mount(test: &str, options: &str) -> Option<Tmpfs> {
        let dir = tempfile::tempdir().unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", options, "tmpfs"])
            .arg(dir.path())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|st| st.success());
        if !ok {
            skip(&format!("{test}: cannot mount a tmpfs here (needs root)"));
            return None;
        }
        Some(Tmpfs { dir })
    }
    fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

fn program(dir: &Path) -> PathBuf {
    let p = dir.join("line.ngc");
    std::fs::write(&p, LINE).unwrap();
    p
}

fn size(p: &Path) -> u64 {
    std::fs::metadata(p).unwrap().len()
}

#[test]
fn a_full_disk_while_writing_setpoints_leaves_nothing() {
    let scratch = tempfile::tempdir().unwrap();
    let line = program(scratch.path());
    let whole = scratch.path().join("whole.csv");
    assert_eq!(plan(&line, &["-o", s(&whole)]).status.code(), Some(0));
    // Room for a quarter of the file.
    let pages = (size(&whole) / 4).div_ceil(PAGE);
    let Some(fs) = Tmpfs::mount("disk full (setpoints)", &format!("size={}", pages * PAGE)) else {
        return;
    };
    let out = plan(&line, &["-o", s(&fs.path().join("out.csv"))]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("No space left on device"),
        "{}",
        stderr(&out)
    );
    assert!(entries(fs.path()).is_empty(), "{:?}", entries(fs.path()));
}

#[test]
fn a_full_disk_while_writing_the_report_commits_no_setpoints() {
    let scratch = tempfile::tempdir().unwrap();
    let line = program(scratch.path());
    let (bin, report) = (scratch.path().join("o.bin"), scratch.path().join("r.json"));
    let args = ["-o", s(&bin), "--format", "bin", "--report", s(&report)];
    assert_eq!(plan(&line, &args).status.code(), Some(0));
    // The setpoints fit, the report (more than a page) does not.
    assert!(size(&report) > PAGE, "report of {} bytes", size(&report));
    let pages = size(&bin).div_ceil(PAGE) + 1;
    let Some(fs) = Tmpfs::mount("disk full (report)", &format!("size={}", pages * PAGE)) else {
        return;
    };
    let (bin, report) = (fs.path().join("o.bin"), fs.path().join("r.json"));
    let out = plan(
        &line,
        &["-o", s(&bin), "--format", "bin", "--report", s(&report)],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("No space left on device") && err.contains("r.json"),
        "{err}"
    );
    assert!(entries(fs.path()).is_empty(), "{:?}", entries(fs.path()));
}

#[test]
fn a_read_only_directory_is_an_error_and_stays_empty() {
    let scratch = tempfile::tempdir().unwrap();
    let line = program(scratch.path());
    let Some(fs) = Tmpfs::mount("read-only directory", "ro,size=64k") else {
        return;
    };
    let out = plan(&line, &["-o", s(&fs.path().join("out.csv"))]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("cannot create a file there") && err.contains("Read-only file system"),
        "{err}"
    );
    assert!(entries(fs.path()).is_empty());
}
