//! Output files that are complete or absent.
//!
//! An output path is classified first ([`OutputKind::of`]):
//! - an absent path or a regular file is replaced atomically: everything is written to a
//!   temporary file in the target's directory (same file system, so the final rename is
//!   atomic) and renamed onto the target only by [`AtomicFile::commit`]; dropping an
//!   uncommitted `AtomicFile` (any error, an interruption) deletes the temporary file;
//! - a character device (`/dev/null`, a tty), a FIFO and the stdout-like names
//!   (`/dev/stdout`, `/dev/stderr`, `/dev/fd/N`, `/proc/self/fd/N`) are written through: they
//!   are opened for writing as they are, never replaced;
//! - a symlink is followed: the file it points to is what is classified and replaced (the link
//!   stays a link); a dangling link creates the file it names when that file's directory
//!   exists, else it is refused; directories, block devices and sockets are refused.
//!
//! Temporary files are named `.<target name>.nanofeed-<pid>-XXXXXX.tmp`. A process killed by
//! SIGKILL cannot remove its own; the next [`AtomicFile::create`] for the same target removes
//! those of processes that no longer run (Linux, where `/proc/<pid>` tells).

use std::fs::{File, OpenOptions};
use std::io;
use std::path::{Path, PathBuf};

/// The marker between the target's name and the pid in a temporary file's name.
const TEMP_MARKER: &str = ".nanofeed-";
/// The suffix of every temporary output file.
const TEMP_SUFFIX: &str = ".tmp";

/// How an output path is written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OutputKind {
    /// Absent or a regular file: written beside it and renamed onto this path (a followed
    /// symlink's destination).
    Replace(PathBuf),
    /// A device, a FIFO or a stdout-like name: opened and written as it is.
    WriteThrough(PathBuf),
}

impl OutputKind {
    /// Classifies `target`, or says why it cannot be an output.
    pub fn of(target: &Path) -> io::Result<OutputKind> {
        if is_stdout_like(target) {
            return Ok(OutputKind::WriteThrough(target.to_path_buf()));
        }
        let meta = match std::fs::symlink_metadata(target) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                return Ok(OutputKind::Replace(target.to_path_buf()));
            }
            Err(e) => return Err(e),
            Ok(m) => m,
        };
        if meta.file_type().is_symlink() {
            return match std::fs::canonicalize(target) {
                Ok(resolved) => OutputKind::of_existing(&resolved, &std::fs::metadata(&resolved)?),
                Err(_) => dangling_destination(target).map(OutputKind::Replace),
            };
        }
        OutputKind::of_existing(target, &meta)
    }

    fn of_existing(path: &Path, meta: &std::fs::Metadata) -> io::Result<OutputKind> {
        let ft = meta.file_type();
        if ft.is_file() {
            return Ok(OutputKind::Replace(path.to_path_buf()));
        }
        if ft.is_dir() {
            return Err(io::Error::new(
                io::ErrorKind::IsADirectory,
                "is a directory",
            ));
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            if ft.is_char_device() || ft.is_fifo() {
                return Ok(OutputKind::WriteThrough(path.to_path_buf()));
            }
        }
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "not a regular file, a character device or a FIFO (block devices and sockets \
             are refused)",
        ))
    }

    /// True for paths that are replaced (and so must not collide with another file).
    pub fn is_replaced(&self) -> bool {
        matches!(self, OutputKind::Replace(_))
    }
}

/// The file a dangling symlink names, when its directory exists (the file is then created
/// there); a link into a missing directory, or a chain of dangling links, is refused.
fn dangling_destination(link: &Path) -> io::Result<PathBuf> {
    let dest = std::fs::read_link(link)?;
    let dest = directory_of(link).join(dest);
    let dir = std::fs::canonicalize(directory_of(&dest)).map_err(|e| {
        io::Error::new(e.kind(), format!("a symlink into a missing directory: {e}"))
    })?;
    let name = dest.file_name().ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, "a symlink that names no file")
    })?;
    let resolved = dir.join(name);
    if std::fs::symlink_metadata(&resolved).is_ok() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "a chain of symlinks that ends nowhere",
        ));
    }
    Ok(resolved)
}

/// `/dev/stdout`, `/dev/stderr`, `/dev/fd/N`, `/proc/self/fd/N`: names of already-open
/// descriptors, written through whatever they are.
fn is_stdout_like(path: &Path) -> bool {
    let s = path.to_string_lossy();
    matches!(s.as_ref(), "/dev/stdout" | "/dev/stderr")
        || ["/dev/fd/", "/proc/self/fd/"]
            .iter()
            .any(|p| s.strip_prefix(p).is_some_and(|n| n.parse::<u32>().is_ok()))
}

/// An output being written: a temporary file to be renamed, or a write-through target.
pub enum Output {
    /// A temporary file renamed over the target on commit.
    Atomic(AtomicFile),
    /// A device, a FIFO or a stdout-like target, written as it is.
    Through(File),
}

