//! The browser's keys: one table behind both the dispatch and the hints and help, as the explorer's
//! `keymap` is for the explorer.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

/// What a key asks the browser to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Select the entry above.
    Up,
    /// Select the entry below.
    Down,
    /// Ten entries up.
    PageUp,
    /// Ten entries down.
    PageDown,
    /// The first entry.
    Home,
    /// The last entry.
    End,
    /// Open the selected entry: a run in the run view, or its table.
    Open,
    /// Mark or unmark the selected run for the side-by-side view.
    Mark,
    /// Show the two marked runs side by side with their difference.
    Compare,
    /// Back to the previous screen (quits from the first).
    Back,
    /// Show the keys.
    Help,
    /// Quit.
    Quit,
    /// Suspend to the shell (Ctrl-Z, as SIGTSTP; `fg` continues).
    Suspend,
}

/// One binding: the keys, how the help writes them, what they do.
#[derive(Debug, Clone, Copy)]
pub struct Binding {
    /// The key codes (any of them).
    pub codes: &'static [KeyCode],
    /// The keys as the help and hints show them.
    pub shown: &'static str,
    /// One word for the hint line.
    pub word: &'static str,
    /// What it does, for the help.
    pub help: &'static str,
    /// The action.
    pub action: Action,
}

/// Every binding, in help order.
pub const BINDINGS: &[Binding] = &[
    Binding {
        codes: &[KeyCode::Up, KeyCode::Char('k')],
        shown: "↑/k",
        word: "up",
        help: "select the entry above",
        action: Action::Up,
    },
    Binding {
        codes: &[KeyCode::Down, KeyCode::Char('j')],
        shown: "↓/j",
        word: "down",
        help: "select the entry below",
        action: Action::Down,
    },
    Binding {
        codes: &[KeyCode::PageUp],
        shown: "PgUp",
        word: "page up",
        help: "ten entries up",
        action: Action::PageUp,
    },
    Binding {
        codes: &[KeyCode::PageDown],
        shown: "PgDn",
        word: "page down",
        help: "ten entries down",
        action: Action::PageDown,
    },
    Binding {
        codes: &[KeyCode::Home],
        shown: "Home",
        word: "first",
        help: "the first entry",
        action: Action::Home,
    },
    Binding {
        codes: &[KeyCode::End],
        shown: "End",
        word: "last",
        help: "the last entry",
        action: Action::End,
    },
    Binding {
        codes: &[KeyCode::Enter],
        shown: "Enter",
        word: "open",
        help: "open the selected run (or its table)",
        action: Action::Open,
    },
    Binding {
        codes: &[KeyCode::Char(' ')],
        shown: "Space",
        word: "mark",
        help: "mark / unmark a run for comparing",
        action: Action::Mark,
    },
    Binding {
        codes: &[KeyCode::Char('c')],
        shown: "c",
        word: "compare",
        help: "both marked runs side by side, with their difference",
        action: Action::Compare,
    },
    Binding {
        codes: &[KeyCode::Esc, KeyCode::Backspace],
        shown: "Esc",
        word: "back",
        help: "back to the previous screen (quits from the first)",
        action: Action::Back,
    },
    Binding {
        codes: &[KeyCode::Char('?'), KeyCode::F(1)],
        shown: "?",
        word: "help",
        help: "these keys",
        action: Action::Help,
    },
    Binding {
        codes: &[KeyCode::Char('q')],
        shown: "q",
        word: "quit",
        help: "quit (Ctrl-C too; Ctrl-Z suspends, fg continues)",
        action: Action::Quit,
    },
];

/// The action of a key press, if it has one (key releases and repeats of other kinds are ignored).
pub fn lookup(key: &KeyEvent) -> Option<Action> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    if key.modifiers.contains(KeyModifiers::CONTROL) {
        return match key.code {
            KeyCode::Char('c') => Some(Action::Quit),
            KeyCode::Char('z') => Some(Action::Suspend),
            _ => None,
        };
    }
    BINDINGS
        .iter()
        .find(|b| b.codes.contains(&key.code))
        .map(|b| b.action)
}

/// The `(keys, word)` hints of a screen, most useful first.
pub fn hints(table: bool) -> Vec<(&'static str, &'static str)> {
    let wanted: &[Action] = if table {
        &[
            Action::Open,
            Action::Mark,
            Action::Compare,
            Action::Back,
            Action::Help,
            Action::Quit,
        ]
    } else {
        &[Action::Back, Action::Help, Action::Quit]
    };
    wanted
        .iter()
        .filter_map(|a| BINDINGS.iter().find(|b| b.action == *a))
        .map(|b| (b.shown, b.word))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(code: KeyCode, modifiers: KeyModifiers) -> KeyEvent {
        KeyEvent::new(code, modifiers)
    }

    #[test]
    fn every_binding_is_found_and_no_key_is_bound_twice() {
        let mut seen = Vec::new();
        for b in BINDINGS {
            for &code in b.codes {
                assert!(!seen.contains(&code), "{code:?} bound twice");
                seen.push(code);
                assert_eq!(lookup(&key(code, KeyModifiers::NONE)), Some(b.action));
            }
        }
    }

    #[test]
    fn ctrl_c_quits_and_releases_and_other_chords_do_nothing() {
        let ctrl = KeyModifiers::CONTROL;
        assert_eq!(lookup(&key(KeyCode::Char('c'), ctrl)), Some(Action::Quit));
        assert_eq!(lookup(&key(KeyCode::Char('j'), ctrl)), None);
        let mut release = key(KeyCode::Enter, KeyModifiers::NONE);
        release.kind = KeyEventKind::Release;
        assert_eq!(lookup(&release), None);
    }

    #[test]
    fn the_hints_name_keys_of_the_table() {
        let words: Vec<&str> = hints(true).iter().map(|h| h.1).collect();
        assert_eq!(words, ["open", "mark", "compare", "back", "help", "quit"]);
        assert_eq!(hints(false).len(), 3);
    }
}
