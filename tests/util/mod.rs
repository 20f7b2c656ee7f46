//! Shared helpers of the integration tests.

/// Proptest case count: `PROPTEST_CASES` when set (a release-mode soak), else the file's default.
pub(crate) fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A proptest configuration with [`cases`] cases whose failures are saved beside the test's
/// own file (`tests/NAME.proptest-regressions`): the test binary's root is `tests/tests.rs`,
/// so proptest's default (beside `lib.rs`/`main.rs`) would find no place for them.
pub(crate) fn proptest_config(default_cases: u32) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases: cases(default_cases),
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"),
        )),
        ..Default::default()
    }
}

/// Says on the terminal that a test skipped its work (its input is missing): written straight
/// to the process's stderr, past the test harness's capture of `print!`/`eprint!`, so that a
/// skip is never a silent pass.
pub(crate) fn skip(reason: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "SKIPPED: {reason}");
}

/// `../shared/corpus/` beside the repository (real CAM programs that may not be copied into
/// it), or the directory `NANOFEED_CORPUS` names. The tests that read it are `#[ignore = "needs
/// ../shared/corpus"]` (a clone has no corpus) and live in modules whose paths contain
/// `corpus::` (CI selects them with `--ignored corpus::`); run explicitly, they fail here when it
/// is absent instead of passing without testing anything.
pub(crate) fn corpus_dir() -> std::path::PathBuf {
    let dir = std::env::var_os("NANOFEED_CORPUS").map_or_else(
        || std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/corpus"),
        std::path::PathBuf::from,
    );
    assert!(
        dir.is_dir(),
        "this test needs the corpus of CAM programs at {} (../shared/corpus beside the \
         repository, or set NANOFEED_CORPUS)",
        dir.display()
    );
    dir
}

/// The names in `dir`, sorted (what an output test leaves behind).
pub(crate) fn entries(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A path as a command-line argument.
pub(crate) fn s(p: &std::path::Path) -> &str {
    p.to_str().unwrap()
}

/// Runs the `nanofeed` binary with `args` in the repository's root.
pub(crate) fn nanofeed(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_nanofeed"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap()
}

/// A process's stderr as text.
pub(crate) fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
