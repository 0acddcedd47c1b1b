//! Scrubbing through a run's past frames (the live ring and a recorded run's `frames.bin`), the run view
//! of a run folder (`tui::replay::open_run`: insta snapshots at 80×24 and 200×60 scrubbed to mid-time,
//! bad folders), and the `e` export's `state.vtu` of the live run's present.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant, UNIX_EPOCH};

use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;

use pdimpact::config;
use pdimpact::export::frames::FRAMES_FILE;
use pdimpact::runner::{Command, RunState, RunStats, Runner, Update};
use pdimpact::snapshot::{Grid, Sample, Snapshot};
use pdimpact::tui::app::{state_vtu_encoder, App, Effect, ExportJob, Target};
use pdimpact::tui::export::write_export;
use pdimpact::tui::replay::open_run;
use pdimpact::tui::theme::{ColorDepth, Theme};
use pdimpact::tui::ui;

use crate::common::{pdimpact, run_tiny};
use crate::vtu_reader::Vtu;

const DT: f64 = 2e-7;

fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

fn shift(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::SHIFT)
}

fn sample(step: u64) -> Sample {
    let mut s = Sample {
        t_s: step as f64 * DT,
        ..Sample::default()
    };
    s.damage.top_area_mm2 = step as f64;
    s
}

/// A snapshot of run `run_id` at `step` whose top grid holds `step` in every cell, with `history` the
/// samples of steps 0, 5, … up to `step`.
fn snapshot(run_id: u64, step: u64, cells: usize) -> Snapshot {
    let mut top = Grid::empty(cells, cells, 1e-3, 1e-3);
    top.values.fill(step as f32);
    let grid = Grid::empty(3, 3, 1e-3, 1e-3);
    let history: Vec<Sample> = (0..=step).step_by(5).map(sample).collect();
    Snapshot {
        run_id,
        step,
        time_s: step as f64 * DT,
        end_time_s: 2e-5,
        dt_s: DT,
        finished: false,
        current: sample(step),
        history,
        top,
        bottom: grid.clone(),
        edge: grid.clone(),
        cross_section: grid,
        delamination: Vec::new(),
        delamination_mm2: Vec::new(),
    }
}

/// A runner's frame: the snapshot with only its own sample as history.
fn frame(run_id: u64, step: u64, cells: usize) -> Arc<Snapshot> {
    let mut s = snapshot(run_id, step, cells);
    s.history = vec![s.current];
    Arc::new(s)
}

fn update(run_id: u64, step: u64, state: RunState) -> Update {
    Update {
        run_id,
        state,
        snapshot: Some(Arc::new(snapshot(run_id, step, 3))),
        info: None,
        stats: RunStats::default(),
    }
}

/// A live app of run 1 with frames at steps 0, 5, …, 50 (indices 0..=10) and the present at `present`.
fn live(present: u64) -> App {
    let scenario = config::load("small-plate", &[]).expect("preset");
    let mut app = App::new(Theme::default(), "small-plate", &[], scenario);
    for step in (0..=50).step_by(5) {
        app.on_frame(Target::Main, frame(1, step, 3));
    }
    app.on_update(
        Target::Main,
        update(1, present, RunState::Paused),
        Instant::now(),
    );
    app
}

fn shown_step(app: &App) -> u64 {
    app.shown().expect("a snapshot").step
}

fn press(app: &mut App, keys: &[KeyEvent]) -> Vec<Effect> {
    keys.iter().flat_map(|k| app.handle_key(k)).collect()
}

#[test]
fn arrows_step_one_sample_shift_and_pages_ten_home_and_end_the_ends() {
    let mut app = live(50);
    assert_eq!(shown_step(&app), 50);
    // Scrubbing never sends the runner anything: the simulation is not paused or slowed.
    let effects = press(&mut app, &[key(KeyCode::Left)]);
    assert!(effects.is_empty(), "{effects:?}");
    assert_eq!(shown_step(&app), 45);
    let shown = app.shown().expect("shown");
    assert_eq!(shown.top.values[0], 45.0, "the frame's own maps");
    assert_eq!(
        shown.history.iter().map(|s| s.t_s).collect::<Vec<_>>(),
        (0..=45)
            .step_by(5)
            .map(|s| s as f64 * DT)
            .collect::<Vec<_>>(),
        "the history up to the frame"
    );
    assert_eq!(app.computed_time_s(), Some(50.0 * DT));
    press(&mut app, &[shift(KeyCode::Left)]);
    assert_eq!(shown_step(&app), 0, "ten back, clamped at the first frame");
    press(&mut app, &[key(KeyCode::PageDown)]);
    assert_eq!(shown_step(&app), 50, "ten forward: the present");
    assert!(app.scrub.is_none(), "at the present nothing is scrubbed");
    press(&mut app, &[key(KeyCode::PageUp), key(KeyCode::Right)]);
    assert_eq!(shown_step(&app), 5);
    press(&mut app, &[shift(KeyCode::Right)]);
    assert!(
        app.scrub.is_none(),
        "forward past the last frame is the present"
    );
    press(&mut app, &[key(KeyCode::Home)]);
    assert_eq!(shown_step(&app), 0);
    press(&mut app, &[key(KeyCode::End)]);
    assert!(app.scrub.is_none());
    press(&mut app, &[key(KeyCode::Right)]);
    assert!(app.scrub.is_none(), "nothing after the present");
}

