//! Long work off the interpreter: it runs on a worker thread with the GIL released, while the
//! calling thread wakes every few milliseconds to run Python's signal handlers. A `KeyboardInterrupt`
//! (Ctrl-C) sets the work's stop flag, waits for the work to stop where it is — a run writes its
//! folder marked interrupted, staged and swapped in whole as `pdimpact run` does — and is raised.

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use crossbeam_channel::RecvTimeoutError;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

/// How often the waiting thread looks for signals.
const POLL: Duration = Duration::from_millis(50);

/// Run `work(stop)` on a worker thread; `stop` becomes true when Python raises an exception from a
/// signal handler (Ctrl-C), which is then returned once `work` has returned.
pub fn interruptible<R: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> R + Send,
) -> PyResult<R> {
    let stop = AtomicBool::new(false);
    let (tx, rx) = crossbeam_channel::bounded(1);
    std::thread::scope(|scope| {
        let stop = &stop;
        let handle = scope.spawn(move || {
            let _ = tx.send(work(stop));
        });
        loop {
            match py.detach(|| rx.recv_timeout(POLL)) {
                Ok(r) => {
                    let _ = handle.join();
                    return Ok(r);
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => {
                    let _ = handle.join();
                    return Err(PyRuntimeError::new_err(
                        "pdimpact's worker thread ended without a result (it panicked; the message is on stderr)",
                    ));
                }
            }
            if let Err(e) = py.check_signals() {
                stop.store(true, std::sync::atomic::Ordering::SeqCst);
                py.detach(|| {
                    let _ = rx.recv();
                });
                let _ = handle.join();
                return Err(e);
            }
        }
    })
}
