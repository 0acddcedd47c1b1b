//! A tiny append-only log file for the explorer: the screen belongs to the UI, so diagnostics (speed,
//! restarts, export results, panics on worker threads) go to `pdimpact-tui.log` in the temp directory.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

/// The open log file and the time it was opened (lines are stamped with seconds since then).
static LOG: OnceLock<Mutex<Option<(File, Instant)>>> = OnceLock::new();

/// Where the log goes: `$TMPDIR/pdimpact-tui.log` (or the platform's temp dir).
pub fn default_path() -> PathBuf {
    std::env::temp_dir().join("pdimpact-tui.log")
}

/// Open (append to) the log file. Without a successful call, [`line`] does nothing; a failure to open
/// is returned but never fatal for the caller.
pub fn open(path: &std::path::Path) -> std::io::Result<()> {
    let file = OpenOptions::new().create(true).append(true).open(path)?;
    let slot = LOG.get_or_init(|| Mutex::new(None));
    if let Ok(mut guard) = slot.lock() {
        *guard = Some((file, Instant::now()));
    }
    Ok(())
}

/// Append one line, stamped with the seconds since [`open`]; errors are ignored (logging must never
/// disturb the UI).
pub fn line(message: &str) {
    let Some(slot) = LOG.get() else {
        return;
    };
    if let Ok(mut guard) = slot.lock() {
        if let Some((file, start)) = guard.as_mut() {
            let _ = writeln!(file, "[{:9.3}] {message}", start.elapsed().as_secs_f64());
        }
    }
}
