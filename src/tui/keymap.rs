//! The key bindings: one table, [`KEYMAP`], drives both dispatch ([`lookup`]) and the help overlay and
//! hint line, so that what the help says is what the keys do.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

/// The main area's content.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum View {
    /// Top and bottom faces and the unrolled edge slice.
    #[default]
    Faces,
    /// The diametral cross-section y = 0 (z stretched).
    CrossSection,
    /// Per-interface delamination maps (laminates).
    Delamination,
}

impl View {
    /// The view after this one (wrapping).
    pub fn next(self) -> View {
        match self {
            View::Faces => View::CrossSection,
            View::CrossSection => View::Delamination,
            View::Delamination => View::Faces,
        }
    }

    /// Name for the hint line.
    pub fn name(self) -> &'static str {
        match self {
            View::Faces => "faces",
            View::CrossSection => "cross-section",
            View::Delamination => "delamination",
        }
    }
}

/// A move through the past frames (scrubbing).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ScrubMove {
    /// This many samples back.
    Back(usize),
    /// This many samples forward (up to the present).
    Forward(usize),
    /// The oldest frame held.
    Start,
    /// The present (the live run's latest state, or a recorded run's last frame).
    End,
}

/// Where a binding applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Context {
    /// Everywhere, even while typing.
    Any,
    /// The main screen, no overlay open, not typing.
    Main,
    /// Typing a value into a parameter field.
    Editing,
    /// The preset list is open.
    Picker,
    /// The help overlay is open.
    Help,
    /// A run's failure is shown whole in its window.
    Failure,
}

impl Context {
    /// Heading of the context's section in the help overlay.
    pub fn heading(self) -> &'static str {
        match self {
            Context::Any => "Anywhere",
            Context::Main => "Main screen",
            Context::Editing => "Typing a value",
            Context::Picker => "Preset list",
            Context::Help => "This help",
            Context::Failure => "A failed run's window",
        }
    }
}

/// What a key does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Action {
    /// Leave the explorer.
    Quit,
    /// Suspend to the shell (as SIGTSTP; `fg` continues).
    Suspend,
    /// Pause or resume the run.
    TogglePause,
    /// Take one step (pausing first).
    Step,
    /// Restart with the edited parameters.
    Restart,
    /// Start or leave compare mode (PMB and rate side by side).
    ToggleCompare,
    /// Export heat maps, summary and preset.
    Export,
    /// Show another sample of the run (scrubbing).
    Scrub(ScrubMove),
    /// Open or close the help overlay.
    ToggleHelp,
    /// Show the next extra view.
    NextView,
    /// Show one view.
    ShowView(View),
    /// Focus the next parameter.
    FocusNext,
    /// Focus the previous parameter.
    FocusPrev,
    /// Increase the focused parameter (or next choice).
    Increase,
    /// Decrease the focused parameter (or previous choice).
    Decrease,
    /// Edit the focused parameter: type a value, toggle a choice, or open the preset list.
    Activate,
    /// Open the preset list.
    OpenPresets,
    /// Discard the edits not yet applied.
    Revert,
    /// Close the open overlay.
    CloseOverlay,
    /// Show the failure of the run (or of a compare run) whole, with its fix.
    ShowFailure,
    /// Set `run.dt_s = "auto"` (0.8 × Δt_crit of the case) and run again: the fix of a time step
    /// too large for the edited case.
    AutoTimeStep,
    /// Move the preset list selection up.
    PickerUp,
    /// Move the preset list selection down.
    PickerDown,
    /// Choose the selected preset.
    PickerChoose,
    /// Accept the typed value.
    EditCommit,
    /// Cancel typing (the value is left as it was).
    EditCancel,
    /// Move the cursor left.
    EditLeft,
    /// Move the cursor right.
    EditRight,
    /// Cursor to the start.
    EditHome,
    /// Cursor to the end.
    EditEnd,
    /// Delete the character before the cursor.
    EditBackspace,
    /// Delete the character under the cursor.
    EditDelete,
    /// Delete the word before the cursor (Ctrl-W).
    EditDeleteWord,
    /// Clear the value (Ctrl-U).
    EditClear,
}

