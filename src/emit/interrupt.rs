//! SIGINT / SIGTERM / SIGHUP and the temporary output files ([`super::atomic`]).
//!
//! One handler per signal, installed before the first temporary file is created
//! ([`install_cleanup`], called by [`super::atomic::AtomicFile::create`]) and kept for the life
//! of the process. It acts in one of two modes:
//! - before the output phase (parsing, planning; `plan`'s directory probe), and for a second
//!   signal in the output phase (for a write blocked on a FIFO nobody reads): it removes every
//!   registered temporary file, then takes the signal's default action (the process ends at
//!   once, killed by the signal: exit status 128 + signal number in a shell);
//! - in the output phase ([`install`]), the first signal only sets a flag: the emission loop
//!   checks it once per row and stops with [`super::EmitError::Interrupted`], the planner
//!   before each scan of a section's search, and the caller after every later phase (recording, report) and
//!   right before and after committing its outputs, so the run ends with an error (exit 2)
//!   and its temporary files are removed as the error unwinds.
//!
//! So no moment of a run leaves a temporary file behind: every temporary file is registered
//! (under its name, before it is created) until it is renamed or removed, and both ways out of
//! a signal remove it. Only SIGKILL (or a crash) can leave one; the next run for the same
//! target removes it ([`super::atomic`]).
//!
//! A signal the process was started with ignored (`nohup`, a background job of a
//! non-interactive shell) stays ignored.
//!
//! The handler is async-signal-safe: it reads atomics and calls `unlink(2)` on C strings
//! prepared before their file existed. A registered name is never freed (a handler running on
//! another thread may be reading it): a few hundred bytes per output file of a run.

use std::ffi::{CString, c_char};
use std::path::Path;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicPtr, Ordering};

/// Set by the first signal of the output phase.
static FLAG: AtomicBool = AtomicBool::new(false);
/// True in the output phase ([`install`]): the first signal sets [`FLAG`] instead of ending
/// the process.
static DEFERRED: AtomicBool = AtomicBool::new(false);
/// The outcome of installing the handlers (once per process).
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();

/// Temporary files that exist, or are about to, and are removed by a terminating signal.
/// More than any run opens at once (setpoints, report, recording, a probe).
const TEMPORARY_SLOTS: usize = 64;
static TEMPORARIES: [AtomicPtr<c_char>; TEMPORARY_SLOTS] =
    [const { AtomicPtr::new(std::ptr::null_mut()) }; TEMPORARY_SLOTS];

/// The signals that ask the process to stop.
const SIGNALS: [i32; 3] = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];

/// Installs the handlers (once per process) in the mode that removes the registered temporary
/// files and ends the process at once.
pub fn install_cleanup() -> std::io::Result<()> {
    INSTALLED
        .get_or_init(|| register_handlers().map_err(|e| e.to_string()))
        .clone()
        .map_err(std::io::Error::other)
}

/// Enters the output phase (installing the handlers if needed) and returns the flag the first
/// signal sets from now on. Every caller must keep checking [`interrupted`] until it exits.
pub fn install() -> std::io::Result<&'static AtomicBool> {
    install_cleanup()?;
    DEFERRED.store(true, Ordering::SeqCst);
    Ok(&FLAG)
}

/// True once a signal arrived in the output phase.
pub fn interrupted() -> bool {
    FLAG.load(Ordering::Relaxed)
}

fn register_handlers() -> std::io::Result<()> {
    for signal in SIGNALS {
        if is_ignored(signal)? {
            continue;
        }
        // SAFETY: the action is async-signal-safe (atomics, unlink, and signal-hook's
        // emulation of the default action, which is documented as such).
        unsafe { signal_hook::low_level::register(signal, move || on_signal(signal)) }?;
    }
    Ok(())
}

/// Whether `signal`'s disposition is SIG_IGN (inherited from the parent).
fn is_ignored(signal: i32) -> std::io::Result<bool> {
    // SAFETY: a null new action only reads the current one into `old`, a plain C struct.
    unsafe {
        let mut old: libc::sigaction = std::mem::zeroed();
        if libc::sigaction(signal, std::ptr::null(), &mut old) != 0 {
            return Err(std::io::Error::last_os_error());
        }
        Ok(old.sa_sigaction == libc::SIG_IGN)
    }
}

/// The signal handler's action.
fn on_signal(signal: i32) {
    if DEFERRED.load(Ordering::SeqCst) && !FLAG.swap(true, Ordering::SeqCst) {
        return;
    }
    remove_temporaries();
    // Falls back on abort when the signal is unknown; the three here are not.
    let _ = signal_hook::low_level::emulate_default_handler(signal);
}

/// Async-signal-safe: `unlink` of every registered name (a name already renamed or removed
/// fails harmlessly: only this process creates names with its pid).
fn remove_temporaries() {
    for slot in &TEMPORARIES {
        let name = slot.load(Ordering::SeqCst);
        if !name.is_null() {
            // SAFETY: a registered name is a NUL-terminated string that is never freed.
            unsafe { libc::unlink(name) };
        }
    }
}

/// A temporary file's name registered for removal by a terminating signal; dropping it
/// unregisters the name (drop it once the file is renamed or removed).
pub struct Registered {
    slot: Option<usize>,
}

impl Registered {
    /// Registers `path` (absolute or relative to the current directory, which nanofeed never
    /// changes). Register before creating the file, so that no moment has it unregistered.
    /// With every slot taken the name is not registered (the file is still removed on every
    /// other path; the next run removes it otherwise).
    pub fn new(path: &Path) -> Registered {
        use std::os::unix::ffi::OsStrExt;
        let Ok(name) = CString::new(path.as_os_str().as_bytes()) else {
            return Registered { slot: None };
        };
        let name = name.into_raw();
        let slot = TEMPORARIES.iter().position(|slot| {
            slot.compare_exchange(
                std::ptr::null_mut(),
                name,
                Ordering::SeqCst,
                Ordering::SeqCst,
            )
            .is_ok()
        });
        if slot.is_none() {
            // SAFETY: `name` came from into_raw and was published nowhere.
            drop(unsafe { CString::from_raw(name) });
        }
        Registered { slot }
    }
}

impl Drop for Registered {
    fn drop(&mut self) {
        if let Some(slot) = self.slot {
            // The name is leaked, not freed: a handler on another thread may hold it.
            TEMPORARIES[slot].store(std::ptr::null_mut(), Ordering::SeqCst);
        }
    }
}

/// The environment variable of [`test_point`]: `POINT` or `POINT:N` raises SIGINT N times (1
/// by default) at the test point named POINT. Read by debug builds only.
pub const TEST_RAISE_VAR: &str = "NANOFEED_TEST_RAISE";

/// A test hook (debug builds only): raises SIGINT at a named moment of the output phase, as
/// often as [`TEST_RAISE_VAR`] asks, so that tests can hit a moment exactly. `raise` delivers
/// the signal to the calling thread before it returns, so each handler has run in turn.
#[doc(hidden)]
pub fn test_point(name: &str) {
    if !cfg!(debug_assertions) {
        return;
    }
    let Ok(spec) = std::env::var(TEST_RAISE_VAR) else {
        return;
    };
    let (point, count) = spec.split_once(':').unwrap_or((spec.as_str(), "1"));
    if point != name {
        return;
    }
    for _ in 0..count.parse::<u32>().unwrap_or(1) {
        // SAFETY: raise has no preconditions.
        unsafe { libc::raise(libc::SIGINT) };
    }
}
