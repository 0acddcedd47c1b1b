//! The explorer's main loop: it owns the terminal and the runners, feeds input and runner updates to
//! the [`App`], carries out the app's [`Effect`]s, and redraws — only when something changed, and at
//! most `fps` times per second. Input is polled with a timeout tied to the frame rate, so the loop
//! never waits on the simulation.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};

use crossbeam_channel::{unbounded, Receiver, Sender};
use ratatui::crossterm::event::{self, Event};

use super::app::{App, Effect, Target};
use super::export::write_export;
use super::term::TerminalGuard;
use super::theme::{ColorDepth, Theme};
use super::{log, ui};
use crate::config::Scenario;
use crate::runner::{Command, RunState, Runner};

/// How the explorer was asked to run.
#[derive(Debug, Clone)]
pub struct Options {
    /// Preset name or file the form starts from.
    pub preset: String,
    /// `--set` overrides from the command line.
    pub overrides: Vec<String>,
    /// Worker threads per simulation (`None`: all cores).
    pub threads: Option<usize>,
    /// Colour depth to draw with.
    pub depth: ColorDepth,
    /// Characters to draw maps, bars and charts with.
    pub glyphs: super::theme::Glyphs,
    /// Most frames per second.
    pub fps: u32,
    /// Memory cap of the live run's ring of past frames (MB).
    pub history_mb: usize,
    /// The folder export folders are written in (`--exports`, made absolute so that the notice
    /// names it whole).
    pub exports: PathBuf,
}

/// How often the speed goes to the log.
const LOG_EVERY: Duration = Duration::from_secs(5);

/// How long a quit asked for by a signal waits for an export in progress before abandoning it (a
/// signal cannot press `q` a second time, and a second signal ends the process at once).
const SIGNAL_EXPORT_WAIT: Duration = Duration::from_secs(10);

/// The memory cap of a run's time series for a `--history-mb` of `mb`: an eighth of the frame ring's,
/// so that `--history-mb` bounds the whole explorer (a sample is ~180 bytes, a frame tens of kB).
fn series_cap_bytes(mb: usize) -> usize {
    (mb << 20) / 8
}

/// The export writers: where their results go, and the flag that abandons the one being written.
struct Exports {
    root: PathBuf,
    done: Sender<Result<PathBuf, String>>,
    abandon: Arc<AtomicBool>,
}

/// The runner threads: the main one, and the compare pair while compare mode is on.
struct Runners {
    main: Runner,
    pmb: Option<Runner>,
    rate: Option<Runner>,
    threads: Option<usize>,
    /// Memory cap of each run's time series (bytes).
    series_cap: usize,
}

impl Runners {
    fn get(&mut self, target: Target) -> std::io::Result<&Runner> {
        let (threads, cap) = (self.threads, self.series_cap);
        let slot = match target {
            Target::Main => return Ok(&self.main),
            Target::Pmb => &mut self.pmb,
            Target::Rate => &mut self.rate,
        };
        if slot.is_none() {
            *slot = Some(Runner::spawn_capped(threads, cap)?);
        }
        slot.as_ref()
            .ok_or_else(|| std::io::Error::other("runner vanished"))
    }

    fn existing(&self) -> Vec<(Target, &Runner)> {
        let mut out = vec![(Target::Main, &self.main)];
        if let Some(r) = &self.pmb {
            out.push((Target::Pmb, r));
        }
        if let Some(r) = &self.rate {
            out.push((Target::Rate, r));
        }
        out
    }
}

/// Drop runners on a helper thread, so that the UI does not wait for a run being built.
fn retire(runners: Vec<Runner>) {
    if runners.is_empty() {
        return;
    }
    for r in &runners {
        r.send(Command::Stop);
    }
    let _ = std::thread::Builder::new()
        .name("pdimpact-retire".into())
        .spawn(move || drop(runners));
}

