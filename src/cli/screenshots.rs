//! `pdimpact screenshots`: render real explorer states to PNG without a display.
//!
//! Short runs of the default case (mid-run and final, in the large and the 80×24 layout, the
//! cross-section and delamination views and the help), a second case of the other material (a laminate
//! when the default is isotropic and the other way round; skipped when it cannot be run), and compare
//! mode are stepped
//! on this thread, fed to the explorer's [`App`] exactly as the runner would, drawn into a ratatui
//! `TestBackend` and painted with [`crate::tui::screenshot::buffer_to_png`]. The steps per second in
//! the status lines are the ones measured while stepping. Last, `pdimpact view` on a real sweep of the
//! small plate: its table and chart, and two of its points side by side.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::Terminal;

use super::sweep::{self, SweepArgs};
use super::view::{self, Opened};
use super::{sim_error, CliError};
use crate::config::MaterialSpec;
use crate::config::{self, Scenario};
use crate::export::frames::Frames;
use crate::export::write_atomic;
use crate::runner::{step_sampled, RunInfo, RunState, RunStats, Update};
use crate::sim::{observe, Simulation};
use crate::snapshot::{Sample, Snapshot};
use crate::tui::app::{App, Layer, MapId, Source, Target, View};
use crate::tui::browse::keys::Action as BrowseAction;
use crate::tui::browse::{self, Browser, Effect as BrowseEffect, Listing};
use crate::tui::keymap::{Action, ScrubMove};
use crate::tui::replay;
use crate::tui::screenshot::buffer_to_png;
use crate::tui::theme::{ColorDepth, Theme};
use crate::tui::{ui, DEFAULT_PRESET};

/// Arguments of `pdimpact screenshots`.
#[derive(Debug, clap::Args)]
pub struct ScreenshotsArgs {
    /// Folder for the PNGs (created if missing).
    #[arg(long, default_value = "screenshots")]
    pub out: PathBuf,
    /// The case to show [default: the explorer's default preset].
    #[arg(long, short = 'p')]
    pub preset: Option<String>,
    /// Second case, of the other material, shown once [default: iso-100 when the default case is a
    /// laminate, lam45-100 otherwise]; skipped when it cannot be run.
    #[arg(long)]
    pub other: Option<String>,
    /// Simulated time of the short runs (µs), above 0 and at most 10 000.
    #[arg(long, default_value_t = 60.0, value_parser = parse_end_us)]
    pub end_us: f64,
    /// Worker threads, 1 to 4 × the cores (default: all cores).
    #[arg(long, value_parser = super::parse_threads)]
    pub threads: Option<usize>,
    /// Size of the large shots in terminal cells, WIDTHxHEIGHT, from 80x24 to 400x150.
    #[arg(long, default_value = "160x48", value_parser = parse_size)]
    pub size: (u16, u16),
}

/// The smallest and largest `--size`: the explorer's compact layout, and a picture of 4000×3000 px.
const SIZE_RANGE: [(u16, u16); 2] = [(80, 24), (400, 150)];

fn parse_size(s: &str) -> Result<(u16, u16), String> {
    let [(w0, h0), (w1, h1)] = SIZE_RANGE;
    let allowed = format!("allowed WIDTHxHEIGHT from {w0}x{h0} to {w1}x{h1} terminal cells");
    let (w, h) = s
        .split_once(['x', '×'])
        .ok_or_else(|| format!("{s:?}: {allowed}"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u16>()
            .map_err(|_| format!("{s:?}: {allowed}"))
    };
    let (w, h) = (parse(w)?, parse(h)?);
    if !(w0..=w1).contains(&w) || !(h0..=h1).contains(&h) {
        return Err(format!("{s:?}: {allowed}"));
    }
    Ok((w, h))
}

fn parse_end_us(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(t) if t > 0.0 && t <= 1e4 => Ok(t),
        _ => Err(format!(
            "{}: allowed a time above 0 and at most 10000 µs",
            config::clip(s)
        )),
    }
}

/// Pixels per terminal cell in the PNGs.
const CELL_PX: (f32, f32) = (10.0, 20.0);