impl Output {
    /// Opens `target` as [`OutputKind::of`] classifies it.
    pub fn open(target: &Path) -> io::Result<Output> {
        match OutputKind::of(target)? {
            OutputKind::Replace(path) => Ok(Output::Atomic(AtomicFile::create(&path)?)),
            OutputKind::WriteThrough(path) => {
                Ok(Output::Through(OpenOptions::new().write(true).open(path)?))
            }
        }
    }

    /// The file to write to.
    pub fn file(&mut self) -> &mut File {
        match self {
            Output::Atomic(a) => a.file(),
            Output::Through(f) => f,
        }
    }

    /// Flushes a temporary file to disk (the step that can fail for lack of space) without
    /// renaming it yet.
    pub fn sync(&mut self) -> io::Result<()> {
        match self {
            Output::Atomic(a) => a.sync(),
            Output::Through(_) => Ok(()),
        }
    }

    /// Renames a temporary file onto its target; nothing to do for a write-through target.
    pub fn commit(self) -> io::Result<()> {
        match self {
            Output::Atomic(a) => a.commit(),
            Output::Through(_) => Ok(()),
        }
    }
}

/// A temporary file beside its target, renamed onto it by [`AtomicFile::commit`].
pub struct AtomicFile {
    target: PathBuf,
    /// Declared before `registered`: dropped (the file removed) before the name is
    /// unregistered.
    temp: tempfile::NamedTempFile,
    registered: super::interrupt::Registered,
}

impl AtomicFile {
    /// Creates `.<name>.nanofeed-<pid>-XXXXXX.tmp` beside `target` (after removing stale ones
    /// of dead processes). Fails, before anything is written, when the directory is missing or
    /// not writable.
    ///
    /// Installs the signal handlers first ([`super::interrupt::install_cleanup`]) and registers
    /// the name before the file exists, so a signal at any moment removes it.
    pub fn create(target: &Path) -> io::Result<AtomicFile> {
        let dir = directory_of(target);
        let name = target
            .file_name()
            .ok_or_else(|| {
                io::Error::new(io::ErrorKind::InvalidInput, "output path names no file")
            })?
            .to_string_lossy()
            .into_owned();
        remove_stale_temporaries(dir, &name);
        super::interrupt::install_cleanup()?;
        let mut registered = None;
        let temp = tempfile::Builder::new()
            .prefix(&format!(".{name}{TEMP_MARKER}{}-", std::process::id()))
            .suffix(TEMP_SUFFIX)
            .make_in(dir, |path| {
                let guard = super::interrupt::Registered::new(path);
                let file = create_new_private(path)?;
                registered = Some(guard);
                Ok(file)
            })?;
        Ok(AtomicFile {
            target: target.to_path_buf(),
            temp,
            registered: registered.expect("make_in returns the file its closure created"),
        })
    }

    /// The temporary file to write to.
    pub fn file(&mut self) -> &mut File {
        self.temp.as_file_mut()
    }

    /// Path of the temporary file (for diagnostics and tests).
    pub fn temp_path(&self) -> &Path {
        self.temp.path()
    }

    /// Flushes the data to disk and makes the file an ordinary 0644 one (temporary files are
    /// created owner-only).
    pub fn sync(&mut self) -> io::Result<()> {
        let file = self.temp.as_file();
        file.sync_all()?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            file.set_permissions(std::fs::Permissions::from_mode(0o644))?;
        }
        Ok(())
    }

    /// Flushes to disk and renames onto the target.
    pub fn commit(mut self) -> io::Result<()> {
        self.sync()?;
        let AtomicFile {
            target,
            temp,
            registered,
        } = self;
        temp.persist(&target).map_err(|e| e.error)?;
        // Renamed: a signal from now on has nothing to remove.
        drop(registered);
        Ok(())
    }
}

/// Creates `path` (which must not exist) for reading and writing, owner-only, as `tempfile`
/// creates its files.
fn create_new_private(path: &Path) -> io::Result<File> {
    let mut options = OpenOptions::new();
    options.read(true).write(true).create_new(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.mode(0o600);
    }
    options.open(path)
}

