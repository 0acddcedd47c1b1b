//! Taking over the terminal and always giving it back: raw mode, the alternate screen, mouse capture
//! and a hidden cursor are undone by [`TerminalGuard`]'s `Drop` (normal exit and errors) and by a panic
//! hook (panics on the UI thread). A panic on another thread (a simulation runner) must not tear the
//! screen down under a UI that goes on, so the hook only logs those.
//!
//! Job control works as in other full-screen programs: SIGTSTP (`kill -TSTP`; in raw mode Ctrl-Z is a
//! key, which the loops turn into the same request with [`request_suspend`]) gives the terminal back
//! and stops the process; SIGCONT (`fg`) continues it and the loops take the terminal again and
//! redraw ([`TerminalGuard::suspend_if_requested`]).

use std::io::{self, stdout, Stdout};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Once, OnceLock};
use std::thread::ThreadId;

use ratatui::backend::CrosstermBackend;
use ratatui::crossterm::cursor::{Hide, Show};
use ratatui::crossterm::event::{DisableMouseCapture, EnableMouseCapture};
use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::{
    disable_raw_mode, enable_raw_mode, EnterAlternateScreen, LeaveAlternateScreen,
};
use ratatui::Terminal;

use super::log;

/// The thread that owns the terminal.
static UI_THREAD: OnceLock<ThreadId> = OnceLock::new();
static HOOK: Once = Once::new();

/// Set by SIGTSTP (its handler is installed with the first [`TerminalGuard`]) and by
/// [`request_suspend`]; taken by [`TerminalGuard::suspend_if_requested`].
fn suspend_flag() -> &'static Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        // Registration fails only for a forbidden signal, which SIGTSTP is not; then SIGTSTP keeps
        // its default action (the process stops without giving the terminal back), as before.
        #[cfg(unix)]
        let _ = signal_hook::flag::register(signal_hook::consts::SIGTSTP, flag.clone());
        flag
    })
}

/// Ask the event loop to suspend the explorer as SIGTSTP would (the Ctrl-Z key).
pub fn request_suspend() {
    suspend_flag().store(true, Ordering::SeqCst);
}

/// Put the terminal back: mouse capture off, main screen, cursor shown, raw mode off. Every step is
/// tried even if an earlier one fails; the first error is returned.
pub fn restore() -> io::Result<()> {
    let screen = execute!(stdout(), DisableMouseCapture, LeaveAlternateScreen, Show);
    let raw = disable_raw_mode();
    screen.and(raw)
}

/// Chain a panic hook that restores the terminal before the default report when the UI thread
/// panics, and logs (without printing) panics of other threads.
fn install_panic_hook() {
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let on_ui = UI_THREAD.get() == Some(&std::thread::current().id());
            if on_ui {
                let _ = restore();
                previous(info);
            } else {
                let name = std::thread::current().name().unwrap_or("?").to_string();
                log::line(&format!("panic on thread {name}: {info}"));
            }
        }));
    });
}

/// The terminal in explorer mode; dropping it restores the terminal.
pub struct TerminalGuard {
    /// The ratatui terminal to draw on.
    pub terminal: Terminal<CrosstermBackend<Stdout>>,
}

impl TerminalGuard {
    /// Enter raw mode and the alternate screen, capture the mouse, hide the cursor. On failure the
    /// terminal is restored before the error is returned.
    pub fn new() -> io::Result<TerminalGuard> {
        let _ = UI_THREAD.set(std::thread::current().id());
        install_panic_hook();
        suspend_flag();
        let setup = (|| {
            enable_raw_mode()?;
            execute!(stdout(), EnterAlternateScreen, EnableMouseCapture, Hide)?;
            Terminal::new(CrosstermBackend::new(stdout()))
        })();
        match setup {
            Ok(terminal) => Ok(TerminalGuard { terminal }),
            Err(e) => {
                let _ = restore();
                Err(e)
            }
        }
    }
}

impl TerminalGuard {
    /// If a suspend was asked for (SIGTSTP, or [`request_suspend`]): give the terminal back, stop the
    /// process as SIGTSTP's default action does, and when continued (SIGCONT) take the terminal again
    /// and clear it. Returns whether it suspended, so that the caller redraws everything.
    pub fn suspend_if_requested(&mut self) -> io::Result<bool> {
        if !suspend_flag().swap(false, Ordering::SeqCst) {
            return Ok(false);
        }
        restore()?;
        #[cfg(unix)]
        signal_hook::low_level::emulate_default_handler(signal_hook::consts::SIGTSTP)?;
        // Continued.
        enable_raw_mode()?;
        execute!(stdout(), EnterAlternateScreen, EnableMouseCapture, Hide)?;
        self.terminal.clear()?;
        Ok(true)
    }
}

impl Drop for TerminalGuard {
    fn drop(&mut self) {
        if let Err(e) = restore() {
            log::line(&format!("restoring the terminal failed: {e}"));
        }
    }
}

/// What waiting on the terminal gave (see [`wait_for_input`]).
pub enum Input {
    /// Bytes to read.
    Ready,
    /// Nothing within the time.
    Nothing,
    /// The terminal hung up (POLLHUP) or stdin is not usable.
    HungUp,
}

/// Wait up to `timeout` for input on stdin, on the terminal itself rather than in crossterm: a
/// terminal that went away (a closed window, a dropped ssh session) leaves stdin at its end, where
/// crossterm's poll spins for ever without reporting it; here the hang-up is seen, so the loops end
/// and restore what is left of the terminal.
pub fn wait_for_input(timeout: std::time::Duration) -> Input {
    let ms = i32::try_from(timeout.as_millis()).unwrap_or(i32::MAX);
    #[cfg(unix)]
    {
        let mut fd = libc::pollfd {
            fd: libc::STDIN_FILENO,
            events: libc::POLLIN,
            revents: 0,
        };
        // SAFETY: one valid pollfd for the duration of the call; poll only writes `revents`.
        let n = unsafe { libc::poll(&mut fd, 1, ms) };
        if n < 0 {
            // Interrupted by a signal (a resize, a stop request): look again at the next turn.
            return Input::Nothing;
        }
        if fd.revents & (libc::POLLHUP | libc::POLLERR | libc::POLLNVAL) != 0 {
            Input::HungUp
        } else if fd.revents & libc::POLLIN != 0 {
            Input::Ready
        } else {
            Input::Nothing
        }
    }
    #[cfg(not(unix))]
    {
        let _ = ms;
        Input::Ready
    }
}

/// The terminal's size as last seen: resizes arrive as a signal (SIGWINCH), not as input, so the
/// event loops compare the size whenever a wait ended with nothing to read.
pub struct SizeWatch(Option<(u16, u16)>);

impl SizeWatch {
    /// Start from the current size.
    pub fn new() -> SizeWatch {
        SizeWatch(ratatui::crossterm::terminal::size().ok())
    }

    /// Whether the size differs from the one last seen (and remember the new one).
    pub fn changed(&mut self) -> bool {
        let now = ratatui::crossterm::terminal::size().ok();
        let changed = now != self.0;
        self.0 = now;
        changed
    }
}

impl Default for SizeWatch {
    fn default() -> SizeWatch {
        SizeWatch::new()
    }
}