/// A run being stepped for the shots.
struct ShotRun {
    sim: Simulation,
    history: Vec<Sample>,
    build_s: f64,
    /// Steps and wall time of the last [`ShotRun::advance`], for an honest steps-per-second figure.
    last: (u64, Duration),
}

impl ShotRun {
    fn new(scenario: &Scenario, threads: Option<usize>) -> Result<ShotRun, CliError> {
        let start = Instant::now();
        let sim = Simulation::new(scenario, threads).map_err(|e| sim_error(scenario, e))?;
        let history = vec![observe::sample(&sim)];
        Ok(ShotRun {
            sim,
            history,
            build_s: start.elapsed().as_secs_f64(),
            last: (0, Duration::ZERO),
        })
    }

    /// Step to simulated time `t_us` (or the end).
    fn advance_to(&mut self, t_us: f64) -> Result<(), CliError> {
        let target = (t_us * 1e-6 / self.sim.dt_s()).round() as u64;
        let steps = target.saturating_sub(self.sim.step_count());
        let start = Instant::now();
        let before = self.sim.step_count();
        step_sampled(&mut self.sim, &mut self.history, steps)
            .map_err(|e| CliError::Runtime(e.into()))?;
        self.last = (self.sim.step_count() - before, start.elapsed());
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        observe::snapshot(&self.sim, 0, &self.history)
    }

    /// Feed the current state to `app` as `target`'s runner would.
    fn feed(&self, app: &mut App, target: Target) {
        let Some(run_id) = app.run(target).map(|r| r.run_id) else {
            return;
        };
        let mut snapshot = self.snapshot();
        snapshot.run_id = run_id;
        let state = if self.sim.is_finished() {
            RunState::Finished
        } else {
            RunState::Running
        };
        let info = Arc::new(RunInfo::of(&self.sim, self.build_s));
        let t0 = Instant::now();
        let (steps, wall) = self.last;
        let update = |snapshot: Snapshot, state: RunState| Update {
            run_id,
            state,
            snapshot: Some(Arc::new(snapshot)),
            info: Some(info.clone()),
            stats: RunStats::default(),
        };
        if state == RunState::Running && steps > 0 {
            let mut earlier = snapshot.clone();
            earlier.step = snapshot.step - steps;
            let _ = app.on_update(target, update(earlier, RunState::Running), t0);
        }
        let _ = app.on_update(target, update(snapshot, state), t0 + wall);
    }
}

/// Draw `app` into a `width`×`height` buffer (and record its hit boxes, for hovering).
fn draw(app: &mut App, width: u16, height: u16) -> anyhow::Result<Buffer> {
    let mut terminal = Terminal::new(TestBackend::new(width, height))?;
    let mut hits = None;
    terminal.draw(|frame| hits = Some(ui::draw(frame, app)))?;
    app.hitboxes = hits.unwrap_or_default();
    Ok(terminal.backend().buffer().clone())
}

/// Draw and write one PNG.
fn shot(app: &mut App, size: (u16, u16), out: &Path, name: &str) -> Result<(), CliError> {
    let buffer = draw(app, size.0, size.1)?;
    write_shot(&buffer, out, name)
}

/// Draw `pdimpact view`'s browser into a `width`×`height` buffer and write it as one PNG.
fn browse_shot(
    browser: &Browser,
    (width, height): (u16, u16),
    out: &Path,
    name: &str,
) -> Result<(), CliError> {
    let mut terminal =
        Terminal::new(TestBackend::new(width, height)).map_err(anyhow::Error::from)?;
    terminal
        .draw(|frame| browse::render::draw(frame, browser))
        .map_err(anyhow::Error::from)?;
    write_shot(terminal.backend().buffer(), out, name)
}

/// Paint a buffer and write it as `out/name`.
fn write_shot(buffer: &Buffer, out: &Path, name: &str) -> Result<(), CliError> {
    let (width, height) = (buffer.area.width, buffer.area.height);
    let png = buffer_to_png(buffer, CELL_PX.0, CELL_PX.1)
        .map_err(|e| CliError::Runtime(anyhow::anyhow!("{name}: {e}")))?;
    let path = out.join(name);
    write_atomic(&path, &png).with_context(|| format!("cannot write {}", path.display()))?;
    println!("  wrote {} ({width}×{height})", path.display());
    Ok(())
}

