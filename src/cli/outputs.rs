//! The one check of a run's files, made by every subcommand that writes files before it does
//! any work: each output can be created where it is named, no output is one of the run's
//! inputs, and no two outputs are the same file.
//!
//! ```ignore
//! Files::new()
//!     .input("the setpoint file", named(&args.setpoints))
//!     .input("the stage file", args.stage.as_deref())
//!     .output("--trace", args.trace.as_deref())
//!     .output("--report", args.report.as_deref())
//!     .check()?;
//! ```
//!
//! Outputs that are replaced (absent paths, regular files, followed symlinks) are compared by
//! file identity ([`same_file`]: the same inode, or the same canonical directory and name), so
//! `./a.csv`, `d/../a.csv`, a hard link and a symlink to it all collide. Write-through targets
//! (`/dev/null`, FIFOs, `/dev/stdout`) are not replaced and may be shared.

use anyhow::{Context, Result, bail};
use nanofeed::emit::atomic::{AtomicFile, OutputKind, same_file};
use std::path::{Path, PathBuf};

/// The inputs and outputs of one run, by what they are called on the command line.
#[derive(Debug, Default)]
pub(crate) struct Files<'a> {
    /// (what it is, e.g. "the stage file"; path).
    inputs: Vec<(&'a str, &'a Path)>,
    /// (its flag, e.g. "--report"; path).
    outputs: Vec<(&'a str, &'a Path)>,
}

/// `path` as a file, `None` for `-` (stdin or stdout).
pub(crate) fn named(path: &str) -> Option<&Path> {
    (path != "-").then(|| Path::new(path))
}

impl<'a> Files<'a> {
    pub(crate) fn new() -> Files<'a> {
        Files::default()
    }

    /// A file the run reads (`None`: not given, or stdin).
    pub(crate) fn input(mut self, what: &'a str, path: Option<&'a Path>) -> Files<'a> {
        self.inputs.extend(path.map(|p| (what, p)));
        self
    }

    /// A file the run writes, named by its flag (`None`: not given, or stdout).
    pub(crate) fn output(mut self, flag: &'a str, path: Option<&'a Path>) -> Files<'a> {
        self.outputs.extend(path.map(|p| (flag, p)));
        self
    }

    /// Refuses an output that cannot be created, that is an input, or that another output
    /// names too.
    pub(crate) fn check(&self) -> Result<()> {
        // (flag, as given, the file that is replaced: a symlink's destination).
        let mut replaced: Vec<(&str, &Path, PathBuf)> = Vec::new();
        for &(flag, path) in &self.outputs {
            if let Some(resolved) = creatable(flag, path)? {
                replaced.push((flag, path, resolved));
            }
        }
        for (i, (flag, path, resolved)) in replaced.iter().enumerate() {
            for &(what, input) in &self.inputs {
                if same_file(resolved, input) {
                    let named = if *path == input {
                        String::new()
                    } else {
                        format!(" ({})", input.display())
                    };
                    bail!(
                        "{flag} {} is {what}{named}: refusing to overwrite it",
                        path.display()
                    );
                }
            }
            for (other_flag, other, other_resolved) in &replaced[..i] {
                if same_file(resolved, other_resolved) {
                    bail!(
                        "{other_flag} {} and {flag} {} name the same file: each output needs \
                         its own",
                        other.display(),
                        path.display()
                    );
                }
            }
        }
        Ok(())
    }
}

/// Checks that `path` can be written: the file that is replaced (a file is created beside it
/// and renamed onto it), `None` when it is written through (a device, a FIFO).
fn creatable(flag: &str, path: &Path) -> Result<Option<PathBuf>> {
    if path
        .as_os_str()
        .to_string_lossy()
        .ends_with(std::path::MAIN_SEPARATOR)
    {
        bail!(
            "{flag} {}: names a directory (it ends in {}), expected a file name",
            path.display(),
            std::path::MAIN_SEPARATOR
        );
    }
    let kind = OutputKind::of(path)
        .with_context(|| format!("{flag} {}: cannot write there", path.display()))?;
    match kind {
        OutputKind::Replace(resolved) => {
            // The probe fails now (missing or read-only directory), not after the work.
            let probe = AtomicFile::create(&resolved).with_context(|| {
                format!("{flag} {}: cannot create a file there", path.display())
            })?;
            nanofeed::emit::interrupt::test_point("probe");
            drop(probe);
            Ok(Some(resolved))
        }
        OutputKind::WriteThrough(_) => Ok(None),
    }
}
