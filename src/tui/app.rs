//! The explorer's state and how input changes it: pure functions from keys, mouse events and runner
//! updates to a new state plus a list of [`Effect`]s for the event loop to carry out. Nothing here
//! touches the terminal, the clock (times are passed in) or the file system, so it is tested directly.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers, MouseEvent, MouseEventKind};
use ratatui::layout::{Position, Rect};

use super::form::{FieldId, Form, InputRequest, Problem};
use super::heatmap::Heatmap;
use super::history::{FrameRing, Timeline, DEFAULT_CAP_MB};
use super::keymap::{self, Action, Context};
pub use super::keymap::{ScrubMove, View};
use super::theme::Theme;
use crate::config::{presets, Scenario};
use crate::export::maps::difference;
use crate::runner::{
    Command, NoReport, Report, RunFailure, RunInfo, RunState, RunStats, StateEncoder, Update,
};
use crate::snapshot::{Grid, Snapshot};

/// A window over the main screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Overlay {
    /// None.
    #[default]
    None,
    /// The key bindings.
    Help,
    /// The preset list, with the selected row.
    Presets {
        /// Index into [`presets::PRESETS`].
        selected: usize,
    },
    /// A failed run's message whole, what was edited, and the fix ([`super::failure`]).
    Failure(Target),
}

/// Which simulation thread a command or update concerns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Target {
    /// The main run.
    Main,
    /// Compare mode: the PMB run.
    Pmb,
    /// Compare mode: the rate-dependent run.
    Rate,
}

/// Something the event loop must do for the app.
#[derive(Debug, Clone)]
pub enum Effect {
    /// Send a command to a runner (compare runners are spawned on their first command).
    Send(Target, Command),
    /// End compare mode: drop the two compare runners.
    StopCompare,
    /// Write an export folder in the background; report back with [`App::on_export_done`].
    WriteExport(ExportJob),
    /// Stop the export being written (the user quit twice): the writer removes its partial folder
    /// and reports back with [`App::on_export_done`].
    AbandonExport,
    /// Give the terminal back and stop the process until it is continued (Ctrl-Z, as SIGTSTP).
    Suspend,
}

/// What to export: one report (or two in compare mode) and a folder name stem; or a past frame.
#[derive(Debug, Clone)]
pub struct ExportJob {
    /// Folder name stem, e.g. the preset name (a timestamp is appended).
    pub name: String,
    /// `(label, report)`: one part with an empty label, or `pmb` and `rate` in compare mode. Reports
    /// asked with [`Command::ReportState`] carry the node state for `state.vtu`.
    pub parts: Vec<(String, Report)>,
    /// A past frame (scrubbed back, or a recorded run): only its maps and time series up to it are
    /// written (no summary, no `state.vtu`: the full state of a past instant is not kept).
    pub past: Option<PastFrame>,
}

/// A past frame to export: the scenario of its run and the frame.
#[derive(Debug, Clone)]
pub struct PastFrame {
    /// The run's scenario (for `preset.toml` and the ply labels).
    pub scenario: Box<Scenario>,
    /// The frame shown.
    pub snapshot: Arc<Snapshot>,
}

/// The frame shown instead of the present (scrubbing).
#[derive(Debug, Clone)]
pub struct Scrub {
    /// Its index in the [`Timeline`] (sample number).
    pub index: usize,
    /// The full snapshot of that frame.
    pub snapshot: Arc<Snapshot>,
}

/// What the app shows when it is a recorded run (`pdimpact view RUN_DIR`) rather than a live one.
#[derive(Debug, Clone, PartialEq)]
pub struct Recorded {
    /// The run folder.
    pub dir: PathBuf,
    /// Size of its `frames.bin` (bytes).
    pub frames_bytes: u64,
    /// The run was stopped before its end.
    pub interrupted: bool,
    /// Why the run failed, if it did.
    pub failure: Option<String>,
}

/// Steps per second measured from the step counts of snapshots and the wall time they arrived at.
#[derive(Debug, Clone, Default)]
pub struct SpeedMeter {
    points: VecDeque<(Instant, u64)>,
}

/// Time span over which [`SpeedMeter`] averages.
const SPEED_WINDOW: Duration = Duration::from_secs(3);

impl SpeedMeter {
    /// Record that the run was at `step` at `at`.
    pub fn push(&mut self, at: Instant, step: u64) {
        if self.points.back().is_some_and(|&(_, s)| s > step) {
            self.points.clear();
        }
        self.points.push_back((at, step));
        while self.points.len() > 2
            && self
                .points
                .front()
                .is_some_and(|&(t, _)| at.duration_since(t) > SPEED_WINDOW)
        {
            self.points.pop_front();
        }
    }

    /// Forget everything (a new run, or a pause: the time not stepping must not count).
    pub fn reset(&mut self) {
        self.points.clear();
    }

    /// Steps per second over the window, once two points are at least 0.2 s apart.
    pub fn steps_per_s(&self) -> Option<f64> {
        let (t0, s0) = *self.points.front()?;
        let (t1, s1) = *self.points.back()?;
        let dt = t1.duration_since(t0).as_secs_f64();
        (dt >= 0.2 && s1 > s0).then(|| (s1 - s0) as f64 / dt)
    }
}