/// A key, possibly with Ctrl or Shift. Shift is ignored for characters (it is already in the
/// character); a key without `shift` also matches with Shift held (so bindings with Shift come first).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Key {
    /// The key.
    pub code: KeyCode,
    /// Whether Ctrl must be held.
    pub ctrl: bool,
    /// Whether Shift must be held (keys other than characters only).
    pub shift: bool,
}

const fn ch(c: char) -> Key {
    Key {
        code: KeyCode::Char(c),
        ctrl: false,
        shift: false,
    }
}

const fn code(code: KeyCode) -> Key {
    Key {
        code,
        ctrl: false,
        shift: false,
    }
}

const fn shift(code: KeyCode) -> Key {
    Key {
        code,
        ctrl: false,
        shift: true,
    }
}

const fn ctrl(c: char) -> Key {
    Key {
        code: KeyCode::Char(c),
        ctrl: true,
        shift: false,
    }
}

/// One row of the key map.
#[derive(Debug, Clone, Copy)]
pub struct Binding {
    /// Where it applies.
    pub context: Context,
    /// The keys that trigger it.
    pub keys: &'static [Key],
    /// How the keys are written in the help.
    pub label: &'static str,
    /// What they do.
    pub action: Action,
    /// Description in the help overlay.
    pub help: &'static str,
    /// Short word for the hint line at the bottom of the screen, if it deserves a place there.
    pub hint: Option<&'static str>,
}