#[test]
fn a_present_between_samples_is_one_position_after_the_last_frame() {
    let mut app = live(52);
    press(&mut app, &[key(KeyCode::Left)]);
    assert_eq!(shown_step(&app), 50, "the last frame, before the present");
    press(&mut app, &[key(KeyCode::Right)]);
    assert_eq!(shown_step(&app), 52, "the present again");
    assert!(app.scrub.is_none());
}

#[test]
fn the_shown_frame_stays_while_the_run_goes_on_and_a_restart_returns_to_the_present() {
    let mut app = live(50);
    press(&mut app, &[key(KeyCode::Left), key(KeyCode::Left)]);
    assert_eq!(shown_step(&app), 40);
    app.on_frame(Target::Main, frame(1, 55, 3));
    app.on_update(
        Target::Main,
        update(1, 57, RunState::Running),
        Instant::now(),
    );
    assert_eq!(shown_step(&app), 40, "the past frame stays on screen");
    assert_eq!(app.computed_time_s(), Some(57.0 * DT));
    press(&mut app, &[key(KeyCode::End), key(KeyCode::Left)]);
    assert_eq!(shown_step(&app), 55, "the newest frame");
    // A frame of another run (a stale one in flight) is not kept.
    app.on_frame(Target::Main, frame(7, 60, 3));
    assert_eq!(app.timeline.range(), 0..12);
    press(
        &mut app,
        &[KeyEvent::new(KeyCode::Char('r'), KeyModifiers::NONE)],
    );
    assert!(app.scrub.is_none(), "a restart shows the new run's present");
    app.on_frame(Target::Main, frame(app.main.run_id, 0, 3));
    assert_eq!(
        app.timeline.range(),
        0..1,
        "the new run's frames replace the old"
    );
}

#[test]
fn the_ring_keeps_the_newest_frames_within_its_memory_cap() {
    let scenario = config::load("small-plate", &[]).expect("preset");
    let mut app = App::new(Theme::default(), "small-plate", &[], scenario).with_history_cap_mb(1);
    // 200 × 200 f32 cells: 160 kB a frame, so 1 MB holds six.
    for step in (0..=100).step_by(5) {
        app.on_frame(Target::Main, frame(1, step, 200));
    }
    app.on_update(
        Target::Main,
        update(1, 100, RunState::Finished),
        Instant::now(),
    );
    let pdimpact::tui::history::Timeline::Live(ring) = &app.timeline else {
        panic!("live");
    };
    assert!(ring.bytes() <= 1 << 20, "{} bytes", ring.bytes());
    assert_eq!(ring.len(), 6, "{} frames", ring.len());
    assert_eq!(ring.end(), 21);
    press(&mut app, &[key(KeyCode::Home)]);
    assert_eq!(shown_step(&app), 75, "the oldest frame still held");
    let shown = app.shown().expect("shown");
    assert_eq!(shown.history.len(), 16, "the history is whole even so");
}

#[test]
fn compare_mode_does_not_scrub() {
    let mut app = live(50);
    press(&mut app, &[key(KeyCode::Left)]);
    press(
        &mut app,
        &[KeyEvent::new(KeyCode::Char('c'), KeyModifiers::NONE)],
    );
    assert!(app.compare.is_some());
    assert!(app.scrub.is_none(), "compare mode shows the present");
    press(&mut app, &[key(KeyCode::Left)]);
    assert!(app.scrub.is_none());
    let notice = app.notice.as_ref().expect("a notice").text.clone();
    assert!(notice.contains("compare"), "{notice}");
}