/// What the app knows about one simulation thread.
#[derive(Debug, Clone)]
pub struct RunView {
    /// Run id of the run shown; updates of other runs are dropped.
    pub run_id: u64,
    /// The scenario of that run.
    pub scenario: Scenario,
    /// What the thread last said it was doing.
    pub state: RunState,
    /// The latest snapshot of the run.
    pub snapshot: Option<Arc<Snapshot>>,
    /// Facts about the run.
    pub info: Option<Arc<RunInfo>>,
    /// Wall-time accounting of the runner.
    pub stats: RunStats,
    /// Steps per second, measured here.
    pub speed: SpeedMeter,
    /// Whether the user wants it to run (space toggles this; the runner's state follows).
    pub wants_running: bool,
    /// Updates dropped because they belonged to an older run.
    pub stale_dropped: u64,
    /// Compare mode: paused to let the other run catch up (not by the user).
    pub held: bool,
    /// Compare mode: a single step sent to catch up, from this step, not yet seen done.
    pub step_in_flight: Option<u64>,
}

impl RunView {
    /// A view of a run about to start.
    pub fn new(run_id: u64, scenario: Scenario) -> RunView {
        RunView {
            run_id,
            scenario,
            state: RunState::Building,
            snapshot: None,
            info: None,
            stats: RunStats::default(),
            speed: SpeedMeter::default(),
            wants_running: true,
            stale_dropped: 0,
            held: false,
            step_in_flight: None,
        }
    }

    /// Take an update if it belongs to the run shown; returns whether it did.
    pub fn accept(&mut self, update: Update, now: Instant) -> bool {
        if update.run_id != self.run_id {
            self.stale_dropped += 1;
            return false;
        }
        if update.state == RunState::Running {
            if let Some(s) = &update.snapshot {
                self.speed.push(now, s.step);
            }
        } else {
            self.speed.reset();
        }
        if update.snapshot.is_some() {
            self.snapshot = update.snapshot;
        }
        if update.info.is_some() {
            self.info = update.info;
        }
        self.state = update.state;
        self.stats = update.stats;
        true
    }

    /// The run's failure, if it failed.
    pub fn failure(&self) -> Option<&RunFailure> {
        match &self.state {
            RunState::Failed(f) => Some(f),
            _ => None,
        }
    }
}

/// Compare mode: the same case with PMB and with rate-dependent bonds.
#[derive(Debug, Clone)]
pub struct Compare {
    /// The PMB run (χ = 0).
    pub pmb: RunView,
    /// The rate-dependent run.
    pub rate: RunView,
    /// Whether the main run was running when compare mode started (it is paused meanwhile).
    resume_main: bool,
}

/// Where a heat map comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Source {
    /// The main run.
    Main,
    /// Compare mode: PMB.
    Pmb,
    /// Compare mode: rate.
    Rate,
    /// Compare mode: rate − PMB.
    Difference,
}

/// Which grid of a snapshot a heat map shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Layer {
    /// Top (impacted) face.
    Top,
    /// Bottom face.
    Bottom,
    /// Unrolled edge slice.
    Edge,
    /// Diametral cross-section.
    Cross,
    /// Delamination of interface k|k+1.
    Delamination(usize),
}

/// A heat map on screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MapId {
    /// Whose data.
    pub source: Source,
    /// Which grid.
    pub layer: Layer,
}

/// Where the last frame drew the things the mouse can point at.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Hitboxes {
    /// Heat maps: id, the area given to the widget, and its vertical stretch.
    pub maps: Vec<(MapId, Rect, u16)>,
    /// Parameter rows.
    pub fields: Vec<(FieldId, Rect)>,
    /// Preset list rows (index into the preset list).
    pub presets: Vec<(usize, Rect)>,
}

/// The grid cell under the mouse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Hover {
    /// The heat map.
    pub map: MapId,
    /// Grid cell `(col, row)`, row 0 at the bottom.
    pub cell: (usize, usize),
}

/// A message in the bottom line until the next key press.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Notice {
    /// The text.
    pub text: String,
    /// Whether it reports a problem.
    pub error: bool,
}

/// An export waiting for its reports.
#[derive(Debug, Clone)]
struct PendingExport {
    waiting: Vec<(Target, u64)>,
    parts: Vec<(String, Report)>,
}

/// The whole state of the explorer.
#[derive(Debug, Clone)]
pub struct App {
    /// Styles for the colour depth in use.
    pub theme: Theme,
    /// The parameter editor.
    pub form: Form,
    /// The scenario the form was last applied with (what `r` started).
    pub applied: Scenario,
    /// The main run.
    pub main: RunView,
    /// Compare mode, when on.
    pub compare: Option<Compare>,
    /// The main area's content.
    pub view: View,
    /// The open overlay.
    pub overlay: Overlay,
    /// The cell under the mouse.
    pub hover: Option<Hover>,
    /// The message in the bottom line.
    pub notice: Option<Notice>,
    /// Where the last frame put things (set by the event loop after drawing).
    pub hitboxes: Hitboxes,
    /// Set when the state changed in a way that needs a redraw; the event loop clears it.
    pub dirty: bool,
    /// Set when the explorer may end now: the user asked to quit and no export is being written
    /// (see [`App::request_quit`]).
    pub quit: bool,
    /// The past frames of the main run (the live ring, or a recorded run's frames).
    pub timeline: Timeline,
    /// The past frame shown, when scrubbed away from the present.
    pub scrub: Option<Scrub>,
    /// A recorded run's folder: the app only views it (no runner) until `r` runs its case live.
    pub recorded: Option<Recorded>,
    /// Memory cap of the live ring of past frames (bytes).
    history_cap: usize,
    next_run_id: u64,
    pending_export: Option<PendingExport>,
    /// Simulated time (µs) of the export being written, for the notice when it is done.
    export_time_us: Option<f64>,
    /// The export being written is of a past frame (maps only).
    export_past: bool,
    /// An export folder is being written (between [`Effect::WriteExport`] and
    /// [`App::on_export_done`]).
    writing_export: bool,
    /// A quit asked for while an export was in progress.
    quit_request: QuitRequest,
}

