//! The CSV reader of `check` (through the whole verifier): a report or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nanofeed::check::check_stream;
use nanofeed::stage::Stage;

fuzz_target!(|data: &[u8]| {
    let stage = Stage::builtin_default();
    let _ = check_stream("fuzz.csv", Box::new(data), &stage, None);
});