fn directory_of(target: &Path) -> &Path {
    match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Removes `.<name>.nanofeed-<pid>-*.tmp` in `dir` whose process is gone. Best effort: any
/// error leaves the file (it is clearly named).
fn remove_stale_temporaries(dir: &Path, name: &str) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let prefix = format!(".{name}{TEMP_MARKER}");
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(rest) = file_name.to_str().and_then(|n| n.strip_prefix(&prefix)) else {
            continue;
        };
        let Some(pid) = rest
            .strip_suffix(TEMP_SUFFIX)
            .and_then(|r| r.split_once('-'))
            .and_then(|(pid, _)| pid.parse::<u32>().ok())
        else {
            continue;
        };
        if !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// True when `a` and `b` name the same file, existing (same device and inode) or not (same
/// canonical directory and name).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) {
        use std::os::unix::fs::MetadataExt;
        return ma.dev() == mb.dev() && ma.ino() == mb.ino();
    }
    let canonical = |p: &Path| -> Option<PathBuf> {
        if let Ok(c) = std::fs::canonicalize(p) {
            return Some(c);
        }
        Some(
            std::fs::canonicalize(directory_of(p))
                .ok()?
                .join(p.file_name()?),
        )
    };
    match (canonical(a), canonical(b)) {
        (Some(ca), Some(cb)) => ca == cb,
        _ => a == b,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn committed_file_appears_dropped_one_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.csv");
        let mut a = AtomicFile::create(&target).unwrap();
        a.file().write_all(b"t,x,y,z\n").unwrap();
        assert!(!target.exists());
        a.commit().unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"t,x,y,z\n");

        let mut b = AtomicFile::create(&target).unwrap();
        b.file().write_all(b"partial").unwrap();
        drop(b);
        assert_eq!(std::fs::read(&target).unwrap(), b"t,x,y,z\n");
        let entries = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(entries, 1, "temporary file left behind");
    }

    #[test]
    fn missing_directory_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        assert!(AtomicFile::create(&dir.path().join("nope/out.csv")).is_err());
    }

    #[test]
    fn temporaries_are_named_after_the_target_and_the_process() {
        let dir = tempfile::tempdir().unwrap();
        let a = AtomicFile::create(&dir.path().join("out.csv")).unwrap();
        let name = a
            .temp_path()
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let want = format!(".out.csv.nanofeed-{}-", std::process::id());
        assert!(name.starts_with(&want) && name.ends_with(".tmp"), "{name}");
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        // Pids above the kernel's pid_max (at most 2²²) never run.
        let stale = dir.path().join(".out.csv.nanofeed-99999999-abcdef.tmp");
        let other = dir.path().join(".other.csv.nanofeed-99999999-abcdef.tmp");
        let live = dir.path().join(format!(
            ".out.csv.nanofeed-{}-abcdef.tmp",
            std::process::id()
        ));
        for p in [&stale, &other, &live] {
            std::fs::write(p, b"x").unwrap();
        }
        drop(AtomicFile::create(&dir.path().join("out.csv")).unwrap());
        assert!(!stale.exists() || !Path::new("/proc/self").exists());
        assert!(
            other.exists(),
            "another target's temporary file was removed"
        );
        assert!(
            live.exists(),
            "a running process's temporary file was removed"
        );
    }

    #[cfg(unix)]
    #[test]
    fn kinds_of_targets() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("f.csv");
        std::fs::write(&file, b"old").unwrap();
        assert_eq!(
            OutputKind::of(&file).unwrap(),
            OutputKind::Replace(file.clone())
        );
        let absent = dir.path().join("new.csv");
        assert_eq!(
            OutputKind::of(&absent).unwrap(),
            OutputKind::Replace(absent)
        );
        assert_eq!(
            OutputKind::of(Path::new("/dev/null")).unwrap(),
            OutputKind::WriteThrough("/dev/null".into())
        );
        assert!(
            !OutputKind::of(Path::new("/dev/stdout"))
                .unwrap()
                .is_replaced()
        );
        assert!(OutputKind::of(dir.path()).is_err());
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink(&file, &link).unwrap();
        let resolved = std::fs::canonicalize(&file).unwrap();
        assert_eq!(
            OutputKind::of(&link).unwrap(),
            OutputKind::Replace(resolved)
        );
        let dangling = dir.path().join("dangling.csv");
        std::os::unix::fs::symlink(dir.path().join("nowhere/x"), &dangling).unwrap();
        assert!(OutputKind::of(&dangling).is_err());
        let to_new = dir.path().join("to_new.csv");
        std::os::unix::fs::symlink("new_dest.csv", &to_new).unwrap();
        let want = std::fs::canonicalize(dir.path())
            .unwrap()
            .join("new_dest.csv");
        assert_eq!(OutputKind::of(&to_new).unwrap(), OutputKind::Replace(want));
        let to_dir = dir.path().join("to_dir");
        std::os::unix::fs::symlink(dir.path(), &to_dir).unwrap();
        assert!(OutputKind::of(&to_dir).is_err());
    }

    #[test]
    fn same_file_sees_through_spellings() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.ngc");
        std::fs::write(&a, b"G0 X1").unwrap();
        let spelled = dir.path().join(".").join("a.ngc");
        assert!(same_file(&a, &spelled));
        assert!(!same_file(&a, &dir.path().join("b.ngc")));
        let absent = dir.path().join("c.csv");
        assert!(same_file(&absent, &dir.path().join("./c.csv")));
    }
}