/// Where a quit asked for during an export stands (see [`App::request_quit`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum QuitRequest {
    /// No quit asked for, or none pending.
    None,
    /// Quit once the export is done.
    AfterExport,
    /// Asked twice: the export is abandoned; quit once the writer has cleaned up.
    Abandoned,
}

impl App {
    /// An app about to run `scenario` (loaded from `preset` with the command line's `overrides`).
    /// Carry out [`App::start`]'s effects to start it.
    pub fn new(theme: Theme, preset: &str, overrides: &[String], scenario: Scenario) -> App {
        App {
            theme,
            form: Form::new(preset, overrides, &scenario),
            applied: scenario.clone(),
            main: RunView::new(1, scenario),
            compare: None,
            view: View::Faces,
            overlay: Overlay::None,
            hover: None,
            notice: None,
            hitboxes: Hitboxes::default(),
            dirty: true,
            quit: false,
            timeline: Timeline::Live(FrameRing::new(DEFAULT_CAP_MB << 20)),
            scrub: None,
            recorded: None,
            history_cap: DEFAULT_CAP_MB << 20,
            next_run_id: 2,
            pending_export: None,
            export_time_us: None,
            export_past: false,
            writing_export: false,
            quit_request: QuitRequest::None,
        }
    }

    /// The same app with a live frame ring of at most `mb` MB (default [`DEFAULT_CAP_MB`]).
    pub fn with_history_cap_mb(mut self, mb: usize) -> App {
        self.history_cap = mb << 20;
        self.timeline = Timeline::Live(FrameRing::new(self.history_cap));
        self
    }

    /// The effects that start the main run (none for a recorded run).
    pub fn start(&self) -> Vec<Effect> {
        if self.recorded.is_some() {
            return Vec::new();
        }
        vec![Effect::Send(
            Target::Main,
            Command::Restart(Box::new(self.main.scenario.clone()), self.main.run_id),
        )]
    }

    fn new_run_id(&mut self) -> u64 {
        let id = self.next_run_id;
        self.next_run_id += 1;
        id
    }

    /// The run view of a target (`None` for a compare target outside compare mode).
    pub fn run(&self, target: Target) -> Option<&RunView> {
        match target {
            Target::Main => Some(&self.main),
            Target::Pmb => self.compare.as_ref().map(|c| &c.pmb),
            Target::Rate => self.compare.as_ref().map(|c| &c.rate),
        }
    }

    fn run_mut(&mut self, target: Target) -> Option<&mut RunView> {
        match target {
            Target::Main => Some(&mut self.main),
            Target::Pmb => self.compare.as_mut().map(|c| &mut c.pmb),
            Target::Rate => self.compare.as_mut().map(|c| &mut c.rate),
        }
    }

    /// The targets the run keys act on: the main run, or both compare runs.
    fn active_targets(&self) -> Vec<Target> {
        if self.compare.is_some() {
            vec![Target::Pmb, Target::Rate]
        } else {
            vec![Target::Main]
        }
    }

    /// Where keys go now.
    pub fn context(&self) -> Context {
        if self.form.editing.is_some() {
            Context::Editing
        } else {
            match self.overlay {
                Overlay::Help => Context::Help,
                Overlay::Presets { .. } => Context::Picker,
                Overlay::Failure(_) => Context::Failure,
                Overlay::None => Context::Main,
            }
        }
    }

    fn say(&mut self, text: impl Into<String>, error: bool) {
        self.notice = Some(Notice {
            text: text.into(),
            error,
        });
    }

    /// A key press.
    pub fn handle_key(&mut self, key: &KeyEvent) -> Vec<Effect> {
        let context = self.context();
        let Some(action) = keymap::lookup(context, key) else {
            if context == Context::Editing {
                if let KeyCode::Char(c) = key.code {
                    if !key
                        .modifiers
                        .intersects(KeyModifiers::CONTROL | KeyModifiers::ALT)
                    {
                        if let Some(input) = self.form.editing.as_mut() {
                            input.handle(InputRequest::InsertChar(c));
                            self.dirty = true;
                        }
                    }
                }
            }
            return Vec::new();
        };
        self.notice = None;
        self.dirty = true;
        self.apply(action)
    }

    /// The main run's snapshot on screen: the scrubbed-to frame, or the present.
    pub fn shown(&self) -> Option<&Arc<Snapshot>> {
        self.scrub
            .as_ref()
            .map(|s| &s.snapshot)
            .or(self.main.snapshot.as_ref())
    }

    /// Simulated time computed so far by the main run (s): its newest snapshot's.
    pub fn computed_time_s(&self) -> Option<f64> {
        self.main.snapshot.as_ref().map(|s| s.time_s)
    }

