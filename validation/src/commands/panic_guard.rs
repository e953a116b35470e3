//! Turns a panic inside a command into a reported internal error: the message and where it
//! happened, instead of the default hook's backtrace note and exit status 101.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

/// Where and why the last panic happened, recorded by the hook (on whichever thread panicked:
/// a rayon worker's panic is re-raised on the caller, which is where it is caught).
static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);

/// Runs `f`; a panic in it (or in a rayon task it started) comes back as `Err(message)`, the
/// message naming the source location. The default hook is restored afterwards.
pub fn catch<R>(f: impl FnOnce() -> R) -> Result<R, String> {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(|info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".into());
        let at = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        if let Ok(mut last) = LAST_PANIC.lock() {
            // The first panic is the cause; a re-raise by rayon does not call the hook again.
            last.get_or_insert(format!("{message}{at}"));
        }
    }));
    if let Ok(mut last) = LAST_PANIC.lock() {
        *last = None;
    }
    let result = catch_unwind(AssertUnwindSafe(f));
    std::panic::set_hook(previous);
    result.map_err(|_| {
        LAST_PANIC
            .lock()
            .ok()
            .and_then(|mut l| l.take())
            .unwrap_or_else(|| "a panic whose message was not recorded".into())
    })
}

/// A fault injected on purpose, so that the CLI tests can prove a panic is reported: the value
/// of `LBDEM_TEST_FAULT` when set (`"panic-in-step"` is the one `lbdem run` knows). Not a user
/// option; nothing documents it outside the tests.
pub fn injected_fault() -> Option<String> {
    std::env::var("LBDEM_TEST_FAULT").ok().filter(|s| !s.is_empty())
}
