//! Rendering the explorer into a `TestBackend`: insta snapshots of real states at 80×24, 120×40 and
//! 200×60, every overlay and view, and a property test that no terminal size makes drawing panic.

use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::Terminal;

use pdimpact::config::{self, Scenario};
use pdimpact::runner::{snapshot_after, RunInfo, RunState, RunStats, Update};
use pdimpact::snapshot::Snapshot;
use pdimpact::tui::app::{App, Target, View};
use pdimpact::tui::form::Input;
use pdimpact::tui::keymap::Action;
use pdimpact::tui::theme::{ColorDepth, Glyphs, Theme};
use pdimpact::tui::ui;

/// `small-plate` after 40 steps (8 µs): contact, some damage, a short history. Built once.
fn case() -> &'static (Scenario, Snapshot) {
    static CASE: OnceLock<(Scenario, Snapshot)> = OnceLock::new();
    CASE.get_or_init(|| {
        let scenario = config::load("small-plate", &[]).expect("preset");
        let snapshot = snapshot_after(&scenario, Some(1), 40, 1).expect("run");
        (scenario, snapshot)
    })
}

fn info() -> Arc<RunInfo> {
    Arc::new(RunInfo {
        preset: "small-plate".into(),
        nodes: 1323,
        bonds: 22_333,
        threads: 1,
        dt_crit_s: 4.84e-7,
        total_steps: 100,
        build_time_s: 0.01,
    })
}

/// An update of `target` with the snapshot, as if measured at `at` while at `step`.
fn update(app: &App, target: Target, snapshot: &Snapshot, step: u64, state: RunState) -> Update {
    let run_id = app.run(target).expect("target").run_id;
    let mut s = snapshot.clone();
    s.run_id = run_id;
    s.step = step;
    Update {
        run_id,
        state,
        snapshot: Some(Arc::new(s)),
        info: Some(info()),
        stats: RunStats::default(),
    }
}

/// The app showing the case, running at a measured 20 steps/s.
fn running_app(depth: ColorDepth) -> App {
    running_app_with(Theme::new(depth))
}

fn running_app_with(theme: Theme) -> App {
    let (scenario, snapshot) = case();
    let mut app = App::new(theme, "small-plate", &[], scenario.clone());
    let t0 = Instant::now();
    let first = update(
        &app,
        Target::Main,
        snapshot,
        snapshot.step - 20,
        RunState::Running,
    );
    app.on_update(Target::Main, first, t0);
    let second = update(
        &app,
        Target::Main,
        snapshot,
        snapshot.step,
        RunState::Running,
    );
    app.on_update(Target::Main, second, t0 + Duration::from_secs(1));
    app
}

fn draw(app: &mut App, width: u16, height: u16) -> Buffer {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("terminal");
    let mut hits = None;
    terminal
        .draw(|frame| hits = Some(ui::draw(frame, app)))
        .expect("draw");
    app.hitboxes = hits.unwrap_or_default();
    terminal.backend().buffer().clone()
}

/// The buffer's text, one line per row (colours are covered by the heat map's own tests).
fn text(buf: &Buffer) -> String {
    let mut out = String::new();
    for y in 0..buf.area.height {
        for x in 0..buf.area.width {
            out.push_str(buf[(x, y)].symbol());
        }
        out.push('\n');
    }
    out
}

#[test]
fn main_screen_80x24() {
    let mut app = running_app(ColorDepth::TrueColor);
    insta::assert_snapshot!(text(&draw(&mut app, 80, 24)));
}

#[test]
fn main_screen_120x40() {
    let mut app = running_app(ColorDepth::TrueColor);
    insta::assert_snapshot!(text(&draw(&mut app, 120, 40)));
}

#[test]
fn main_screen_200x60() {
    let mut app = running_app(ColorDepth::TrueColor);
    insta::assert_snapshot!(text(&draw(&mut app, 200, 60)));
}

#[test]
fn help_overlay_80x24() {
    let mut app = running_app(ColorDepth::TrueColor);
    app.apply(Action::ToggleHelp);
    insta::assert_snapshot!(text(&draw(&mut app, 80, 24)));
}

#[test]
fn edited_value_and_error_80x24() {
    let mut app = running_app(ColorDepth::TrueColor);
    app.apply(Action::Increase);
    app.apply(Action::FocusNext);
    app.apply(Action::FocusNext);
    app.apply(Action::FocusNext);
    app.apply(Action::FocusNext);
    app.apply(Action::Activate);
    app.form.editing = Some(Input::from("2.5"));
    app.apply(Action::EditCommit);
    insta::assert_snapshot!(text(&draw(&mut app, 80, 24)));
}