/// Carry out the app's effects.
fn execute(effects: Vec<Effect>, runners: &mut Runners, exports: &Exports) -> std::io::Result<()> {
    for effect in effects {
        match effect {
            Effect::Send(target, command) => {
                if let Command::Restart(s, id) = &command {
                    log::line(&format!("{target:?}: restart run {id} with {}", s.name));
                }
                runners.get(target)?.send(command);
            }
            Effect::StopCompare => {
                let retired: Vec<Runner> = [runners.pmb.take(), runners.rate.take()]
                    .into_iter()
                    .flatten()
                    .collect();
                retire(retired);
            }
            Effect::WriteExport(job) => {
                let tx = exports.done.clone();
                let abandon = exports.abandon.clone();
                let root = exports.root.clone();
                abandon.store(false, Ordering::SeqCst);
                std::thread::Builder::new()
                    .name("pdimpact-export".into())
                    .spawn(move || {
                        let result = write_export(&root, &job, SystemTime::now(), &abandon)
                            .map_err(|e| format!("{}: {e}", root.display()));
                        log::line(&format!("export: {result:?}"));
                        let _ = tx.send(result);
                    })?;
            }
            Effect::AbandonExport => exports.abandon.store(true, Ordering::SeqCst),
            Effect::Suspend => super::term::request_suspend(),
        }
    }
    Ok(())
}

/// Log the speed of every run.
fn log_speed(app: &App) {
    for target in [Target::Main, Target::Pmb, Target::Rate] {
        let Some(run) = app.run(target) else {
            continue;
        };
        let (Some(s), stats) = (&run.snapshot, run.stats) else {
            continue;
        };
        let wall = stats.stepping_s + stats.sampling_s + stats.publishing_s;
        let average = if wall > 0.0 {
            s.step as f64 / wall
        } else {
            0.0
        };
        log::line(&format!(
            "{target:?} run {}: {:?} step {} t {:.2} µs; UI-measured {} steps/s; runner average \
             {average:.2} steps/s (stepping {:.2} s, sampling {:.2} s, snapshots {:.3} s = {:.2} %, {} published)",
            run.run_id,
            ui::state_label(&run.state).word,
            s.step,
            s.time_s * 1e6,
            run.speed
                .steps_per_s()
                .map_or("–".to_string(), |r| format!("{r:.2}")),
            stats.stepping_s,
            stats.sampling_s,
            stats.publishing_s,
            if wall > 0.0 { 100.0 * stats.publishing_s / wall } else { 0.0 },
            stats.published,
        ));
    }
}

/// Drain runner updates and reports into the app; returns the effects they caused.
fn poll_runners(app: &mut App, runners: &Runners) -> Vec<Effect> {
    let mut effects = Vec::new();
    for (target, runner) in runners.existing() {
        if let Some(update) = runner.try_update() {
            let was = app.run(target).map(|r| r.state.clone());
            effects.extend(app.on_update(target, update, Instant::now()));
            let now = app.run(target).map(|r| r.state.clone());
            if was != now {
                if let Some(RunState::Finished | RunState::Failed(_)) = now {
                    log_speed(app);
                }
            }
        }
        while let Ok(report) = runner.reports().try_recv() {
            effects.extend(app.on_report(target, report));
        }
        // Every frame, so that none is lost (the app keeps the main run's, within its cap).
        while let Ok(frame) = runner.frames().try_recv() {
            app.on_frame(target, frame);
        }
    }
    effects
}

/// Run the explorer on `scenario` until the user quits. The terminal is restored however this ends.
pub fn run(options: Options, scenario: Scenario) -> anyhow::Result<()> {
    let log_path = log::default_path();
    let _ = log::open(&log_path);
    log::line(&format!(
        "pdimpact tui: preset {} overrides {:?} threads {:?} depth {:?} fps {}",
        options.preset, options.overrides, options.threads, options.depth, options.fps
    ));
    let app = App::new(
        Theme::new(options.depth).with_glyphs(options.glyphs),
        &options.preset,
        &options.overrides,
        scenario,
    )
    .with_history_cap_mb(options.history_mb);
    drive(&options, app)
}