    /// A frame of the main run's sample steps from its runner: kept in the live ring (frames of other
    /// runs, of compare runs, or of a recorded app are dropped).
    pub fn on_frame(&mut self, target: Target, frame: Arc<Snapshot>) {
        if target != Target::Main || frame.run_id != self.main.run_id {
            return;
        }
        if let Timeline::Live(ring) = &mut self.timeline {
            ring.push(frame);
            self.dirty = true;
        }
    }

    /// Move through the past frames: see [`ScrubMove`]. The simulation is not touched; the present
    /// goes on being computed (and shown again with End or by stepping forward past the last frame).
    fn scrub(&mut self, m: ScrubMove) {
        if self.compare.is_some() {
            self.say(
                "scrubbing shows the main run: c leaves compare mode first",
                false,
            );
            return;
        }
        let range = self.timeline.range();
        if range.is_empty() {
            self.say("no samples recorded yet", false);
            return;
        }
        let last = range.end - 1;
        // The present is the last frame when they are the same instant, else one position after it.
        let present_is_last = match self.computed_time_s() {
            Some(t) => self.timeline.time_s(last).map(f64::to_bits) == Some(t.to_bits()),
            None => true,
        };
        let present = if present_is_last { last } else { last + 1 };
        let pos = self.scrub.as_ref().map_or(present, |s| s.index);
        let target = match m {
            ScrubMove::Back(n) => pos.saturating_sub(n).max(range.start),
            ScrubMove::Forward(n) => pos.saturating_add(n).min(present),
            ScrubMove::Start => range.start,
            ScrubMove::End => present,
        };
        self.hover = None;
        if target == present {
            self.scrub = None;
            return;
        }
        if self.scrub.as_ref().is_some_and(|s| s.index == target) {
            return;
        }
        let latest = self.main.snapshot.as_deref();
        match self.timeline.snapshot(target, latest) {
            Ok(Some(snapshot)) => {
                self.scrub = Some(Scrub {
                    index: target,
                    snapshot: Arc::new(snapshot),
                })
            }
            Ok(None) => {}
            Err(e) => self.say(e, true),
        }
    }

    /// The notice for a run key pressed in a recorded run.
    fn recorded_only(&mut self) -> Vec<Effect> {
        let dir = self
            .recorded
            .as_ref()
            .map_or(String::new(), |r| r.dir.display().to_string());
        self.say(
            format!(
                "a recorded run: r runs its case live with the edits (or pdimpact run --from {dir})"
            ),
            false,
        );
        Vec::new()
    }

    /// Carry out an action (what a key is bound to): the run keys answer with effects, the keys that
    /// only change what is shown or edited do not.
    pub fn apply(&mut self, action: Action) -> Vec<Effect> {
        match action {
            Action::Quit => self.request_quit(),
            Action::Suspend => vec![Effect::Suspend],
            Action::TogglePause | Action::Step | Action::ToggleCompare
                if self.recorded.is_some() =>
            {
                self.recorded_only()
            }
            Action::ShowFailure => {
                match super::failure::failed_target(self) {
                    Some(t) => self.overlay = Overlay::Failure(t),
                    None => self.say("no run has failed", false),
                }
                Vec::new()
            }
            Action::AutoTimeStep => self.auto_time_step(),
            Action::TogglePause => self.toggle_pause(),
            Action::Step => self.step(),
            Action::Restart => self.restart(),
            Action::ToggleCompare => self.toggle_compare(),
            Action::Export => self.export(),
            Action::Scrub(m) => {
                self.scrub(m);
                Vec::new()
            }
            Action::ToggleHelp
            | Action::NextView
            | Action::ShowView(_)
            | Action::CloseOverlay
            | Action::OpenPresets
            | Action::PickerUp
            | Action::PickerDown
            | Action::PickerChoose => {
                self.navigate(action);
                Vec::new()
            }
            Action::FocusNext
            | Action::FocusPrev
            | Action::Increase
            | Action::Decrease
            | Action::Activate
            | Action::Revert => {
                self.edit_form(action);
                Vec::new()
            }
            Action::EditCommit
            | Action::EditCancel
            | Action::EditLeft
            | Action::EditRight
            | Action::EditHome
            | Action::EditEnd
            | Action::EditBackspace
            | Action::EditDelete
            | Action::EditDeleteWord
            | Action::EditClear => {
                self.edit_value(action);
                Vec::new()
            }
        }
    }

    /// One step of the main run or of both compare runs, which stop running.
    fn step(&mut self) -> Vec<Effect> {
        self.active_targets()
            .into_iter()
            .map(|t| {
                if let Some(run) = self.run_mut(t) {
                    run.wants_running = false;
                    run.held = false;
                }
                Effect::Send(t, Command::Step)
            })
            .collect()
    }

    /// What is shown: the help, the view, the preset list and its selection.
    fn navigate(&mut self, action: Action) {
        match action {
            Action::ToggleHelp => {
                self.overlay = if self.overlay == Overlay::Help {
                    Overlay::None
                } else {
                    Overlay::Help
                };
            }
            Action::NextView => {
                self.view = self.view.next();
                self.hover = None;
            }
            Action::ShowView(v) => {
                self.view = v;
                self.hover = None;
            }
            Action::CloseOverlay => self.overlay = Overlay::None,
            Action::OpenPresets => self.open_presets(),
            Action::PickerUp | Action::PickerDown => {
                if let Overlay::Presets { selected } = &mut self.overlay {
                    let n = presets::PRESETS.len().max(1);
                    *selected = if action == Action::PickerUp {
                        (*selected + n - 1) % n
                    } else {
                        (*selected + 1) % n
                    };
                }
            }
            Action::PickerChoose => {
                if let Overlay::Presets { selected } = self.overlay {
                    self.choose_preset(selected);
                }
            }
            // Not a navigation key: `apply` routes it elsewhere.
            _ => {}
        }
    }