#[test]
fn cross_section_and_delamination_views_120x40() {
    let mut app = running_app(ColorDepth::Ansi256);
    app.apply(Action::ShowView(View::CrossSection));
    let cross = text(&draw(&mut app, 120, 40));
    app.apply(Action::ShowView(View::Delamination));
    let delamination = text(&draw(&mut app, 120, 40));
    assert!(delamination.contains("Isotropic plate"), "{delamination}");
    insta::assert_snapshot!(format!("{cross}\n{delamination}"));
}

#[test]
fn compare_mode_120x40() {
    let mut app = running_app(ColorDepth::TrueColor);
    app.apply(Action::ToggleCompare);
    let (_, snapshot) = case();
    for target in [Target::Pmb, Target::Rate] {
        let u = update(&app, target, snapshot, snapshot.step, RunState::Paused);
        app.on_update(target, u, Instant::now());
    }
    app.notice = None;
    let screen = text(&draw(&mut app, 120, 40));
    assert!(screen.contains("rate − PMB"), "{screen}");
    insta::assert_snapshot!(screen);
}

/// Characters a Linux console font lacks: block elements (half blocks, shades, eighths) and braille.
fn unicode_graphics(screen: &str) -> Vec<char> {
    screen
        .chars()
        .filter(|c| matches!(*c as u32, 0x2580..=0x259F | 0x2800..=0x28FF) || *c == '━')
        .collect()
}

#[test]
fn main_screen_80x24_no_colour_ascii_glyphs() {
    let theme = Theme::new(ColorDepth::NoColor).with_glyphs(Glyphs::Ascii);
    let mut app = running_app_with(theme);
    let screen = text(&draw(&mut app, 80, 24));
    assert_eq!(unicode_graphics(&screen), Vec::<char>::new(), "{screen}");
    // The history legend names each series with its own marker.
    for key in ["*v", "+F", "otop", "xbottom", "#edge"] {
        assert!(screen.contains(key), "{key} missing:\n{screen}");
    }
    // The unicode default does use them (the test above can fail).
    let unicode = text(&draw(&mut running_app(ColorDepth::NoColor), 80, 24));
    assert!(!unicode_graphics(&unicode).is_empty());
    insta::assert_snapshot!(screen);
}

#[test]
fn compare_mode_100x32_keeps_faces_in_titles() {
    for glyphs in [Glyphs::Unicode, Glyphs::Ascii] {
        let mut app = running_app_with(Theme::new(ColorDepth::NoColor).with_glyphs(glyphs));
        app.apply(Action::ToggleCompare);
        let (_, snapshot) = case();
        for target in [Target::Pmb, Target::Rate] {
            let u = update(&app, target, snapshot, snapshot.step, RunState::Paused);
            app.on_update(target, u, Instant::now());
        }
        app.notice = None;
        let screen = text(&draw(&mut app, 100, 32));
        for title in [
            "PMB top",
            "rate top",
            "PMB bottom",
            "rate bottom",
            "rate − PMB top",
            "rate − PMB bottom",
        ] {
            assert!(screen.contains(title), "{title:?} missing:\n{screen}");
        }
        if glyphs == Glyphs::Ascii {
            assert_eq!(unicode_graphics(&screen), Vec::<char>::new(), "{screen}");
            insta::assert_snapshot!(screen);
        }
    }
}

#[test]
fn preset_list_and_too_small_message() {
    let mut app = running_app(ColorDepth::NoColor);
    app.apply(Action::OpenPresets);
    let list = text(&draw(&mut app, 100, 30));
    // Not a snapshot: the list grows with the presets.
    for name in pdimpact::config::presets::names() {
        assert!(list.contains(name), "{name} missing:\n{list}");
    }
    assert!(
        list.contains("• small-plate"),
        "the current preset is marked"
    );
    let tiny = text(&draw(&mut app, 40, 10));
    assert!(tiny.contains("needs at least"), "{tiny}");
    insta::assert_snapshot!(tiny);
}

