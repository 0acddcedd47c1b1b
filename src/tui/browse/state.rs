//! The browser's state and how keys change it: a stack of screens (tables, and the side-by-side view of
//! two runs), the selected and marked entries, and [`Effect`]s for the event loop to carry out (open a
//! run, load two runs' maps). Pure: nothing here touches the terminal or the file system, so it is
//! tested directly.

use std::path::PathBuf;
use std::sync::Arc;

use super::keys::Action;
use super::listing::{Listing, Open};
use crate::snapshot::Snapshot;
use crate::tui::app::Notice;
use crate::tui::theme::Theme;

/// Rows PageUp / PageDown move.
pub const PAGE: usize = 10;

/// A table on screen.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// What it shows.
    pub listing: Listing,
    /// The selected entry.
    pub selected: usize,
    /// Entries marked for the side-by-side view, in the order they were marked (at most two).
    pub marked: Vec<usize>,
}

/// Two runs side by side with their difference.
#[derive(Debug, Clone)]
pub struct PairView {
    /// Short names of the two runs (the second minus the first is the difference).
    pub names: [String; 2],
    /// Their folders.
    pub dirs: [PathBuf; 2],
    /// The last frame of each, or why it could not be read.
    pub snapshots: [Result<Arc<Snapshot>, String>; 2],
}

/// One screen of the stack.
#[derive(Debug, Clone)]
pub enum Screen {
    /// A table.
    Table(Table),
    /// Two runs side by side.
    Pair(PairView),
}

/// Something the event loop must do for the browser.
#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    /// Open a run folder in the run view; the browser resumes when it closes.
    OpenRun(PathBuf),
    /// Read the last frame of two runs and show them side by side ([`Browser::show_pair`]).
    LoadPair {
        /// Their names.
        names: [String; 2],
        /// Their folders.
        dirs: [PathBuf; 2],
    },
    /// Give the terminal back and stop until continued (Ctrl-Z, as SIGTSTP).
    Suspend,
}

/// The whole state of the browser.
#[derive(Debug, Clone)]
pub struct Browser {
    /// Styles for the colour depth in use.
    pub theme: Theme,
    /// The screens, the one shown last; never empty.
    pub stack: Vec<Screen>,
    /// The message in the bottom line until the next key.
    pub notice: Option<Notice>,
    /// The key help is open.
    pub help: bool,
    /// The user asked to quit.
    pub quit: bool,
}

impl Browser {
    /// A browser showing `listing`. Carry out [`Browser::start`]'s effects to open its start pair.
    pub fn new(theme: Theme, listing: Listing) -> Browser {
        Browser {
            theme,
            stack: vec![Screen::Table(Table {
                listing,
                selected: 0,
                marked: Vec::new(),
            })],
            notice: None,
            help: false,
            quit: false,
        }
    }

    /// The effects that open the listing's start pair (a compare folder opens side by side).
    pub fn start(&self) -> Vec<Effect> {
        let Some(Screen::Table(t)) = self.stack.first() else {
            return Vec::new();
        };
        t.listing
            .start_pair
            .and_then(|(a, b)| pair_effect(&t.listing, a, b))
            .into_iter()
            .collect()
    }

    /// The screen shown.
    pub fn screen(&self) -> &Screen {
        self.stack.last().expect("the stack is never empty")
    }

    /// The table shown, if a table is shown.
    pub fn table(&self) -> Option<&Table> {
        match self.screen() {
            Screen::Table(t) => Some(t),
            Screen::Pair(_) => None,
        }
    }

    fn table_mut(&mut self) -> Option<&mut Table> {
        match self.stack.last_mut() {
            Some(Screen::Table(t)) => Some(t),
            _ => None,
        }
    }

    fn say(&mut self, text: impl Into<String>, error: bool) {
        self.notice = Some(Notice {
            text: text.into(),
            error,
        });
    }

    /// Show two runs side by side (the answer to [`Effect::LoadPair`]).
    pub fn show_pair(&mut self, pair: PairView) {
        self.stack.push(Screen::Pair(pair));
    }