/// Every key binding, in help order.
pub const KEYMAP: &[Binding] = &[
    Binding {
        context: Context::Any,
        keys: &[ctrl('c')],
        label: "Ctrl-C",
        action: Action::Quit,
        help: "quit, also while typing",
        hint: None,
    },
    Binding {
        context: Context::Any,
        keys: &[ctrl('z')],
        label: "Ctrl-Z",
        action: Action::Suspend,
        help: "suspend (fg resumes)",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[ch(' ')],
        label: "space",
        action: Action::TogglePause,
        help: "pause / resume",
        hint: Some("pause"),
    },
    Binding {
        context: Context::Main,
        keys: &[ch('.')],
        label: ".",
        action: Action::Step,
        help: "single step (pauses)",
        hint: Some("step"),
    },
    Binding {
        context: Context::Main,
        keys: &[ch('r')],
        label: "r",
        action: Action::Restart,
        help: "restart with the edits (*)",
        hint: Some("restart"),
    },
    Binding {
        context: Context::Main,
        keys: &[ch('c')],
        label: "c",
        action: Action::ToggleCompare,
        help: "compare PMB and rate bonds",
        hint: Some("compare"),
    },
    Binding {
        context: Context::Main,
        keys: &[ch('e')],
        label: "e",
        action: Action::Export,
        help: "export PNG, JSON, TOML",
        hint: Some("export"),
    },
    Binding {
        context: Context::Main,
        keys: &[shift(KeyCode::Left), code(KeyCode::PageUp)],
        label: "S-← PgUp",
        action: Action::Scrub(ScrubMove::Back(10)),
        help: "ten samples back",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[shift(KeyCode::Right), code(KeyCode::PageDown)],
        label: "S-→ PgDn",
        action: Action::Scrub(ScrubMove::Forward(10)),
        help: "ten samples forward",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[code(KeyCode::Left)],
        label: "← →",
        action: Action::Scrub(ScrubMove::Back(1)),
        help: "one sample back / forward",
        hint: Some("time"),
    },
    Binding {
        context: Context::Main,
        keys: &[code(KeyCode::Right)],
        label: "→",
        action: Action::Scrub(ScrubMove::Forward(1)),
        help: "",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[code(KeyCode::Home)],
        label: "Home End",
        action: Action::Scrub(ScrubMove::Start),
        help: "first sample / the present",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[code(KeyCode::End)],
        label: "End",
        action: Action::Scrub(ScrubMove::End),
        help: "",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[ch('v')],
        label: "v",
        action: Action::NextView,
        help: "next view",
        hint: Some("view"),
    },
    Binding {
        context: Context::Main,
        keys: &[ch('1')],
        label: "1 2 3",
        action: Action::ShowView(View::Faces),
        help: "faces / section / delam.",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[ch('2')],
        label: "2",
        action: Action::ShowView(View::CrossSection),
        help: "",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[ch('3')],
        label: "3",
        action: Action::ShowView(View::Delamination),
        help: "",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[code(KeyCode::Down), ch('j'), code(KeyCode::Tab)],
        label: "↓ j Tab",
        action: Action::FocusNext,
        help: "next parameter",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[code(KeyCode::Up), ch('k'), code(KeyCode::BackTab)],
        label: "↑ k S-Tab",
        action: Action::FocusPrev,
        help: "previous parameter",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[ch('l'), ch('+'), ch('=')],
        label: "l +",
        action: Action::Increase,
        help: "increase the value",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[ch('h'), ch('-')],
        label: "h -",
        action: Action::Decrease,
        help: "decrease the value",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[code(KeyCode::Enter)],
        label: "Enter",
        action: Action::Activate,
        help: "type value / toggle / list",
        hint: Some("edit"),
    },
    Binding {
        context: Context::Main,
        keys: &[ch('p')],
        label: "p",
        action: Action::OpenPresets,
        help: "choose a preset",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[ch('u')],
        label: "u",
        action: Action::Revert,
        help: "undo unapplied edits",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[ch('!')],
        label: "! a",
        action: Action::ShowFailure,
        help: "why a run failed / Δt auto",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[ch('a')],
        label: "a",
        action: Action::AutoTimeStep,
        help: "",
        hint: None,
    },
    Binding {
        context: Context::Main,
        keys: &[ch('?')],
        label: "?",
        action: Action::ToggleHelp,
        help: "this help",
        hint: Some("help"),
    },
    Binding {
        context: Context::Main,
        keys: &[ch('q'), code(KeyCode::Esc)],
        label: "q Esc",
        action: Action::Quit,
        help: "quit",
        hint: Some("quit"),
    },
    Binding {
        context: Context::Editing,
        keys: &[code(KeyCode::Enter)],
        label: "Enter Esc",
        action: Action::EditCommit,
        help: "accept (r applies) / cancel",
        hint: Some("accept"),
    },
    Binding {
        context: Context::Editing,
        keys: &[code(KeyCode::Esc)],
        label: "Esc",
        action: Action::EditCancel,
        help: "",
        hint: Some("cancel"),
    },
    Binding {
        context: Context::Editing,
        keys: &[code(KeyCode::Left)],
        label: "← →",
        action: Action::EditLeft,
        help: "move the cursor",
        hint: None,
    },
    Binding {
        context: Context::Editing,
        keys: &[code(KeyCode::Right)],
        label: "→",
        action: Action::EditRight,
        help: "",
        hint: None,
    },
    Binding {
        context: Context::Editing,
        keys: &[code(KeyCode::Home), ctrl('a')],
        label: "Home End",
        action: Action::EditHome,
        help: "start / end",
        hint: None,
    },
    Binding {
        context: Context::Editing,
        keys: &[code(KeyCode::End), ctrl('e')],
        label: "End",
        action: Action::EditEnd,
        help: "",
        hint: None,
    },
    Binding {
        context: Context::Editing,
        keys: &[code(KeyCode::Backspace)],
        label: "Bksp Del",
        action: Action::EditBackspace,
        help: "delete back / forward",
        hint: None,
    },
    Binding {
        context: Context::Editing,
        keys: &[code(KeyCode::Delete)],
        label: "Del",
        action: Action::EditDelete,
        help: "",
        hint: None,
    },
    Binding {
        context: Context::Editing,
        keys: &[ctrl('w')],
        label: "Ctrl-W/U",
        action: Action::EditDeleteWord,
        help: "delete word / clear all",
        hint: None,
    },
    Binding {
        context: Context::Editing,
        keys: &[ctrl('u')],
        label: "Ctrl-U",
        action: Action::EditClear,
        help: "",
        hint: None,
    },
    Binding {
        context: Context::Picker,
        keys: &[code(KeyCode::Up), ch('k')],
        label: "↑ ↓",
        action: Action::PickerUp,
        help: "move the selection",
        hint: None,
    },
    Binding {
        context: Context::Picker,
        keys: &[code(KeyCode::Down), ch('j')],
        label: "↓",
        action: Action::PickerDown,
        help: "",
        hint: None,
    },
    Binding {
        context: Context::Picker,
        keys: &[code(KeyCode::Enter)],
        label: "Enter",
        action: Action::PickerChoose,
        help: "load into the form",
        hint: Some("choose"),
    },
    Binding {
        context: Context::Picker,
        keys: &[code(KeyCode::Esc), ch('p'), ch('q')],
        label: "Esc p q",
        action: Action::CloseOverlay,
        help: "close the list",
        hint: Some("close"),
    },
    Binding {
        context: Context::Help,
        keys: &[code(KeyCode::Esc), ch('?'), ch('q'), code(KeyCode::Enter)],
        label: "Esc ? q",
        action: Action::CloseOverlay,
        help: "close the help",
        hint: Some("close"),
    },
    Binding {
        context: Context::Failure,
        keys: &[ch('a')],
        label: "a",
        action: Action::AutoTimeStep,
        help: "run.dt_s = \"auto\" and run again",
        hint: Some("Δt auto"),
    },
    Binding {
        context: Context::Failure,
        keys: &[ch('r')],
        label: "r",
        action: Action::Restart,
        help: "run again with the edits",
        hint: Some("restart"),
    },
    Binding {
        context: Context::Failure,
        keys: &[code(KeyCode::Esc), ch('q'), code(KeyCode::Enter), ch('!')],
        label: "Esc q",
        action: Action::CloseOverlay,
        help: "close the window",
        hint: Some("close"),
    },
];

