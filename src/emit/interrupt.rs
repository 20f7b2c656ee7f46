//! SIGINT / SIGTERM / SIGHUP while outputs are written: the first signal sets a flag instead of
//! killing the process; the emission loop checks it once per row and stops with
//! [`super::EmitError::Interrupted`], and the caller checks it again after every later phase
//! (recording, report) and right before and after committing its outputs, so a signal at any
//! point of the output phase ends the run with an error and the uncommitted temporary files are
//! removed as the error unwinds. A second signal takes the default action at once (for a write
//! blocked on a FIFO nobody reads); the temporary files it leaves are clearly named and removed
//! by the next run (see [`super::atomic`]).
//!
//! Installed only for the output phase, so a signal during parsing or planning (when nothing is
//! on disk yet) still ends the process at once. Once installed, the handlers stay for the life
//! of the process: every caller must keep checking [`interrupted`] until it exits.

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// The signals that ask the process to stop.
const SIGNALS: [i32; 3] = [
    signal_hook::consts::SIGINT,
    signal_hook::consts::SIGTERM,
    signal_hook::consts::SIGHUP,
];

/// Registers the handlers (once per process) and returns the flag they set.
pub fn install() -> std::io::Result<Arc<AtomicBool>> {
    if let Some(flag) = FLAG.get() {
        return Ok(flag.clone());
    }
    let flag = Arc::new(AtomicBool::new(false));
    for signal in SIGNALS {
        // Registered first, so it sees the flag as the previous signal left it: the second
        // signal terminates.
        signal_hook::flag::register_conditional_default(signal, flag.clone())?;
        signal_hook::flag::register(signal, flag.clone())?;
    }
    Ok(FLAG.get_or_init(|| flag).clone())
}

/// True once a signal arrived after [`install`].
pub fn interrupted() -> bool {
    FLAG.get().is_some_and(|f| f.load(Ordering::Relaxed))
}
