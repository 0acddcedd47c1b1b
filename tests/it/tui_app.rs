//! The explorer's update logic as pure functions: keys and runner updates in, state and effects out.

use std::sync::Arc;
use std::time::{Duration, Instant};

use ratatui::crossterm::event::{
    KeyCode, KeyEvent, KeyModifiers, MouseButton, MouseEvent, MouseEventKind,
};

use pdimpact::config::{self, Constitutive};
use pdimpact::runner::{Command, RunFailure, RunState, RunStats, Update};
use pdimpact::snapshot::{Grid, Sample, Snapshot};
use pdimpact::tui::app::{App, Effect, Overlay, Target, View};
use pdimpact::tui::form::FieldId;
use pdimpact::tui::theme::Theme;

fn app() -> App {
    let scenario = config::load("small-plate", &[]).expect("preset");
    App::new(Theme::default(), "small-plate", &[], scenario)
}

fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

fn ch(c: char) -> KeyEvent {
    key(KeyCode::Char(c))
}

fn press(app: &mut App, keys: &[KeyEvent]) -> Vec<Effect> {
    keys.iter().flat_map(|k| app.handle_key(k)).collect()
}

/// A minimal snapshot of run `run_id` at `step`.
fn snapshot(run_id: u64, step: u64) -> Snapshot {
    let grid = Grid::empty(3, 3, 1e-3, 1e-3);
    Snapshot {
        run_id,
        step,
        time_s: step as f64 * 2e-7,
        end_time_s: 2e-5,
        dt_s: 2e-7,
        finished: false,
        current: Sample::default(),
        history: vec![Sample::default()],
        top: grid.clone(),
        bottom: grid.clone(),
        edge: grid.clone(),
        cross_section: grid,
        delamination: Vec::new(),
        delamination_mm2: Vec::new(),
    }
}

fn update(run_id: u64, step: u64, state: RunState) -> Update {
    Update {
        run_id,
        state,
        snapshot: Some(Arc::new(snapshot(run_id, step))),
        info: None,
        stats: RunStats::default(),
    }
}

fn commands(effects: &[Effect]) -> Vec<(Target, &Command)> {
    effects
        .iter()
        .filter_map(|e| match e {
            Effect::Send(t, c) => Some((*t, c)),
            _ => None,
        })
        .collect()
}