    /// The parameter form: focus, nudging a value, opening a field, reverting the edits.
    fn edit_form(&mut self, action: Action) {
        match action {
            Action::FocusNext => self.form.move_focus(1),
            Action::FocusPrev => self.form.move_focus(-1),
            Action::Increase => self.form.nudge(true),
            Action::Decrease => self.form.nudge(false),
            Action::Activate => {
                if self.form.focus == FieldId::Preset {
                    self.open_presets();
                } else if !self.form.activate() {
                    self.say(
                        "this plate is isotropic: it has no ply stack (choose a laminate preset)",
                        true,
                    );
                }
            }
            Action::Revert => self.form.revert(),
            // Not a form key: `apply` routes it elsewhere.
            _ => {}
        }
    }

    /// Typing a value: commit, cancel, or a line-editor request.
    fn edit_value(&mut self, action: Action) {
        match action {
            Action::EditCommit => self.form.commit_edit(),
            Action::EditCancel => self.form.cancel_edit(),
            _ => {
                if let (Some(input), Some(request)) =
                    (self.form.editing.as_mut(), edit_request(action))
                {
                    input.handle(request);
                }
            }
        }
    }

    fn open_presets(&mut self) {
        let selected = presets::PRESETS
            .iter()
            .position(|(n, _)| *n == self.form.preset())
            .unwrap_or(0);
        self.overlay = Overlay::Presets { selected };
    }

    fn choose_preset(&mut self, index: usize) {
        if let Some((name, _)) = presets::PRESETS.get(index) {
            self.form.choose_preset(name);
            self.form.focus = FieldId::Preset;
            self.say(
                format!("preset {name} loaded into the form: r runs it"),
                false,
            );
        }
        self.overlay = Overlay::None;
    }

    fn toggle_pause(&mut self) -> Vec<Effect> {
        let live: Vec<Target> = self
            .active_targets()
            .into_iter()
            .filter(|&t| {
                self.run(t)
                    .is_some_and(|r| !matches!(r.state, RunState::Finished | RunState::Failed(_)))
            })
            .collect();
        if live.is_empty() {
            match self.main.failure().filter(|_| self.compare.is_none()) {
                Some(_) => self.say("the run failed: fix the parameters and press r", true),
                None => self.say("the run has finished: r starts it again", false),
            }
            return Vec::new();
        }
        let resume = !live
            .iter()
            .any(|&t| self.run(t).is_some_and(|r| r.wants_running));
        let mut effects = Vec::new();
        for target in live {
            if let Some(run) = self.run_mut(target) {
                run.wants_running = resume;
                run.held = false;
            }
            let command = if resume {
                Command::Resume
            } else {
                Command::Pause
            };
            effects.push(Effect::Send(target, command));
        }
        effects
    }

    /// Keep the two compare runs at the same simulated time, so that their difference compares like
    /// with like: a run more than a sample interval ahead is held (paused) until the other catches up,
    /// and when the user has paused both, the one behind is single-stepped up to the other.
    fn pace_compare(&mut self) -> Vec<Effect> {
        let Some(c) = self.compare.as_mut() else {
            return Vec::new();
        };
        let step = |r: &RunView| r.snapshot.as_ref().map(|s| s.step);
        for r in [&mut c.pmb, &mut c.rate] {
            let done = match (r.step_in_flight, step(r)) {
                (Some(from), Some(now)) => now > from || r.state != RunState::Paused,
                _ => true,
            };
            if done {
                r.step_in_flight = None;
            }
        }
        let (Some(sp), Some(sr)) = (step(&c.pmb), step(&c.rate)) else {
            return Vec::new();
        };
        let lead_max = c.rate.scenario.spec.run.sample_every_steps.max(1);
        let active = |r: &RunView| matches!(r.state, RunState::Running | RunState::Building);
        let mut effects = Vec::new();
        for (leader_target, leader_step, lagger_step) in
            [(Target::Pmb, sp, sr), (Target::Rate, sr, sp)]
        {
            let (leader, lagger) = match leader_target {
                Target::Pmb => (&mut c.pmb, &mut c.rate),
                _ => (&mut c.rate, &mut c.pmb),
            };
            let lagger_target = if leader_target == Target::Pmb {
                Target::Rate
            } else {
                Target::Pmb
            };
            if leader.wants_running
                && leader.state == RunState::Running
                && !leader.held
                && leader_step > lagger_step + lead_max
                && active(lagger)
            {
                leader.held = true;
                effects.push(Effect::Send(leader_target, Command::Pause));
            } else if leader.held && (lagger_step >= leader_step || !active(lagger)) {
                leader.held = false;
                if leader.wants_running {
                    effects.push(Effect::Send(leader_target, Command::Resume));
                }
            } else if !leader.wants_running
                && !lagger.wants_running
                && leader.state == RunState::Paused
                && lagger.state == RunState::Paused
                && lagger_step < leader_step
                && lagger.step_in_flight.is_none()
            {
                lagger.step_in_flight = Some(lagger_step);
                effects.push(Effect::Send(lagger_target, Command::Step));
            }
        }
        effects
    }

