//! The process-wide stop request: SIGINT (Ctrl-C), SIGTERM (what `timeout`, `kill` and Slurm send at a
//! time limit) and SIGHUP (a closed terminal or ssh session) all ask a long command to stop at the next
//! step and write what it has computed, marked interrupted. The explorer also listens to SIGQUIT, so that
//! it can give the terminal back before it ends.
//!
//! Handlers are installed only by the commands that poll [`requested`] (a command that does not poll
//! keeps the default: the signal ends it). A second signal of the same kind after the first ends the
//! process at once with the signal's default action, for a user who does not want to wait.
//!
//! The handlers only store into atomics (async-signal-safe); everything else happens on the threads that
//! poll them.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};

/// The signals every long command treats as "stop and write".
pub const STOP_SIGNALS: [i32; 3] = [SIGINT, SIGTERM, SIGHUP];

/// Shared state of the handlers.
struct Flags {
    /// A stop was asked for.
    requested: Arc<AtomicBool>,
    /// The number of the last signal received (0: none).
    signal: Arc<AtomicUsize>,
    /// Signals with a handler installed.
    installed: Mutex<Vec<i32>>,
}

fn flags() -> &'static Flags {
    static FLAGS: OnceLock<Flags> = OnceLock::new();
    FLAGS.get_or_init(|| Flags {
        requested: Arc::new(AtomicBool::new(false)),
        signal: Arc::new(AtomicUsize::new(0)),
        installed: Mutex::new(Vec::new()),
    })
}

/// Install the handlers for [`STOP_SIGNALS`] (once per process) and return the stop flag that they set.
pub fn install() -> Arc<AtomicBool> {
    install_for(&STOP_SIGNALS)
}

/// [`install`], and SIGQUIT too: for the explorer, whose terminal must be restored however it ends.
pub fn install_with_quit() -> Arc<AtomicBool> {
    install_for(&[SIGINT, SIGTERM, SIGHUP, SIGQUIT])
}

fn install_for(signals: &[i32]) -> Arc<AtomicBool> {
    let f = flags();
    let mut installed = f.installed.lock().unwrap_or_else(|e| e.into_inner());
    for &sig in signals {
        if installed.contains(&sig) {
            continue;
        }
        // The conditional default goes first: it ends the process if the flag was already set by an
        // earlier signal; then the flag is set. A registration can fail only for a forbidden signal,
        // which these are not; then the default disposition stays, which is the behaviour without us.
        let first = signal_hook::flag::register_conditional_default(sig, f.requested.clone());
        let value = usize::try_from(sig).unwrap_or(0);
        let second = signal_hook::flag::register_usize(sig, f.signal.clone(), value);
        let third = signal_hook::flag::register(sig, f.requested.clone());
        if first.is_ok() && second.is_ok() && third.is_ok() {
            installed.push(sig);
        }
    }
    f.requested.clone()
}

/// Whether a stop was asked for (by a signal or by [`request`]).
pub fn requested() -> bool {
    flags().requested.load(Ordering::SeqCst)
}

/// Ask for a stop from code, as a signal would (used by tests and by the explorer's quit path).
pub fn request() {
    flags().requested.store(true, Ordering::SeqCst);
}

/// The signal that asked for the stop, if one did.
pub fn signal() -> Option<i32> {
    match flags().signal.load(Ordering::SeqCst) {
        0 => None,
        s => i32::try_from(s).ok(),
    }
}

/// The exit status of a command stopped by a request: 128 + the signal number, as a shell reports a
/// process ended by that signal (SIGINT 130, SIGHUP 129, SIGTERM 143, SIGQUIT 131); 130 when no
/// signal is known (a stop asked for from code).
pub fn exit_status() -> u8 {
    exit_status_for(signal())
}

fn exit_status_for(signal: Option<i32>) -> u8 {
    signal
        .and_then(|s| u8::try_from(128 + s).ok())
        .unwrap_or(130)
}

/// A readable name of the signal that asked for the stop ("SIGTERM"), or "a stop request".
pub fn describe() -> &'static str {
    match signal() {
        Some(SIGINT) => "SIGINT (Ctrl-C)",
        Some(SIGTERM) => "SIGTERM",
        Some(SIGHUP) => "SIGHUP",
        Some(SIGQUIT) => "SIGQUIT",
        _ => "a stop request",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_status_is_128_plus_the_signal() {
        assert_eq!(exit_status_for(Some(SIGINT)), 130);
        assert_eq!(exit_status_for(Some(SIGTERM)), 143);
        assert_eq!(exit_status_for(Some(SIGHUP)), 129);
        assert_eq!(exit_status_for(None), 130);
    }
}
