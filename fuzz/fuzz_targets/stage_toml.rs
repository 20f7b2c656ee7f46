//! Stage TOML: a valid stage or a located error; a valid stage has usable limits.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nanofeed::stage::Stage;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(stage) = Stage::from_toml("fuzz.toml", text) {
        assert!(stage.period_s().is_finite() && stage.period_s() > 0.0);
        for axis in stage.axes.iter().flatten() {
            assert!(axis.travel[0] < axis.travel[1]);
            assert!(axis.velocity > 0.0 && axis.acceleration > 0.0);
        }
    }
});