    /// Carry out a user action.
    pub fn apply(&mut self, action: Action) -> Vec<Effect> {
        self.notice = None;
        if self.help {
            // Any key closes the help; q still quits.
            self.help = false;
            if action == Action::Quit {
                self.quit = true;
            }
            return Vec::new();
        }
        match action {
            Action::Quit => self.quit = true,
            Action::Help => self.help = true,
            Action::Back => {
                if self.stack.len() > 1 {
                    self.stack.pop();
                } else {
                    self.quit = true;
                }
            }
            Action::Up => self.move_by(-1),
            Action::Down => self.move_by(1),
            Action::PageUp => self.move_by(-(PAGE as isize)),
            Action::PageDown => self.move_by(PAGE as isize),
            Action::Home => self.move_by(isize::MIN / 2),
            Action::End => self.move_by(isize::MAX / 2),
            Action::Open => return self.open(),
            Action::Mark => self.mark(),
            Action::Compare => return self.compare(),
            Action::Suspend => return vec![Effect::Suspend],
        }
        Vec::new()
    }

    fn move_by(&mut self, delta: isize) {
        if let Some(t) = self.table_mut() {
            let last = t.listing.entries.len().saturating_sub(1) as isize;
            t.selected = (t.selected as isize).saturating_add(delta).clamp(0, last) as usize;
        }
    }

    fn open(&mut self) -> Vec<Effect> {
        let Some(t) = self.table() else {
            return Vec::new();
        };
        let Some(entry) = t.listing.entries.get(t.selected) else {
            return Vec::new();
        };
        match &entry.open {
            Open::Run(dir) => vec![Effect::OpenRun(dir.clone())],
            Open::Listing(l) => {
                let listing = (**l).clone();
                self.stack.push(Screen::Table(Table {
                    listing,
                    selected: 0,
                    marked: Vec::new(),
                }));
                Vec::new()
            }
            Open::Unavailable(why) => {
                let why = why.clone();
                self.say(why, true);
                Vec::new()
            }
        }
    }

    fn mark(&mut self) {
        let Some(t) = self.table_mut() else {
            return;
        };
        let Some(entry) = t.listing.entries.get(t.selected) else {
            return;
        };
        let name = entry.name.clone();
        if entry.run_dir().is_none() {
            self.say(
                format!("{name} is not a run: only runs can be compared"),
                true,
            );
            return;
        }
        let i = t.selected;
        if let Some(at) = t.marked.iter().position(|&m| m == i) {
            t.marked.remove(at);
            self.say(format!("unmarked {name}"), false);
            return;
        }
        t.marked.push(i);
        if t.marked.len() > 2 {
            t.marked.remove(0);
        }
        let text = match &t.marked[..] {
            [_] => format!("marked {name}: mark a second run, then c compares them"),
            [a, b] => {
                let n = |k: usize| t.listing.entries[k].name.clone();
                format!("marked {} and {}: c shows them side by side", n(*a), n(*b))
            }
            _ => String::new(),
        };
        self.say(text, false);
    }

    fn compare(&mut self) -> Vec<Effect> {
        let Some(t) = self.table() else {
            return Vec::new();
        };
        let (a, b) = match t.marked[..] {
            [a, b] => (a, b),
            [a] if a != t.selected => (a, t.selected),
            _ => {
                self.say(
                    "mark two runs with Space (or one, and select the other), then press c",
                    true,
                );
                return Vec::new();
            }
        };
        // The difference is the later entry minus the earlier one (e.g. the faster point's damage
        // minus the slower one's), whatever order they were marked in.
        let (a, b) = (a.min(b), a.max(b));
        match pair_effect(&t.listing, a, b) {
            Some(e) => vec![e],
            None => {
                self.say("only runs can be compared", true);
                Vec::new()
            }
        }
    }
}

/// The effect that loads entries `a` and `b` of `listing` side by side, if both are runs.
fn pair_effect(listing: &Listing, a: usize, b: usize) -> Option<Effect> {
    let (ea, eb) = (listing.entries.get(a)?, listing.entries.get(b)?);
    Some(Effect::LoadPair {
        names: [ea.name.clone(), eb.name.clone()],
        dirs: [ea.run_dir()?.clone(), eb.run_dir()?.clone()],
    })
}