    /// The failure window's `a`: `run.dt_s = "auto"` and run again, when the failure shown is a time
    /// step too large for the case.
    fn auto_time_step(&mut self) -> Vec<Effect> {
        let target = match self.overlay {
            Overlay::Failure(t) => Some(t),
            _ => super::failure::failed_target(self),
        };
        self.overlay = Overlay::None;
        let fixable = target
            .and_then(|t| super::failure::explain(self, t))
            .is_some_and(|e| e.fix == Some(super::failure::Fix::AutoTimeStep));
        if !fixable {
            self.say(
                "this failure is not about the time step: a does nothing here",
                false,
            );
            return Vec::new();
        }
        self.form.set_extra("run.dt_s", "auto");
        let effects = self.restart();
        if !effects.is_empty() {
            self.say(
                "run.dt_s = \"auto\": 0.8 × Δt_crit of the case (the status line shows the Δt chosen)",
                false,
            );
        }
        effects
    }

    /// The notice for a form problem that blocks a restart or compare.
    fn refuse(&mut self, what: &str, problem: &Problem) {
        if let Some(field) = problem.field() {
            self.form.focus = field;
        }
        let first = problem.lines().into_iter().next().unwrap_or_default();
        self.say(format!("cannot {what}: {first}"), true);
    }

    fn restart(&mut self) -> Vec<Effect> {
        if matches!(self.overlay, Overlay::Failure(_)) {
            self.overlay = Overlay::None;
        }
        let scenario = match self.form.scenario() {
            Ok(s) => s,
            Err(p) => {
                self.refuse("restart", &p);
                return Vec::new();
            }
        };
        self.form.set_applied(&scenario);
        self.applied = scenario.clone();
        self.hover = None;
        if self.recorded.take().is_some() {
            // The recorded run's case, with the edits, runs live from here: its frames give way to
            // the live ring.
            self.timeline = Timeline::Live(FrameRing::new(self.history_cap));
            self.say(
                format!(
                    "running {} live with the edits (the preset as this pdimpact has it); the \
                     recorded run is no longer shown",
                    scenario.name
                ),
                false,
            );
        }
        if let Some(resume) = self.compare.as_ref().map(|c| c.resume_main) {
            return match self.compare_scenarios() {
                Ok((pmb, rate)) => self.start_compare(pmb, rate, resume),
                Err(p) => {
                    self.refuse("compare", &p);
                    Vec::new()
                }
            };
        }
        let id = self.new_run_id();
        self.main = RunView::new(id, scenario.clone());
        self.scrub = None;
        vec![Effect::Send(
            Target::Main,
            Command::Restart(Box::new(scenario), id),
        )]
    }

    /// The PMB and rate variants of the edited case.
    fn compare_scenarios(&self) -> Result<(Scenario, Scenario), Problem> {
        let pmb = self
            .form
            .scenario_with(&["model.constitutive=pmb".to_string()])?;
        let rate = self
            .form
            .scenario_with(&["model.constitutive=rate".to_string()])?;
        Ok((pmb, rate))
    }

    /// Start (or restart) the two compare runs.
    fn start_compare(&mut self, pmb: Scenario, rate: Scenario, resume_main: bool) -> Vec<Effect> {
        let (id_pmb, id_rate) = (self.new_run_id(), self.new_run_id());
        self.compare = Some(Compare {
            pmb: RunView::new(id_pmb, pmb.clone()),
            rate: RunView::new(id_rate, rate.clone()),
            resume_main,
        });
        vec![
            Effect::Send(Target::Pmb, Command::Restart(Box::new(pmb), id_pmb)),
            Effect::Send(Target::Rate, Command::Restart(Box::new(rate), id_rate)),
        ]
    }

    fn toggle_compare(&mut self) -> Vec<Effect> {
        self.hover = None;
        match self.compare.take() {
            None => {
                let (pmb, rate) = match self.compare_scenarios() {
                    Ok(pair) => pair,
                    Err(p) => {
                        self.refuse("compare", &p);
                        return Vec::new();
                    }
                };
                let mut effects = Vec::new();
                self.scrub = None;
                let resume = self.main.wants_running
                    && matches!(self.main.state, RunState::Running | RunState::Building);
                if resume {
                    // The two compare runs get the cores; the main run waits.
                    self.main.wants_running = false;
                    effects.push(Effect::Send(Target::Main, Command::Pause));
                }
                effects.extend(self.start_compare(pmb, rate, resume));
                self.say(
                    "compare mode: the case with PMB and with rate bonds; c leaves",
                    false,
                );
                effects
            }
            Some(compare) => {
                let mut effects = vec![Effect::StopCompare];
                if self.main.scenario != self.applied {
                    // The case was edited and restarted in compare mode: run it.
                    let id = self.new_run_id();
                    self.main = RunView::new(id, self.applied.clone());
                    self.scrub = None;
                    effects.push(Effect::Send(
                        Target::Main,
                        Command::Restart(Box::new(self.applied.clone()), id),
                    ));
                } else if compare.resume_main {
                    self.main.wants_running = true;
                    effects.push(Effect::Send(Target::Main, Command::Resume));
                }
                effects
            }
        }
    }

    /// Whether an export has been asked for and its folder is not yet complete (waiting for the
    /// runners' state, or being written).
    pub fn export_in_progress(&self) -> bool {
        self.pending_export.is_some() || self.writing_export
    }

