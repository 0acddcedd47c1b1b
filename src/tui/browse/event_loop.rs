//! The browser's loop: draw, read a key, apply it, carry out the effects. A run is opened by the
//! caller's `open_run` on the same terminal; the browser is drawn again when it returns. Nothing is
//! written anywhere (the log aside, which lives in `$TMPDIR`).

use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Duration;

use ratatui::crossterm::event::{self, Event};

use super::keys;
use super::render;
use super::state::{Browser, Effect, PairView};
use crate::snapshot::Snapshot;
use crate::tui::app::Notice;
use crate::tui::term::{wait_for_input, Input, SizeWatch, TerminalGuard};

/// What the loop needs from outside the browser.
pub struct Hooks<'a> {
    /// Open a run folder in the run view (which takes the terminal over itself); returns when the
    /// user leaves it.
    pub open_run: &'a mut dyn FnMut(&Path) -> anyhow::Result<()>,
    /// Read the last frame of a run folder (for the side-by-side view), or say why it cannot be read.
    pub last_frame: &'a dyn Fn(&Path) -> Result<Snapshot, String>,
}

/// The pair view of two runs: their last frames, read with `last_frame`.
pub fn load_pair(
    names: [String; 2],
    dirs: [std::path::PathBuf; 2],
    last_frame: &dyn Fn(&Path) -> Result<Snapshot, String>,
) -> PairView {
    let snapshots = [0, 1].map(|k| last_frame(&dirs[k]).map(std::sync::Arc::new));
    PairView {
        names,
        dirs,
        snapshots,
    }
}

/// Carry out the browser's effects. The browser gives the terminal up while a run is open (the run
/// view takes it over and gives it back restored) and takes it again afterwards.
fn execute(
    effects: Vec<Effect>,
    browser: &mut Browser,
    guard: &mut Option<TerminalGuard>,
    hooks: &mut Hooks,
) -> anyhow::Result<()> {
    for effect in effects {
        match effect {
            Effect::OpenRun(dir) => {
                *guard = None;
                let opened = (hooks.open_run)(&dir);
                *guard = Some(TerminalGuard::new()?);
                // A run that cannot be opened (no frames, a damaged file) is said in the bottom
                // line; the browser stays.
                if let Err(e) = opened {
                    browser.notice = Some(Notice {
                        text: format!("{e:#}"),
                        error: true,
                    });
                }
            }
            Effect::LoadPair { names, dirs } => {
                let pair = load_pair(names, dirs, hooks.last_frame);
                browser.show_pair(pair);
            }
            Effect::Suspend => crate::tui::term::request_suspend(),
        }
    }
    Ok(())
}

/// Run the browser until the user quits. The terminal is restored however this ends.
pub fn run(mut browser: Browser, hooks: &mut Hooks) -> anyhow::Result<()> {
    let mut guard = Some(TerminalGuard::new()?);
    let interrupted = crate::stop::install_with_quit();
    let start = browser.start();
    execute(start, &mut browser, &mut guard, hooks)?;
    let mut dirty = true;
    let mut size = SizeWatch::new();
    loop {
        if browser.quit || interrupted.load(Ordering::SeqCst) {
            return Ok(());
        }
        if let Some(g) = guard.as_mut() {
            dirty |= g.suspend_if_requested()?;
        }
        if let (true, Some(g)) = (dirty, guard.as_mut()) {
            g.terminal.draw(|frame| render::draw(frame, &browser))?;
            dirty = false;
        }
        // Wait for input on the terminal itself rather than in crossterm: a terminal that went
        // away (a closed window or ssh session) leaves stdin at its end, where crossterm's poll
        // spins for ever; here the hang-up ends the browser.
        match wait_for_input(Duration::from_millis(200)) {
            Input::HungUp => return Ok(()),
            Input::Nothing => {
                dirty |= size.changed();
                continue;
            }
            Input::Ready => {}
        }
        // Every event the bytes hold (crossterm keeps what it parsed beyond the first).
        while !browser.quit && !interrupted.load(Ordering::SeqCst) && event::poll(Duration::ZERO)? {
            match event::read()? {
                Event::Key(key) => {
                    if let Some(action) = keys::lookup(&key) {
                        let effects = browser.apply(action);
                        execute(effects, &mut browser, &mut guard, hooks)?;
                    }
                    dirty = true;
                }
                Event::Resize(..) => dirty = true,
                _ => {}
            }
        }
    }
}