#[test]
fn hovering_a_map_shows_the_node() {
    let mut app = running_app(ColorDepth::TrueColor);
    draw(&mut app, 120, 40);
    let (_, area, _) = app.hitboxes.maps[0];
    let centre = ratatui::layout::Position::new(area.x + area.width / 2, area.y + area.height / 2);
    app.hover = app.hover_at(centre);
    assert!(app.hover.is_some());
    let screen = text(&draw(&mut app, 120, 40));
    assert!(screen.contains("φ 0."), "{screen}");
}

#[test]
fn every_colour_depth_draws() {
    for depth in [
        ColorDepth::TrueColor,
        ColorDepth::Ansi256,
        ColorDepth::Ansi16,
        ColorDepth::NoColor,
    ] {
        let mut app = running_app(depth);
        let buf = draw(&mut app, 80, 24);
        if depth == ColorDepth::NoColor {
            assert!(buf
                .content()
                .iter()
                .all(|c| c.fg == ratatui::style::Color::Reset
                    && c.bg == ratatui::style::Color::Reset));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Any terminal size, including tiny and very wide ones, in every view and overlay, draws
    /// without panicking.
    #[test]
    fn any_size_draws(width in 0u16..260, height in 0u16..90, view in 0usize..3, extra in 0usize..4) {
        let mut app = running_app(ColorDepth::TrueColor);
        app.view = [View::Faces, View::CrossSection, View::Delamination][view];
        match extra {
            1 => { app.apply(Action::ToggleHelp); }
            2 => { app.apply(Action::OpenPresets); }
            3 => { app.apply(Action::ToggleCompare); }
            _ => {}
        }
        draw(&mut app, width, height);
    }
}

/// `run.dt_s = "auto"`: the status line says the Δt chosen and that it is 0.8 Δt_crit.
#[test]
fn the_status_line_shows_the_auto_time_step() {
    let (_, snapshot) = case();
    let scenario = config::load_sets("small-plate", &["run.dt_s=auto"]).expect("auto Δt loads");
    let mut app = App::new(
        Theme::new(ColorDepth::TrueColor),
        "small-plate",
        &["run.dt_s=auto".to_string()],
        scenario,
    );
    let u = update(
        &app,
        Target::Main,
        snapshot,
        snapshot.step,
        RunState::Running,
    );
    app.on_update(Target::Main, u, Instant::now());
    let screen = text(&draw(&mut app, 120, 40));
    let status = screen.lines().next().unwrap_or_default();
    // The snapshot was computed with the preset's 2e-7 s: the line shows the snapshot's Δt.
    assert!(
        status.contains("Δt 0.200 µs = 0.8 Δt_crit (auto)"),
        "{status}"
    );
}

/// A compare run's failure: a window with the message whole (wrapped), the edit, the fix keys.
#[test]
fn failure_window_80x24() {
    let mut app = running_app(ColorDepth::TrueColor);
    app.form.focus = pdimpact::tui::form::FieldId::Damping;
    app.apply(Action::Activate);
    app.form.editing = Some(Input::from("1e-6"));
    app.apply(Action::EditCommit);
    app.apply(Action::Restart);
    app.apply(Action::ToggleCompare);
    let rate = app.compare.as_ref().expect("compare").rate.run_id;
    let message = "preset small-plate:20:1: run.dt_s: dt_s = 2e-7 s exceeds 0.8 × the critical \
                   step: Δt_crit = 1.2e-7 s (ω_max = 4.1e6 rad/s, ζ = 2.05), Eq. 14 estimate \
                   1.3e-7 s; allowed dt_s ≤ 9.6e-8 s, or set run.allow_unstable_dt = true";
    let failed = Update {
        run_id: rate,
        state: RunState::Failed(pdimpact::runner::RunFailure {
            field: Some("run.dt_s".into()),
            message: message.into(),
        }),
        snapshot: None,
        info: None,
        stats: RunStats::default(),
    };
    app.on_update(Target::Rate, failed, Instant::now());
    app.notice = None;
    let screen = text(&draw(&mut app, 80, 24));
    // The window is 76 wide, centred: its text is in columns 3 to 76.
    let inside: Vec<String> = screen
        .lines()
        .map(|l| l.chars().skip(3).take(74).collect())
        .collect();
    let flat: String = inside
        .join(" ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    for piece in [
        "The rate run of compare mode failed",
        "or set",
        "run.allow_unstable_dt = true",
        "model.damping_s = 1e-6 (edited in the explorer",
        "a set run.dt_s = \"auto\"",
    ] {
        assert!(
            flat.contains(piece),
            "{piece:?} is not on screen:\n{screen}"
        );
    }
    insta::assert_snapshot!(screen);
}