    /// Whether a second quit request has abandoned the export being written (the explorer ends
    /// when the writer has cleaned up).
    pub fn abandoning(&self) -> bool {
        self.quit_request == QuitRequest::Abandoned
    }

    /// The user (a quit key) or a signal asked to end the explorer. With no export in progress it
    /// ends at once ([`App::quit`]). Otherwise it ends when the export is done, so that an export is
    /// never lost half written; a second request abandons the export (the writer removes its partial
    /// folder) and ends when the writer has cleaned up.
    pub fn request_quit(&mut self) -> Vec<Effect> {
        self.dirty = true;
        if !self.export_in_progress() {
            self.quit = true;
            return Vec::new();
        }
        match self.quit_request {
            QuitRequest::None => {
                self.quit_request = QuitRequest::AfterExport;
                self.say(
                    "finishing the export before quitting (q again to abandon it)",
                    false,
                );
                Vec::new()
            }
            QuitRequest::AfterExport => {
                // An export still waiting for the runners has written nothing.
                self.quit_request = QuitRequest::Abandoned;
                self.pending_export = None;
                if self.writing_export {
                    self.say("abandoning the export…", true);
                    vec![Effect::AbandonExport]
                } else {
                    self.quit = true;
                    Vec::new()
                }
            }
            QuitRequest::Abandoned => Vec::new(),
        }
    }

    fn export(&mut self) -> Vec<Effect> {
        if self.quit_request != QuitRequest::None {
            return Vec::new();
        }
        if self.pending_export.is_some() {
            self.say("an export is already being written", false);
            return Vec::new();
        }
        let past = match (&self.scrub, &self.recorded) {
            (Some(s), _) => Some(s.snapshot.clone()),
            (None, Some(_)) => self.main.snapshot.clone(),
            (None, None) => None,
        };
        if let (Some(snapshot), None) = (past, &self.compare) {
            let t = snapshot.time_s * 1e6;
            self.export_time_us = Some(t);
            self.export_past = true;
            self.say(
                format!("t = {t:.2} µs is a past frame: only its maps and time series can be exported (state.vtu needs the live run's present: End)"),
                false,
            );
            self.writing_export = true;
            return vec![Effect::WriteExport(ExportJob {
                name: super::export::folder_name(&self.main.scenario),
                parts: Vec::new(),
                past: Some(PastFrame {
                    scenario: Box::new(self.main.scenario.clone()),
                    snapshot,
                }),
            })];
        }
        let targets = self.active_targets();
        let mut waiting = Vec::new();
        for &t in &targets {
            match self.run(t) {
                Some(run) if run.snapshot.is_some() => waiting.push((t, run.run_id)),
                _ => {
                    self.say("nothing to export yet: the run has not started", true);
                    return Vec::new();
                }
            }
        }
        self.pending_export = Some(PendingExport {
            waiting,
            parts: Vec::new(),
        });
        self.say("exporting…", false);
        let encoder = state_vtu_encoder();
        targets
            .into_iter()
            .map(|t| Effect::Send(t, Command::ReportState(encoder.clone())))
            .collect()
    }

    /// An answer to [`Command::Report`] from a runner.
    pub fn on_report(&mut self, target: Target, report: Result<Report, NoReport>) -> Vec<Effect> {
        let Some(pending) = self.pending_export.as_mut() else {
            return Vec::new();
        };
        self.dirty = true;
        let report = match report {
            Ok(r) => r,
            Err(no) => {
                self.pending_export = None;
                self.say(format!("export failed: {}", no.reason), true);
                self.quit |= self.quit_request != QuitRequest::None;
                return Vec::new();
            }
        };
        let Some(i) = pending
            .waiting
            .iter()
            .position(|&(t, id)| t == target && id == report.run_id)
        else {
            return Vec::new();
        };
        pending.waiting.remove(i);
        let label = match target {
            Target::Main => "",
            Target::Pmb => "pmb",
            Target::Rate => "rate",
        };
        pending.parts.push((label.to_string(), report));
        if !pending.waiting.is_empty() {
            return Vec::new();
        }
        let Some(done) = self.pending_export.take() else {
            return Vec::new();
        };
        self.export_time_us = done.parts.first().map(|(_, r)| r.snapshot.time_s * 1e6);
        self.export_past = false;
        // Named after the case actually run: the preset and the values that differ from it.
        let name = if done.parts.len() > 1 {
            format!("{}-compare", super::export::folder_name(&self.applied))
        } else {
            super::export::folder_name(&self.main.scenario)
        };
        self.writing_export = true;
        vec![Effect::WriteExport(ExportJob {
            name,
            parts: done.parts,
            past: None,
        })]
    }

    /// The export writer finished: where it wrote, or why it failed.
    pub fn on_export_done(&mut self, result: Result<PathBuf, String>) {
        self.dirty = true;
        self.writing_export = false;
        self.quit |= self.quit_request != QuitRequest::None;
        match result {
            Ok(dir) => {
                let at = self
                    .export_time_us
                    .map_or(String::new(), |t| format!(" (t = {t:.1} µs)"));
                let what = if self.export_past {
                    " (maps only: a past frame)"
                } else {
                    " with state.vtu"
                };
                self.say(format!("exported{at}{what} to {}/", dir.display()), false);
            }
            Err(e) => self.say(format!("export failed: {e}"), true),
        }
    }