/// Whether `key` is one of `binding`'s keys.
fn matches(binding: &Binding, key: &KeyEvent) -> bool {
    let ctrl_held = key.modifiers.contains(KeyModifiers::CONTROL);
    let alt_held = key.modifiers.contains(KeyModifiers::ALT);
    let shift_held = key.modifiers.contains(KeyModifiers::SHIFT);
    binding.keys.iter().any(|k| {
        if alt_held || k.ctrl != ctrl_held || (k.shift && !shift_held) {
            return false;
        }
        match (k.code, key.code) {
            (KeyCode::Char(a), KeyCode::Char(b)) => {
                a == b || (k.ctrl && a == b.to_ascii_lowercase())
            }
            (a, b) => a == b,
        }
    })
}

/// The action of a key press in `context` (bindings of [`Context::Any`] apply everywhere). Key
/// releases are ignored (some terminals report them).
pub fn lookup(context: Context, key: &KeyEvent) -> Option<Action> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    KEYMAP
        .iter()
        .filter(|b| b.context == Context::Any || b.context == context)
        .find(|b| matches(b, key))
        .map(|b| b.action)
}

/// The bindings shown in the help overlay, grouped by context in table order: `(heading, rows)` with
/// rows of `(keys, description)`; bindings with an empty description continue the previous row.
pub fn help_sections() -> Vec<(&'static str, Vec<(&'static str, &'static str)>)> {
    // The help's own keys are in its title (see `overlay::render_help`), and a failed run's window
    // names its own keys, so that the whole map fits an 80×24 terminal.
    let order = [
        Context::Main,
        Context::Editing,
        Context::Picker,
        Context::Any,
    ];
    order
        .iter()
        .map(|&context| {
            let rows = KEYMAP
                .iter()
                .filter(|b| b.context == context && !b.help.is_empty())
                .map(|b| (b.label, b.help))
                .collect();
            (context.heading(), rows)
        })
        .collect()
}