/// Point the mouse at the most damaged cell of the top face (after a draw placed the maps).
fn hover_damage(app: &mut App, size: (u16, u16)) -> anyhow::Result<()> {
    draw(app, size.0, size.1)?;
    let id = MapId {
        source: Source::Main,
        layer: Layer::Top,
    };
    let Some(grid) = app.grid(id) else {
        return Ok(());
    };
    let Some((_, area, stretch)) = app.hitboxes.maps.iter().find(|(m, _, _)| *m == id).copied()
    else {
        return Ok(());
    };
    // A node half-way between the centre and the rim along +x, on the centre row.
    let (col, row) = (grid.width * 5 / 8, grid.height / 2);
    let heatmap = crate::tui::heatmap::Heatmap::new(&grid).y_stretch(stretch);
    if let Some(p) = heatmap.position_of(area, col, row) {
        app.hover = app.hover_at(p);
    }
    Ok(())
}

/// The explorer for a scenario, as `pdimpact tui` opens it.
fn app_for(preset: &str, overrides: &[String], scenario: &Scenario) -> App {
    App::new(
        Theme::new(ColorDepth::TrueColor),
        preset,
        overrides,
        scenario.clone(),
    )
}

/// Render every screenshot into `args.out`.
pub fn screenshots(args: &ScreenshotsArgs) -> Result<(), CliError> {
    // Every argument is checked (by clap, above) and the folder taken before anything runs.
    let _lock = super::lock_folder("--out", &args.out)?;
    let preset = args
        .preset
        .clone()
        .unwrap_or_else(|| DEFAULT_PRESET.to_string());
    let overrides = vec![format!("run.end_time_s={:e}", args.end_us * 1e-6)];
    let scenario = config::load_sets(&preset, &overrides)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let large = args.size;
    let small = (80, 24);
    let mid_us = (args.end_us * 0.4).round();

    println!("{preset}: stepping to {mid_us} µs and {} µs…", args.end_us);
    let mut run = ShotRun::new(&scenario, args.threads)?;
    let mut app = app_for(&preset, &overrides, &scenario);
    run.advance_to(mid_us)?;
    run.feed(&mut app, Target::Main);
    hover_damage(&mut app, large)?;
    shot(&mut app, large, &args.out, "default-mid.png")?;
    app.hover = None;
    run.advance_to(args.end_us)?;
    run.feed(&mut app, Target::Main);
    shot(&mut app, large, &args.out, "default-final.png")?;
    app.view = View::CrossSection;
    shot(&mut app, large, &args.out, "cross-section.png")?;
    let laminate = matches!(scenario.spec.material, MaterialSpec::Laminate(_));
    if laminate {
        app.view = View::Delamination;
        shot(&mut app, large, &args.out, "delamination.png")?;
    }
    app.view = View::Faces;
    // The compact layout, with an edited-but-unapplied velocity.
    app.form.focus = crate::tui::form::FieldId::Velocity;
    app.apply(Action::Increase);
    app.apply(Action::Increase);
    shot(&mut app, small, &args.out, "default-80x24.png")?;
    app.apply(Action::Revert);
    app.apply(Action::ToggleHelp);
    shot(&mut app, small, &args.out, "help-80x24.png")?;
    app.apply(Action::ToggleHelp);
    drop(run);

    let other = args
        .other
        .clone()
        .unwrap_or_else(|| if laminate { "iso-100" } else { "lam45-100" }.to_string());
    let name = format!("{}.png", crate::tui::export::name_stem(&other));
    match config::load_sets(&other, &overrides) {
        Ok(case) => match ShotRun::new(&case, args.threads) {
            Ok(mut run) => {
                println!("{other}: stepping to {} µs…", args.end_us);
                let mut app = app_for(&other, &overrides, &case);
                run.advance_to(args.end_us)?;
                run.feed(&mut app, Target::Main);
                shot(&mut app, large, &args.out, &name)?;
            }
            Err(e) => println!("  skipped {name}: {}", error_text(&e)),
        },
        Err(e) => println!("  skipped {name}: {e}"),
    }

    let compare_us = mid_us;
    println!("{preset}: compare mode, PMB and rate to {compare_us} µs…");
    let mut app = app_for(&preset, &overrides, &scenario);
    app.apply(Action::ToggleCompare);
    for target in [Target::Pmb, Target::Rate] {
        let Some(s) = app.run(target).map(|r| r.scenario.clone()) else {
            continue;
        };
        let mut run = ShotRun::new(&s, args.threads)?;
        run.advance_to(compare_us)?;
        run.feed(&mut app, target);
    }
    app.notice = None;
    shot(&mut app, large, &args.out, "compare.png")?;
    shot(&mut app, small, &args.out, "compare-80x24.png")?;
    view_shots(args, large, small)
}