#[test]
fn export_of_a_past_frame_writes_only_its_maps_and_says_so() {
    let mut app = live(50);
    let present = press(
        &mut app,
        &[KeyEvent::new(KeyCode::Char('e'), KeyModifiers::NONE)],
    );
    assert!(
        matches!(
            present.as_slice(),
            [Effect::Send(Target::Main, Command::ReportState(_))]
        ),
        "the present asks the runner for its state: {present:?}"
    );
    app.on_export_done(Err("test".into()));
    let mut app = live(50);
    press(&mut app, &[key(KeyCode::Left)]);
    let past = press(
        &mut app,
        &[KeyEvent::new(KeyCode::Char('e'), KeyModifiers::NONE)],
    );
    match past.as_slice() {
        [Effect::WriteExport(ExportJob { parts, past, .. })] => {
            assert!(parts.is_empty(), "nothing asked of the runner");
            assert_eq!(past.as_ref().expect("past frame").snapshot.step, 45);
        }
        other => panic!("{other:?}"),
    }
    let notice = app.notice.as_ref().expect("notice").text.clone();
    assert!(
        notice.contains("past frame") && notice.contains("only its maps"),
        "{notice}"
    );
}

/// Issue 19 item 3: `e` then `q` used to exit at once, killing the export thread mid-folder. Quitting
/// now waits for the export in progress; a second `q` abandons it, and the explorer ends only once the
/// writer has cleaned up.
#[test]
fn quitting_during_an_export_waits_for_it_and_a_second_quit_abandons_it() {
    let q = KeyEvent::new(KeyCode::Char('q'), KeyModifiers::NONE);
    let e = KeyEvent::new(KeyCode::Char('e'), KeyModifiers::NONE);
    // Nothing in progress: q quits at once.
    let mut idle = live(50);
    press(&mut idle, &[q]);
    assert!(idle.quit);

    // Quit while the folder is being written: wait, then quit when it is done.
    let mut app = live(50);
    press(&mut app, &[key(KeyCode::Left)]);
    let effects = press(&mut app, &[e]);
    assert!(matches!(effects.as_slice(), [Effect::WriteExport(_)]));
    assert!(app.export_in_progress());
    assert!(press(&mut app, &[q]).is_empty());
    assert!(!app.quit, "the export is still being written");
    let notice = app.notice.as_ref().expect("notice").text.clone();
    assert!(notice.contains("q again to abandon"), "{notice}");
    assert!(
        press(&mut app, &[e]).is_empty(),
        "no new export while quitting"
    );
    app.on_export_done(Ok(PathBuf::from("exports/x")));
    assert!(app.quit, "done: quit");

    // A second q abandons the writer, and the explorer ends when the writer reports back.
    let mut app = live(50);
    press(&mut app, &[key(KeyCode::Left), e, q]);
    let effects = press(&mut app, &[q]);
    assert!(
        matches!(effects.as_slice(), [Effect::AbandonExport]),
        "{effects:?}"
    );
    assert!(app.abandoning() && !app.quit);
    assert!(
        press(&mut app, &[q]).is_empty(),
        "a third q changes nothing"
    );
    app.on_export_done(Err("export abandoned".into()));
    assert!(app.quit);

    // Quit while the export still waits for the runner's state: nothing is written yet, so a second
    // q ends at once; and a state that never comes does not hold the first q for ever.
    let mut app = live(50);
    let effects = press(&mut app, &[e]);
    assert!(matches!(
        effects.as_slice(),
        [Effect::Send(Target::Main, Command::ReportState(_))]
    ));
    press(&mut app, &[q]);
    assert!(!app.quit && app.export_in_progress());
    assert!(press(&mut app, &[q]).is_empty());
    assert!(app.quit);
}

