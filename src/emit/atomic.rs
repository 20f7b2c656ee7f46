//! Atomic file output: everything is written to a temporary file in the target's directory
//! (same file system, so the final rename is atomic) and renamed onto the target only by
//! [`AtomicFile::commit`]. Dropping an uncommitted `AtomicFile` (any error, an interruption)
//! deletes the temporary file: the target is either untouched or complete.

use std::fs::File;
use std::io;
use std::path::{Path, PathBuf};

/// An output file being written beside its target, renamed onto it by [`AtomicFile::commit`].
pub struct AtomicFile {
    target: PathBuf,
    temp: tempfile::NamedTempFile,
}

impl AtomicFile {
    /// Creates `.<name>.XXXXXX.tmp` beside `target`. Fails (before anything is written) when
    /// the directory is missing or not writable.
    pub fn create(target: &Path) -> io::Result<AtomicFile> {
        let dir = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let name = target
            .file_name()
            .ok_or_else(|| {
                io::Error::new(io::ErrorKind::InvalidInput, "output path names no file")
            })?
            .to_string_lossy()
            .into_owned();
        let temp = tempfile::Builder::new()
            .prefix(&format!(".{name}."))
            .suffix(".tmp")
            .tempfile_in(dir)?;
        Ok(AtomicFile {
            target: target.to_path_buf(),
            temp,
        })
    }

    /// The temporary file to write to.
    pub fn file(&mut self) -> &mut File {
        self.temp.as_file_mut()
    }

    /// Flushes to disk and renames onto the target.
    pub fn commit(self) -> io::Result<()> {
        let file = self.temp.as_file();
        file.sync_all()?;
        // Temporary files are created owner-only; a setpoint file is an ordinary file.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            file.set_permissions(std::fs::Permissions::from_mode(0o644))?;
        }
        self.temp.persist(&self.target).map_err(|e| e.error)?;
        Ok(())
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
}