/// `pdimpact view` on a real sweep of the small plate (40 to 100 m/s, run into a temporary folder
/// that is removed afterwards): the table with its chart, two points side by side, and the last point
/// opened as a recorded run scrubbed to mid-time.
fn view_shots(
    args: &ScreenshotsArgs,
    large: (u16, u16),
    small: (u16, u16),
) -> Result<(), CliError> {
    let tmp = std::env::temp_dir().join(format!("pdimpact-screenshots-{}", std::process::id()));
    let dir = tmp.join("sweep-small-plate");
    println!("small-plate: a sweep at 40–100 m/s for `pdimpact view`…");
    let result = (|| {
        sweep::sweep(&SweepArgs {
            preset: Some("small-plate".into()),
            velocities: Some("40:100:20".into()),
            vary: Vec::new(),
            overrides: Vec::new(),
            out: Some(dir.clone()),
            emit_jobs: None,
            collect: None,
            run_point: None,
            no_vtu: true,
            pool: sweep::PoolArgs {
                jobs: 1,
                threads: args.threads.map(|t| t as u64),
                no_frames: false,
                quiet: true,
                checkpoint_every_us: None,
            },
        })?;
        let Opened::Browse(listing) = view::open(&dir, None)? else {
            return Err(CliError::Runtime(anyhow::anyhow!(
                "the sweep did not open as a sweep"
            )));
        };
        // The folder as a user would have named it, not the temporary path.
        let listing = Listing {
            folder: PathBuf::from("out/sweep-small-plate"),
            ..*listing
        };
        let mut browser = Browser::new(Theme::new(ColorDepth::TrueColor), listing);
        browser.apply(BrowseAction::Down);
        browse_shot(&browser, large, &args.out, "view-sweep.png")?;
        browse_shot(&browser, small, &args.out, "view-sweep-80x24.png")?;
        let mut effects = browser.apply(BrowseAction::Mark);
        browser.apply(BrowseAction::End);
        effects.extend(browser.apply(BrowseAction::Mark));
        effects.extend(browser.apply(BrowseAction::Compare));
        for e in effects {
            if let BrowseEffect::LoadPair { names, dirs } = e {
                browser.show_pair(browse::load_pair(names, dirs, &view::last_frame));
            }
        }
        browser.notice = None;
        browse_shot(&browser, large, &args.out, "view-pair.png")?;
        // Enter on v100: its recorded run, scrubbed back to mid-time.
        let point = dir.join("v100");
        let frames = Frames::open(&point).map_err(|e| CliError::Runtime(e.into()))?;
        let mut app = replay::open_run(&point, Theme::new(ColorDepth::TrueColor))
            .map_err(|e| CliError::Runtime(e.into()))?;
        app.apply(Action::Scrub(ScrubMove::Start));
        app.apply(Action::Scrub(ScrubMove::Forward(frames.len() / 2)));
        app.notice = None;
        shot(&mut app, large, &args.out, "view-run-mid.png")
    })();
    let _ = std::fs::remove_dir_all(&tmp);
    result
}

fn error_text(e: &CliError) -> String {
    match e {
        CliError::Input(m) => m.clone(),
        CliError::Runtime(e) => format!("{e:#}"),
        other => other.to_string(),
    }
}