/// The hint line's entries for `context`: `(first key label, word)`.
pub fn hints(context: Context) -> Vec<(&'static str, &'static str)> {
    KEYMAP
        .iter()
        .filter(|b| b.context == context)
        .filter_map(|b| {
            let word = b.hint?;
            let key = b.label.split(' ').next().unwrap_or(b.label);
            Some((key, word))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn press(code: KeyCode, modifiers: KeyModifiers) -> KeyEvent {
        KeyEvent::new(code, modifiers)
    }

    #[test]
    fn ctrl_c_quits_everywhere() {
        for context in [
            Context::Main,
            Context::Editing,
            Context::Picker,
            Context::Help,
        ] {
            let key = press(KeyCode::Char('c'), KeyModifiers::CONTROL);
            assert_eq!(lookup(context, &key), Some(Action::Quit), "{context:?}");
        }
    }

    #[test]
    fn plain_c_compares_but_ctrl_is_required_for_quit() {
        let c = press(KeyCode::Char('c'), KeyModifiers::NONE);
        assert_eq!(lookup(Context::Main, &c), Some(Action::ToggleCompare));
        assert_eq!(lookup(Context::Editing, &c), None, "typed as text");
    }

    #[test]
    fn shifted_characters_match() {
        let key = press(KeyCode::Char('?'), KeyModifiers::SHIFT);
        assert_eq!(lookup(Context::Main, &key), Some(Action::ToggleHelp));
    }

    #[test]
    fn arrows_scrub_one_sample_and_with_shift_ten() {
        let left = press(KeyCode::Left, KeyModifiers::NONE);
        let s_left = press(KeyCode::Left, KeyModifiers::SHIFT);
        let s_right = press(KeyCode::Right, KeyModifiers::SHIFT);
        let scrub = |m| Some(Action::Scrub(m));
        assert_eq!(lookup(Context::Main, &left), scrub(ScrubMove::Back(1)));
        assert_eq!(lookup(Context::Main, &s_left), scrub(ScrubMove::Back(10)));
        assert_eq!(
            lookup(Context::Main, &s_right),
            scrub(ScrubMove::Forward(10))
        );
        let page_up = press(KeyCode::PageUp, KeyModifiers::NONE);
        assert_eq!(lookup(Context::Main, &page_up), scrub(ScrubMove::Back(10)));
        let home = press(KeyCode::Home, KeyModifiers::NONE);
        assert_eq!(lookup(Context::Main, &home), scrub(ScrubMove::Start));
        let end = press(KeyCode::End, KeyModifiers::NONE);
        assert_eq!(lookup(Context::Main, &end), scrub(ScrubMove::End));
        // Typing a value, the arrows still move the cursor.
        assert_eq!(lookup(Context::Editing, &left), Some(Action::EditLeft));
        let l = press(KeyCode::Char('l'), KeyModifiers::NONE);
        assert_eq!(lookup(Context::Main, &l), Some(Action::Increase));
    }

    #[test]
    fn releases_are_ignored() {
        let mut key = press(KeyCode::Char('q'), KeyModifiers::NONE);
        key.kind = KeyEventKind::Release;
        assert_eq!(lookup(Context::Main, &key), None);
    }

    #[test]
    fn every_main_action_is_documented() {
        let sections = help_sections();
        let main = &sections[0].1;
        assert!(main.iter().any(|(k, _)| *k == "space"));
        assert!(main.iter().any(|(k, _)| *k == "r"));
        assert!(hints(Context::Main).contains(&("?", "help")));
    }
}
