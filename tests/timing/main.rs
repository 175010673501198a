//! The window's tests that time its work (the time left, the cancel of a running
//! frontier): one test target of its own, so that no other test's runs share the worker
//! pools while these measure. The harness is the `gui` target's.

#[path = "../gui/harness.rs"]
#[allow(dead_code)]
mod harness;

mod progress;

/// Held by each test for its whole length: the tests of this target run one at a time.
pub fn alone() -> std::sync::MutexGuard<'static, ()> {
    static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}