/// Issue 19 item 3: an abandoned export leaves nothing behind, and partial folders of processes
/// that no longer exist (a SIGKILL during an export) are removed by the next export.
#[test]
fn an_abandoned_export_leaves_nothing_and_orphans_of_dead_processes_are_removed() {
    let mut app = live(50);
    press(&mut app, &[key(KeyCode::Left)]);
    let effects = press(
        &mut app,
        &[KeyEvent::new(KeyCode::Char('e'), KeyModifiers::NONE)],
    );
    let [Effect::WriteExport(job)] = effects.as_slice() else {
        panic!("one export job: {effects:?}");
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let err =
        write_export(dir.path(), job, UNIX_EPOCH, &AtomicBool::new(true)).expect_err("abandoned");
    assert_eq!(err.kind(), std::io::ErrorKind::Interrupted);
    let listing = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .expect("read")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert!(listing(dir.path()).is_empty(), "{:?}", listing(dir.path()));

    // A dead process's partial folder (pid 2^22 + 1 is above Linux's pid_max default of 2^22), a
    // live one's (ours is skipped: it is this export's own; pid 1 always exists) and a user folder.
    for name in [".old-1.partial-4194305", ".live-1.partial-1", "mine"] {
        std::fs::create_dir(dir.path().join(name)).expect("mkdir");
        std::fs::write(dir.path().join(name).join("faces.png"), b"x").expect("file");
    }
    let folder =
        write_export(dir.path(), job, UNIX_EPOCH, &AtomicBool::new(false)).expect("export");
    let name = folder
        .file_name()
        .expect("name")
        .to_string_lossy()
        .into_owned();
    assert_eq!(
        listing(dir.path()),
        [".live-1.partial-1".to_string(), "mine".to_string(), name]
    );
}

/// A recorded laminate run (radius 4 mm, 6 plies, 4 µs, a sample every 4 steps: 21 frames), written
/// once by `pdimpact run` on one thread.
fn recorded() -> &'static Path {
    static DIR: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &DIR.get_or_init(|| {
        let tmp = tempfile::tempdir().expect("tempdir");
        let dir = tmp.path().join("lam");
        let out = pdimpact(&[
            "run",
            "-q",
            "--threads",
            "1",
            "--no-vtu",
            "--out",
            dir.to_str().expect("utf-8"),
            "--preset",
            "lam45-100",
            "--set",
            "geometry.radius_m=0.004",
            "--set",
            "projectile.radius_m=0.002",
            "--set",
            "projectile.velocity_m_s=200",
            "--set",
            "run.end_time_s=4e-6",
            "--set",
            "run.sample_every_steps=4",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        (tmp, dir)
    })
    .1
}

fn text(app: &mut App, width: u16, height: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("terminal");
    let mut hits = None;
    terminal
        .draw(|frame| hits = Some(ui::draw(frame, app)))
        .expect("draw");
    app.hitboxes = hits.unwrap_or_default();
    let buf = terminal.backend().buffer();
    let mut out = String::new();
    for y in 0..buf.area.height {
        for x in 0..buf.area.width {
            out.push_str(buf[(x, y)].symbol());
        }
        out.push('\n');
    }
    out
}

/// The run view scrubbed from its last frame (20) back to the middle (10), notice cleared (it names
/// the temporary folder).
fn run_view_at_mid_time() -> App {
    let mut app = open_run(recorded(), Theme::new(ColorDepth::TrueColor)).expect("opens");
    assert_eq!(app.timeline.range(), 0..21);
    assert!(app.start().is_empty(), "a recorded run starts no runner");
    press(&mut app, &[key(KeyCode::PageUp)]);
    assert_eq!(app.scrub.as_ref().expect("scrubbed").index, 10);
    app.notice = None;
    app
}

#[test]
fn run_view_opens_at_the_last_sample_and_scrubs_to_every_one() {
    let mut app = open_run(recorded(), Theme::default()).expect("opens");
    let last = app.main.snapshot.clone().expect("last frame");
    assert!(last.finished, "a complete run ends on its final state");
    assert_eq!(last.history.len(), 21);
    assert_eq!(app.main.state, RunState::Finished);
    assert!(app
        .notice
        .as_ref()
        .expect("notice")
        .text
        .contains("21 samples"));
    for expected in (0..20).rev() {
        press(&mut app, &[key(KeyCode::Left)]);
        let s = app.shown().expect("shown");
        assert_eq!(s.history.len(), expected + 1, "frame {expected}");
        assert_eq!(s.current, last.history[expected]);
    }
    press(&mut app, &[key(KeyCode::Left)]);
    assert_eq!(
        app.scrub.as_ref().expect("first").index,
        0,
        "stays at the first"
    );
    press(&mut app, &[key(KeyCode::End)]);
    assert!(app.scrub.is_none());
    // The run keys say how to run it again instead of acting (r runs it live: tests/it/tui_app.rs).
    for c in [' ', '.', 'c'] {
        let effects = press(
            &mut app,
            &[KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE)],
        );
        assert!(effects.is_empty(), "{c}: {effects:?}");
        let notice = app.notice.as_ref().expect("notice").text.clone();
        assert!(notice.contains("run --from"), "{notice}");
    }
    // Its export is of a frame of the past, named after the case run.
    let effects = press(
        &mut app,
        &[KeyEvent::new(KeyCode::Char('e'), KeyModifiers::NONE)],
    );
    assert!(
        matches!(
            effects.as_slice(),
            [Effect::WriteExport(ExportJob { past: Some(_), name, .. })]
                if name.starts_with("lam45-100-radius_m0.004-")
        ),
        "{effects:?}"
    );
}

#[test]
fn run_view_80x24_at_mid_time() {
    let mut app = run_view_at_mid_time();
    let screen = text(&mut app, 80, 24);
    assert!(screen.contains("(computed 4.0)"), "{screen}");
    insta::assert_snapshot!(screen);
}

#[test]
fn run_view_200x60_at_mid_time() {
    let mut app = run_view_at_mid_time();
    let screen = text(&mut app, 200, 60);
    assert!(
        screen.contains("shown t 2.00 µs · computed 4.00 µs"),
        "{screen}"
    );
    insta::assert_snapshot!(screen);
    press(
        &mut app,
        &[KeyEvent::new(KeyCode::Char('3'), KeyModifiers::NONE)],
    );
    insta::assert_snapshot!("run_view_200x60_delamination", text(&mut app, 200, 60));
}

#[test]
fn folders_that_are_not_complete_runs_get_a_message_naming_what_is_missing() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let err = |dir: &Path| {
        open_run(dir, Theme::default())
            .expect_err("refused")
            .to_string()
    };
    let e = err(&tmp.path().join("nowhere"));
    assert!(e.contains("nowhere: no such folder"), "{e}");
    let e = err(tmp.path());
    assert!(
        e.contains("not a complete pdimpact run folder")
            && e.contains("manifest.json, summary.json, frames.bin"),
        "{e}"
    );
    // A run without frames says why and how to get them.
    let plain = tmp.path().join("plain");
    let out = run_tiny(&plain, &["--no-frames"]);
    assert!(out.status.success());
    let e = err(&plain);
    assert!(
        e.contains("no frames.bin") && e.contains("--no-frames"),
        "{e}"
    );
    assert!(e.contains("run --from"), "{e}");
    // A damaged frames file is named.
    let copy = tmp.path().join("copy");
    std::fs::create_dir(&copy).expect("mkdir");
    for f in ["manifest.json", "summary.json", FRAMES_FILE] {
        std::fs::copy(recorded().join(f), copy.join(f)).expect("copy");
    }
    let bytes = std::fs::read(copy.join(FRAMES_FILE)).expect("read");
    std::fs::write(copy.join(FRAMES_FILE), &bytes[..bytes.len() / 2]).expect("write");
    let e = err(&copy);
    assert!(
        e.contains("copy/frames.bin") && e.contains("truncated"),
        "{e}"
    );
    // Viewing writes nothing into the folder.
    let before = std::fs::read_dir(recorded()).expect("ls").count();
    let _ = open_run(recorded(), Theme::default()).expect("opens");
    assert_eq!(std::fs::read_dir(recorded()).expect("ls").count(), before);
}

