//! The shared corpus of real CAM output (`../shared/corpus/` beside the repository):
//! every file parses, or fails with a located error for a feature we do not support. Ignored
//! by default (a clone has no corpus); run with `--ignored corpus::`, it fails without one.

use nanofeed::program::{ParseOptions, parse_program};
use std::path::PathBuf;

/// Messages that name a deliberately unsupported feature, or a code LinuxCNC rejects too
/// (`tests/gcode_corpus.rs` checks that against rs274).
const UNSUPPORTED: &[&str] = &["is not supported", "are not supported", "unknown M code"];

use crate::util::corpus_dir;

#[test]
#[ignore = "needs ../shared/corpus"]
fn corpus_parses_or_names_the_unsupported_feature() {
    let dir = corpus_dir();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != "README.md"))
        .collect();
    files.sort();
    let mut parsed = 0;
    for path in &files {
        let name = path.display().to_string();
        let bytes = std::fs::read(path).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        match parse_program(&name, &text, &ParseOptions::default()) {
            Ok(p) => {
                parsed += 1;
                let tp = &p.toolpath;
                assert!(tp.length() > 0.0, "{name}: empty path");
                assert!(p.blocks > 0, "{name}");
                eprintln!(
                    "{name}: {} blocks, {} segments, {:.1} um, {} rest points, {} warnings",
                    p.blocks,
                    tp.segments.len(),
                    tp.length(),
                    tp.rest_points.len(),
                    p.warnings.len()
                );
            }
            Err(d) => {
                assert!(
                    UNSUPPORTED.iter().any(|m| d.message.contains(m)),
                    "{name}: failed for a reason other than an unsupported feature:\n{d}"
                );
                assert!(d.location.line >= 1);
            }
        }
    }
    // The corpus is chosen to be readable: most of it must parse.
    assert!(
        parsed * 2 > files.len(),
        "only {parsed} of {} parsed",
        files.len()
    );
}