#[test]
fn start_restarts_the_main_run_with_id_1() {
    let app = app();
    let effects = app.start();
    match commands(&effects).as_slice() {
        [(Target::Main, Command::Restart(s, 1))] => assert_eq!(s.name, "small-plate"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn space_pauses_and_resumes() {
    let mut app = app();
    app.on_update(
        Target::Main,
        update(1, 5, RunState::Running),
        Instant::now(),
    );
    let effects = press(&mut app, &[ch(' ')]);
    assert!(matches!(
        commands(&effects)[..],
        [(Target::Main, Command::Pause)]
    ));
    assert!(!app.main.wants_running);
    app.on_update(Target::Main, update(1, 6, RunState::Paused), Instant::now());
    let effects = press(&mut app, &[ch(' ')]);
    assert!(matches!(
        commands(&effects)[..],
        [(Target::Main, Command::Resume)]
    ));
}

#[test]
fn dot_single_steps() {
    let mut app = app();
    let effects = press(&mut app, &[ch('.')]);
    assert!(matches!(
        commands(&effects)[..],
        [(Target::Main, Command::Step)]
    ));
}

#[test]
fn editing_marks_values_and_r_applies_them_with_a_new_run_id() {
    let mut app = app();
    assert_eq!(app.form.focus, FieldId::Velocity);
    press(&mut app, &[ch('l'), ch('+')]);
    assert_eq!(app.form.value(FieldId::Velocity), "120");
    assert!(app.form.is_edited(FieldId::Velocity));
    let effects = press(&mut app, &[ch('r')]);
    match commands(&effects).as_slice() {
        [(Target::Main, Command::Restart(s, id))] => {
            assert_eq!(s.spec.projectile.velocity_m_s, 120.0);
            assert_eq!(*id, 2);
        }
        other => panic!("{other:?}"),
    }
    assert!(!app.form.is_dirty(), "applied values are no longer marked");
    assert_eq!(app.main.run_id, 2);
}

#[test]
fn updates_of_an_old_run_are_dropped_after_a_restart() {
    let mut app = app();
    app.on_update(
        Target::Main,
        update(1, 10, RunState::Running),
        Instant::now(),
    );
    press(&mut app, &[ch('r')]);
    app.on_update(
        Target::Main,
        update(1, 11, RunState::Running),
        Instant::now(),
    );
    assert!(
        app.main.snapshot.is_none(),
        "the old run's frame was dropped"
    );
    assert_eq!(app.main.stale_dropped, 1);
    app.on_update(
        Target::Main,
        update(2, 0, RunState::Running),
        Instant::now(),
    );
    assert_eq!(app.main.snapshot.as_ref().map(|s| s.run_id), Some(2));
}

#[test]
fn typing_a_bad_value_shows_the_config_error_and_blocks_restart() {
    let mut app = app();
    // Focus φ_c: velocity → plies → χ → model → φ_c.
    press(&mut app, &[key(KeyCode::Down); 4]);
    assert_eq!(app.form.focus, FieldId::Threshold);
    press(&mut app, &[key(KeyCode::Enter)]);
    assert!(app.form.editing.is_some());
    // Keys go to the text while typing: 'r' and 'q' are characters here.
    press(&mut app, &[key(KeyCode::Backspace); 3]);
    press(&mut app, &[ch('7'), key(KeyCode::Enter)]);
    let problem = app.form.problem().expect("a problem");
    assert_eq!(problem.field(), Some(FieldId::Threshold));
    assert!(problem.lines()[0].contains("out of range"), "{problem:?}");
    let effects = press(&mut app, &[ch('r')]);
    assert!(commands(&effects).is_empty(), "no restart with a bad value");
    assert!(app.notice.as_ref().is_some_and(|n| n.error));
    assert!(!app.quit);
}

#[test]
fn typed_characters_do_not_trigger_bindings() {
    let mut app = app();
    press(&mut app, &[key(KeyCode::Enter)]);
    press(&mut app, &[ch('q'), ch('r'), ch(' ')]);
    assert!(!app.quit);
    assert!(app.form.value(FieldId::Velocity).ends_with("qr "));
    press(&mut app, &[key(KeyCode::Esc)]);
    assert_eq!(app.form.value(FieldId::Velocity), "100", "Esc cancels");
    assert!(!app.quit, "Esc while typing does not quit");
}

fn ctrl(c: char) -> KeyEvent {
    KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL)
}

/// The text being typed and the cursor (in chars).
fn typed(app: &App) -> (String, usize) {
    let input = app.form.editing.as_ref().expect("typing");
    (input.value().to_string(), input.cursor())
}

#[test]
fn enter_starts_typing_the_current_value_with_the_cursor_at_the_end() {
    let mut app = app();
    press(&mut app, &[key(KeyCode::Enter)]);
    assert_eq!(typed(&app), ("100".to_string(), 3));
    press(&mut app, &[ch('5'), key(KeyCode::Enter)]);
    assert!(app.form.editing.is_none());
    assert_eq!(app.form.value(FieldId::Velocity), "1005");
}

#[test]
fn cursor_keys_move_and_delete_as_in_a_shell() {
    let mut app = app();
    press(&mut app, &[key(KeyCode::Enter)]);
    // "100|" → ← ← → "10|0"; Backspace "1|0"; Home "|10"; Delete "|0"; End, type "5" → "05|".
    press(
        &mut app,
        &[key(KeyCode::Left), key(KeyCode::Left), key(KeyCode::Right)],
    );
    assert_eq!(typed(&app), ("100".to_string(), 2));
    press(&mut app, &[key(KeyCode::Backspace)]);
    assert_eq!(typed(&app), ("10".to_string(), 1));
    press(&mut app, &[key(KeyCode::Home)]);
    assert_eq!(typed(&app), ("10".to_string(), 0));
    press(&mut app, &[key(KeyCode::Delete)]);
    assert_eq!(typed(&app), ("0".to_string(), 0));
    press(&mut app, &[key(KeyCode::End), ch('5')]);
    assert_eq!(typed(&app), ("05".to_string(), 2));
    // Moves stop at the ends instead of wrapping or panicking.
    press(&mut app, &[key(KeyCode::Right), key(KeyCode::Right)]);
    assert_eq!(typed(&app).1, 2);
    press(
        &mut app,
        &[
            key(KeyCode::Home),
            key(KeyCode::Left),
            key(KeyCode::Backspace),
        ],
    );
    assert_eq!(typed(&app), ("05".to_string(), 0));
    // Ctrl-A / Ctrl-E are Home / End too.
    press(&mut app, &[ctrl('e')]);
    assert_eq!(typed(&app).1, 2);
    press(&mut app, &[ctrl('a')]);
    assert_eq!(typed(&app).1, 0);
}

#[test]
fn ctrl_w_deletes_a_word_and_ctrl_u_clears() {
    let mut app = app();
    press(&mut app, &[key(KeyCode::Enter)]);
    press(&mut app, &[ch(' '), ch('4'), ch('2')]);
    assert_eq!(typed(&app), ("100 42".to_string(), 6));
    press(&mut app, &[ctrl('w')]);
    assert_eq!(
        typed(&app),
        ("100 ".to_string(), 4),
        "the word before the cursor went"
    );
    press(&mut app, &[ctrl('w')]);
    assert_eq!(
        typed(&app),
        ("".to_string(), 0),
        "then the one before it, with the space"
    );
    press(&mut app, &[ch('8'), ch('0'), key(KeyCode::Left), ctrl('u')]);
    assert_eq!(
        typed(&app),
        ("".to_string(), 0),
        "Ctrl-U clears the whole value"
    );
    press(&mut app, &[ch('9'), ch('0'), key(KeyCode::Enter)]);
    assert_eq!(app.form.value(FieldId::Velocity), "90");
    assert!(!app.quit, "no control key leaked to the main bindings");
}

#[test]
fn esc_cancels_typing_and_keeps_the_value() {
    let mut app = app();
    press(&mut app, &[key(KeyCode::Enter), ctrl('u'), ch('7')]);
    assert_eq!(app.form.value(FieldId::Velocity), "7", "shown while typing");
    press(&mut app, &[key(KeyCode::Esc)]);
    assert!(app.form.editing.is_none());
    assert_eq!(app.form.value(FieldId::Velocity), "100");
    assert!(!app.form.is_dirty());
    // Enter again starts from the kept value.
    press(&mut app, &[key(KeyCode::Enter)]);
    assert_eq!(typed(&app), ("100".to_string(), 3));
}

#[test]
fn compare_runs_both_models_and_pauses_the_main_run() {
    let mut app = app();
    let effects = press(&mut app, &[ch('c')]);
    let sent = commands(&effects);
    assert!(
        matches!(sent[0], (Target::Main, Command::Pause)),
        "{sent:?}"
    );
    let models: Vec<(Target, Constitutive)> = sent
        .iter()
        .filter_map(|(t, c)| match c {
            Command::Restart(s, _) => Some((*t, s.spec.model.constitutive)),
            _ => None,
        })
        .collect();
    assert_eq!(
        models,
        [
            (Target::Pmb, Constitutive::Pmb),
            (Target::Rate, Constitutive::Rate)
        ]
    );
    assert!(app.compare.is_some());
    let effects = press(&mut app, &[ch('c')]);
    assert!(matches!(effects.first(), Some(Effect::StopCompare)));
    assert!(app.compare.is_none());
}

#[test]
fn compare_pauses_the_main_run_and_resumes_it_afterwards() {
    let mut app = app();
    app.on_update(
        Target::Main,
        update(1, 3, RunState::Running),
        Instant::now(),
    );
    let effects = press(&mut app, &[ch('c')]);
    assert!(matches!(
        commands(&effects)[0],
        (Target::Main, Command::Pause)
    ));
    app.on_update(Target::Main, update(1, 4, RunState::Paused), Instant::now());
    let effects = press(&mut app, &[ch('c')]);
    assert!(commands(&effects)
        .iter()
        .any(|(t, c)| *t == Target::Main && matches!(c, Command::Resume)));
}

#[test]
fn help_toggles_and_esc_closes_overlays_before_quitting() {
    let mut app = app();
    press(&mut app, &[ch('?')]);
    assert_eq!(app.overlay, Overlay::Help);
    press(&mut app, &[key(KeyCode::Esc)]);
    assert_eq!(app.overlay, Overlay::None);
    assert!(!app.quit);
    press(&mut app, &[key(KeyCode::Esc)]);
    assert!(app.quit);
}

#[test]
fn q_and_ctrl_c_quit() {
    let mut a = app();
    press(&mut a, &[ch('q')]);
    assert!(a.quit);
    let mut b = app();
    press(&mut b, &[key(KeyCode::Enter)]);
    b.handle_key(&KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL));
    assert!(b.quit, "Ctrl-C quits even while typing");
}

#[test]
fn the_preset_list_loads_a_preset_into_the_form() {
    let mut app = app();
    press(&mut app, &[ch('p')]);
    assert!(matches!(app.overlay, Overlay::Presets { .. }));
    let Overlay::Presets { selected } = app.overlay else {
        unreachable!()
    };
    let names = config::presets::names();
    assert_eq!(names[selected], "small-plate");
    // Go to iso-100.
    let target = names.iter().position(|n| *n == "iso-100").expect("iso-100");
    let ups = (selected + names.len() - target) % names.len();
    press(&mut app, &vec![key(KeyCode::Up); ups]);
    press(&mut app, &[key(KeyCode::Enter)]);
    assert_eq!(app.overlay, Overlay::None);
    assert_eq!(app.form.preset(), "iso-100");
    assert!(app.form.is_edited(FieldId::Preset));
    let effects = press(&mut app, &[ch('r')]);
    match commands(&effects).as_slice() {
        [(Target::Main, Command::Restart(s, _))] => assert_eq!(s.name, "iso-100"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn views_cycle() {
    let mut app = app();
    assert_eq!(app.view, View::Faces);
    press(&mut app, &[ch('v')]);
    assert_eq!(app.view, View::CrossSection);
    press(&mut app, &[ch('v')]);
    assert_eq!(app.view, View::Delamination);
    press(&mut app, &[ch('1')]);
    assert_eq!(app.view, View::Faces);
}

#[test]
fn export_asks_the_runner_for_a_report() {
    let mut app = app();
    let effects = press(&mut app, &[ch('e')]);
    assert!(
        commands(&effects).is_empty(),
        "nothing to export before a snapshot"
    );
    app.on_update(
        Target::Main,
        update(1, 3, RunState::Running),
        Instant::now(),
    );
    let effects = press(&mut app, &[ch('e')]);
    assert!(matches!(
        commands(&effects)[..],
        [(Target::Main, Command::ReportState(_))]
    ));
}

#[test]
fn the_wheel_changes_the_focused_value() {
    let mut app = app();
    let wheel = |kind| MouseEvent {
        kind,
        column: 0,
        row: 0,
        modifiers: KeyModifiers::NONE,
    };
    app.handle_mouse(&wheel(MouseEventKind::ScrollUp));
    assert_eq!(app.form.value(FieldId::Velocity), "110");
    app.handle_mouse(&wheel(MouseEventKind::ScrollDown));
    app.handle_mouse(&wheel(MouseEventKind::ScrollDown));
    assert_eq!(app.form.value(FieldId::Velocity), "90");
    app.handle_mouse(&wheel(MouseEventKind::Down(MouseButton::Left)));
}

#[test]
fn the_speed_is_measured_from_snapshot_steps() {
    let mut app = app();
    let t0 = Instant::now();
    app.on_update(Target::Main, update(1, 10, RunState::Running), t0);
    app.on_update(
        Target::Main,
        update(1, 60, RunState::Running),
        t0 + Duration::from_millis(2500),
    );
    assert_eq!(app.main.speed.steps_per_s(), Some(20.0));
    app.on_update(
        Target::Main,
        update(1, 60, RunState::Paused),
        t0 + Duration::from_secs(3),
    );
    assert_eq!(app.main.speed.steps_per_s(), None, "no rate while paused");
}

/// Compare mode with both runs built: returns the app and the two run ids.
fn comparing() -> (App, u64, u64) {
    let mut app = app();
    press(&mut app, &[ch('c')]);
    let ids = {
        let c = app.compare.as_ref().expect("compare");
        (c.pmb.run_id, c.rate.run_id)
    };
    (app, ids.0, ids.1)
}

#[test]
fn compare_holds_the_run_that_is_ahead_until_the_other_catches_up() {
    let (mut app, pmb, rate) = comparing();
    let now = Instant::now();
    app.on_update(Target::Rate, update(rate, 5, RunState::Running), now);
    let effects = app.on_update(Target::Pmb, update(pmb, 30, RunState::Running), now);
    assert!(
        matches!(commands(&effects)[..], [(Target::Pmb, Command::Pause)]),
        "{effects:?}"
    );
    assert!(app.compare.as_ref().is_some_and(|c| c.pmb.held));
    app.on_update(Target::Pmb, update(pmb, 31, RunState::Paused), now);
    let effects = app.on_update(Target::Rate, update(rate, 20, RunState::Running), now);
    assert!(commands(&effects).is_empty(), "not caught up yet");
    let effects = app.on_update(Target::Rate, update(rate, 31, RunState::Running), now);
    assert!(
        matches!(commands(&effects)[..], [(Target::Pmb, Command::Resume)]),
        "{effects:?}"
    );
}

#[test]
fn compare_paused_by_the_user_steps_the_run_behind_up_to_the_other() {
    let (mut app, pmb, rate) = comparing();
    let now = Instant::now();
    app.on_update(Target::Pmb, update(pmb, 12, RunState::Running), now);
    app.on_update(Target::Rate, update(rate, 10, RunState::Running), now);
    let effects = press(&mut app, &[ch(' ')]);
    assert_eq!(commands(&effects).len(), 2, "both pause");
    app.on_update(Target::Pmb, update(pmb, 12, RunState::Paused), now);
    let effects = app.on_update(Target::Rate, update(rate, 10, RunState::Paused), now);
    assert!(
        matches!(commands(&effects)[..], [(Target::Rate, Command::Step)]),
        "{effects:?}"
    );
    // A second update before the step is done sends no second step.
    let effects = app.on_update(Target::Pmb, update(pmb, 12, RunState::Paused), now);
    assert!(commands(&effects).is_empty(), "{effects:?}");
    let effects = app.on_update(Target::Rate, update(rate, 11, RunState::Paused), now);
    assert!(matches!(
        commands(&effects)[..],
        [(Target::Rate, Command::Step)]
    ));
    let effects = app.on_update(Target::Rate, update(rate, 12, RunState::Paused), now);
    assert!(commands(&effects).is_empty(), "in step now");
}

/// The case on the small plate: χ raised to 1e-6 s (the preset's Δt = 2e-7 s is then above
/// 0.8 × Δt_crit for rate bonds) with PMB bonds, which ignore χ, so the main run is fine; compare
/// mode's rate run fails. Its failure opens a window naming the edit, and `a` sets Δt = "auto".
#[test]
fn a_failed_compare_run_shows_its_message_whole_names_the_edit_and_offers_auto_dt() {
    let mut app = app();
    // Velocity → (plies) → χ: type 1e-6; then the model: pmb; r applies.
    press(&mut app, &[key(KeyCode::Down), key(KeyCode::Down)]);
    assert_eq!(app.form.focus, FieldId::Damping);
    press(&mut app, &[key(KeyCode::Enter), ctrl('u')]);
    press(&mut app, &"1e-6".chars().map(ch).collect::<Vec<_>>());
    press(
        &mut app,
        &[key(KeyCode::Enter), key(KeyCode::Down), key(KeyCode::Enter)],
    );
    assert_eq!(app.form.value(FieldId::Model), "pmb");
    press(&mut app, &[ch('r'), ch('c')]);
    let rate = app.compare.as_ref().expect("compare mode").rate.clone();
    // The message as the runner words it (tests/it/tui_runner.rs checks the runner's own).
    let message = "preset small-plate:20:1: run.dt_s: dt_s = 2e-7 s exceeds 0.8 × the critical \
                   step: Δt_crit = 1.2e-7 s (ω_max = 4.1e6 rad/s, ζ = 2.05), Eq. 14 estimate \
                   1.3e-7 s; allowed dt_s ≤ 9.6e-8 s, or set run.allow_unstable_dt = true";
    let failed = Update {
        run_id: rate.run_id,
        state: RunState::Failed(RunFailure {
            field: Some("run.dt_s".into()),
            message: message.into(),
        }),
        snapshot: None,
        info: None,
        stats: RunStats::default(),
    };
    app.on_update(Target::Rate, failed, Instant::now());
    assert_eq!(
        app.overlay,
        Overlay::Failure(Target::Rate),
        "opened at once"
    );
    let e = pdimpact::tui::failure::explain(&app, Target::Rate).expect("explained");
    assert_eq!(e.message, message, "whole");
    // The form's pmb is replaced by compare mode's rate, which is the preset's own: not listed.
    assert_eq!(
        e.edits,
        ["model.damping_s = 1e-6 (edited in the explorer; the preset has χ = 1e-7 s)"]
    );
    assert_eq!(e.fix, Some(pdimpact::tui::failure::Fix::AutoTimeStep));
    // Esc closes the window; ! opens it again.
    press(&mut app, &[key(KeyCode::Esc)]);
    assert_eq!(app.overlay, Overlay::None);
    press(&mut app, &[ch('!')]);
    assert_eq!(app.overlay, Overlay::Failure(Target::Rate));
    // a: both compare runs start again with Δt = "auto".
    let effects = press(&mut app, &[ch('a')]);
    assert_eq!(app.overlay, Overlay::None);
    let restarted: Vec<(Target, config::TimeStep)> = commands(&effects)
        .iter()
        .filter_map(|(t, c)| match c {
            Command::Restart(s, _) => Some((*t, s.spec.run.dt_s)),
            _ => None,
        })
        .collect();
    assert_eq!(
        restarted,
        [
            (Target::Pmb, config::TimeStep::Auto),
            (Target::Rate, config::TimeStep::Auto)
        ]
    );
    assert!(app.form.overrides().contains(&"run.dt_s=auto".to_string()));
}

/// A recorded run's `r` runs its case live with the form's edits (it does not refuse).
#[test]
fn r_in_a_recorded_run_runs_the_edited_case_live() {
    let mut app = app();
    app.recorded = Some(pdimpact::tui::app::Recorded {
        dir: "run".into(),
        frames_bytes: 0,
        interrupted: false,
        failure: None,
    });
    assert!(app.start().is_empty(), "a recorded run starts nothing");
    press(&mut app, &[ch('l')]);
    let effects = press(&mut app, &[ch('r')]);
    let sent = commands(&effects);
    assert!(
        matches!(sent.as_slice(), [(Target::Main, Command::Restart(s, _))] if s.spec.projectile.velocity_m_s == 110.0),
        "{sent:?}"
    );
    assert!(app.recorded.is_none());
    // Now live: space pauses it.
    let effects = press(&mut app, &[ch(' ')]);
    assert!(matches!(
        commands(&effects).as_slice(),
        [(Target::Main, Command::Pause)]
    ));
}