/// Drive `app` (a live one, or a recorded run's from [`super::replay::open_run`], which sends no
/// command) until the user quits: start its run, poll input and runners, draw.
pub fn drive(options: &Options, mut app: App) -> anyhow::Result<()> {
    let series_cap = series_cap_bytes(options.history_mb);
    let mut runners = Runners {
        main: Runner::spawn_capped(options.threads, series_cap)?,
        pmb: None,
        rate: None,
        threads: options.threads,
        series_cap,
    };
    let (done, export_rx): (_, Receiver<Result<PathBuf, String>>) = unbounded();
    let exports = Exports {
        root: options.exports.clone(),
        done,
        abandon: Arc::new(AtomicBool::new(false)),
    };
    execute(app.start(), &mut runners, &exports)?;
    let result = {
        let mut guard = TerminalGuard::new()?;
        event_loop(
            &mut guard,
            &mut app,
            &mut runners,
            &exports,
            &export_rx,
            options.fps,
        )
    };
    log_speed(&app);
    let Runners {
        main, pmb, rate, ..
    } = runners;
    retire([Some(main), pmb, rate].into_iter().flatten().collect());
    result
}

fn event_loop(
    guard: &mut TerminalGuard,
    app: &mut App,
    runners: &mut Runners,
    exports: &Exports,
    export_rx: &Receiver<Result<PathBuf, String>>,
    fps: u32,
) -> anyhow::Result<()> {
    let frame_time = Duration::from_secs_f64(1.0 / f64::from(fps.max(1)));
    // In raw mode Ctrl-C is a key; SIGINT, SIGTERM, SIGHUP or SIGQUIT from elsewhere (`kill`, a closed
    // terminal) end the loop cleanly too, so that the terminal is restored.
    let interrupted = crate::stop::install_with_quit();
    // When a signal asked to quit (it waits for an export in progress, at most SIGNAL_EXPORT_WAIT).
    let mut signalled: Option<Instant> = None;
    let mut last_draw: Option<Instant> = None;
    let mut last_log = Instant::now();
    let mut size = super::term::SizeWatch::new();
    loop {
        let effects = poll_runners(app, runners);
        execute(effects, runners, exports)?;
        while let Ok(result) = export_rx.try_recv() {
            app.on_export_done(result);
        }
        if interrupted.load(Ordering::SeqCst) {
            // A signal quits as `q` does, waiting for an export in progress; after the wait it
            // abandons the export, and after twice the wait it ends whatever the writer does.
            match signalled {
                None => {
                    signalled = Some(Instant::now());
                    execute(app.request_quit(), runners, exports)?;
                }
                Some(t) if t.elapsed() > 2 * SIGNAL_EXPORT_WAIT => return Ok(()),
                Some(t) if t.elapsed() > SIGNAL_EXPORT_WAIT && !app.abandoning() => {
                    execute(app.request_quit(), runners, exports)?;
                }
                Some(_) => {}
            }
        }
        if app.quit {
            return Ok(());
        }
        if guard.suspend_if_requested()? {
            app.dirty = true;
            last_draw = None;
        }
        let now = Instant::now();
        let next_frame = last_draw.map_or(now, |t| t + frame_time);
        if app.dirty && now >= next_frame {
            let mut hits = None;
            guard
                .terminal
                .draw(|frame| hits = Some(ui::draw(frame, app)))?;
            app.hitboxes = hits.unwrap_or_default();
            app.dirty = false;
            last_draw = Some(now);
        }
        if last_log.elapsed() >= LOG_EVERY {
            log_speed(app);
            last_log = Instant::now();
        }
        let timeout = if app.dirty {
            next_frame.saturating_duration_since(Instant::now())
        } else {
            frame_time
        };
        match super::term::wait_for_input(timeout) {
            super::term::Input::HungUp => return Ok(()),
            super::term::Input::Nothing => {
                if size.changed() {
                    app.dirty = true;
                }
            }
            // Every event the bytes hold (crossterm keeps what it parsed beyond the first).
            super::term::Input::Ready => {
                while !app.quit && event::poll(Duration::ZERO)? {
                    let effects = match event::read()? {
                        Event::Key(key) => app.handle_key(&key),
                        Event::Mouse(mouse) => app.handle_mouse(&mouse),
                        Event::Resize(..) => {
                            app.dirty = true;
                            Vec::new()
                        }
                        _ => Vec::new(),
                    };
                    execute(effects, runners, exports)?;
                }
            }
        }
    }
}