    /// An update from a runner; updates of runs no longer shown are dropped. In compare mode the
    /// answer may be commands that keep the two runs in step.
    pub fn on_update(&mut self, target: Target, update: Update, now: Instant) -> Vec<Effect> {
        let Some(run) = self.run_mut(target) else {
            return Vec::new();
        };
        let had_failed = run.failure().is_some();
        if !run.accept(update, now) {
            return Vec::new();
        }
        let failed_now = !had_failed && run.failure().is_some();
        self.dirty = true;
        // A failure is shown whole at once, unless the user is typing or reading another window
        // (the hint line then says that `!` shows it).
        if failed_now && self.context() == Context::Main {
            self.overlay = Overlay::Failure(target);
        }
        if target == Target::Main {
            Vec::new()
        } else {
            self.pace_compare()
        }
    }

    /// A mouse event: hover over heat maps, wheel to change the focused value, click to focus.
    pub fn handle_mouse(&mut self, event: &MouseEvent) -> Vec<Effect> {
        let at = Position::new(event.column, event.row);
        match event.kind {
            MouseEventKind::Moved | MouseEventKind::Drag(_) => {
                let hover = self.hover_at(at);
                if hover != self.hover {
                    self.hover = hover;
                    self.dirty = true;
                }
            }
            MouseEventKind::ScrollUp | MouseEventKind::ScrollDown => {
                if self.context() != Context::Main {
                    return Vec::new();
                }
                if let Some(&(field, _)) = self.hitboxes.fields.iter().find(|(_, r)| r.contains(at))
                {
                    self.form.editing = None;
                    self.form.focus = field;
                }
                self.form.nudge(event.kind == MouseEventKind::ScrollUp);
                self.dirty = true;
            }
            MouseEventKind::Down(_) => {
                if let Overlay::Presets { .. } = self.overlay {
                    if let Some(&(i, _)) =
                        self.hitboxes.presets.iter().find(|(_, r)| r.contains(at))
                    {
                        self.choose_preset(i);
                        self.dirty = true;
                    }
                    return Vec::new();
                }
                if self.context() != Context::Main {
                    return Vec::new();
                }
                if let Some(&(field, _)) = self.hitboxes.fields.iter().find(|(_, r)| r.contains(at))
                {
                    self.form.editing = None;
                    self.form.focus = field;
                    self.dirty = true;
                }
            }
            _ => {}
        }
        Vec::new()
    }

    /// The grid cell under a terminal position, if a heat map is there.
    pub fn hover_at(&self, at: Position) -> Option<Hover> {
        self.hitboxes
            .maps
            .iter()
            .filter(|(_, area, _)| area.contains(at))
            .find_map(|&(map, area, stretch)| {
                let grid = self.grid(map)?;
                let cell = Heatmap::new(&grid)
                    .y_stretch(stretch)
                    .cell_at(area, at.x, at.y)?;
                Some(Hover { map, cell })
            })
    }

    /// The snapshot a source shows (`None` for the difference, which is computed).
    pub fn snapshot(&self, source: Source) -> Option<&Arc<Snapshot>> {
        match source {
            Source::Main => self.shown(),
            Source::Pmb => self.compare.as_ref()?.pmb.snapshot.as_ref(),
            Source::Rate => self.compare.as_ref()?.rate.snapshot.as_ref(),
            Source::Difference => None,
        }
    }

    /// The grid a heat map shows (the difference is computed from the two compare snapshots).
    pub fn grid(&self, map: MapId) -> Option<Grid> {
        if map.source == Source::Difference {
            let a = layer_grid(self.snapshot(Source::Pmb)?, map.layer)?;
            let b = layer_grid(self.snapshot(Source::Rate)?, map.layer)?;
            return difference(a, b);
        }
        layer_grid(self.snapshot(map.source)?, map.layer).cloned()
    }
}

/// The encoder of `state.vtu` for [`Command::ReportState`]: the runner copies its node arrays
/// ([`NodeFields`](crate::export::NodeFields)), the export thread writes them as a binary VTU.
pub fn state_vtu_encoder() -> StateEncoder {
    use crate::export::{write_vtu_to, NodeFields, VtuFormat};
    StateEncoder(Arc::new(|sim| {
        let fields = NodeFields::of(sim);
        Box::new(move || {
            let mut bytes = Vec::new();
            write_vtu_to(&mut bytes, &fields.point_cloud(), VtuFormat::Binary)?;
            Ok(bytes)
        })
    }))
}

/// The line-editor request of a key bound while typing a value (the editing itself is `tui-input`'s).
fn edit_request(action: Action) -> Option<InputRequest> {
    Some(match action {
        Action::EditLeft => InputRequest::GoToPrevChar,
        Action::EditRight => InputRequest::GoToNextChar,
        Action::EditHome => InputRequest::GoToStart,
        Action::EditEnd => InputRequest::GoToEnd,
        Action::EditBackspace => InputRequest::DeletePrevChar,
        Action::EditDelete => InputRequest::DeleteNextChar,
        Action::EditDeleteWord => InputRequest::DeletePrevWord,
        Action::EditClear => InputRequest::DeleteLine,
        _ => return None,
    })
}

/// The grid of a layer of a snapshot.
pub fn layer_grid(s: &Snapshot, layer: Layer) -> Option<&Grid> {
    match layer {
        Layer::Top => Some(&s.top),
        Layer::Bottom => Some(&s.bottom),
        Layer::Edge => Some(&s.edge),
        Layer::Cross => Some(&s.cross_section),
        Layer::Delamination(k) => s.delamination.get(k),
    }
}
