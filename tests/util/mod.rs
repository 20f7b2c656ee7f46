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
