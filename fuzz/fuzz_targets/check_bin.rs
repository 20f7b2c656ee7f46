//! The binary reader of `check`: the input follows a valid magic so that the fuzzer works on
//! the header fields and the frames, not on finding the magic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nanofeed::check::check_stream;
use nanofeed::emit::bin::MAGIC;
use nanofeed::stage::Stage;

fuzz_target!(|data: &[u8]| {
    let stage = Stage::builtin_default();
    let mut bytes = MAGIC.to_vec();
    bytes.extend_from_slice(data);
    let _ = check_stream("fuzz.bin", Box::new(bytes.as_slice()), &stage, None);
});