#[test]
fn export_at_the_present_writes_state_vtu_with_every_node() {
    let overrides: Vec<String> = ["geometry.radius_m=0.004", "run.end_time_s=1e-2"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let scenario = config::load_sets("small-plate", &overrides).expect("preset");
    let runner = Runner::start(scenario, 1, Some(1)).expect("spawn");
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut nodes = None;
    while Instant::now() < deadline {
        if let Ok(u) = runner.updates().recv_timeout(Duration::from_millis(50)) {
            nodes = u.info.map(|i| i.nodes).or(nodes);
            if u.snapshot.is_some_and(|s| s.step > 2) {
                break;
            }
        }
    }
    let nodes = nodes.expect("the run was built");
    // Frames came for t = 0 and every sample step.
    let first = runner
        .frames()
        .recv_timeout(Duration::from_secs(5))
        .expect("frame 0");
    assert_eq!((first.step, first.history.len()), (0, 1));
    runner.send(Command::ReportState(state_vtu_encoder()));
    let report = runner
        .reports()
        .recv_timeout(Duration::from_secs(20))
        .expect("an answer")
        .expect("a report");
    assert!(report.state.is_some());
    let dir = tempfile::tempdir().expect("tempdir");
    let job = ExportJob {
        name: "small".to_owned(),
        parts: vec![(String::new(), report)],
        past: None,
    };
    let folder =
        write_export(dir.path(), &job, UNIX_EPOCH, &AtomicBool::new(false)).expect("export");
    let vtu = Vtu::read(&folder.join("state.vtu"));
    assert_eq!(vtu.points, nodes, "one point per plate node");
    assert_eq!(vtu.values("damage").len(), nodes);
    assert!(folder.join("summary.json").exists());
}
