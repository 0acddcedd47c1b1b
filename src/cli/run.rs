//! `pdimpact run`: one preset, headless, with a progress bar and the result files; and the case
//! runner that `sweep` and `compare` share ([`execute`]).

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use super::{load_case, sim_error, CaseArgs, CliError};
use crate::batch::{self, BatchResult};
use crate::config::{Override, Scenario};
use crate::export::checkpoint::{self, CheckpointError, Payload};
use crate::export::frames::{self, FramesState, FramesWriter};
use crate::export::manifest::{self, CaseInfo, Manifest, Program, RunInfo, TimeStep};
use crate::export::spool::{self, SampleLog, SampleLogState};
use crate::export::{self, outdir, Foreign, OutDir, Prepare, VtuFormat, VtuSeries};
use crate::report::{self, Summary};
use crate::sim::{observe, SetupHook, SetupStage, SimError, Simulation};

/// Arguments of `pdimpact run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Embedded preset name (see `pdimpact presets`) or path to a TOML file.
    #[arg(
        long,
        short = 'p',
        required_unless_present = "from",
        conflicts_with = "from"
    )]
    pub preset: Option<String>,
    /// Override a preset value, e.g. `--set projectile.velocity_m_s=100` (repeatable).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Worker threads, 1 to 4 × the cores (default: all cores). Results do not depend on it.
    #[arg(long, value_parser = super::parse_threads)]
    pub threads: Option<usize>,
    /// Re-run the case recorded in DIR/manifest.json, bit for bit (`--set` makes a variation of it).
    #[arg(long, value_name = "DIR")]
    pub from: Option<PathBuf>,
    /// Folder for summary.json, timeseries.csv, damage.csv, damage.png, final.vtu, frames.bin and manifest.json
    /// (created if missing; nothing is written unless the run starts). The run replaces the folder
    /// whole when it ends: it is built beside it as .NAME.pdimpact-PID-N and swapped in.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace --out even if it holds files pdimpact did not write (they are deleted).
    #[arg(long, requires = "out")]
    pub force: bool,
    /// Also write vtu/step-NNNNNN.vtu every T µs of simulated time, listed in run.pvd (needs --out).
    /// While the run goes on the folder is built as OUT.live beside OUT, so ParaView can open
    /// OUT.live/run.pvd (and reload it); at the end that folder becomes OUT.
    #[arg(long, value_name = "T", requires = "out")]
    pub export_every_us: Option<f64>,
    /// Write the run's whole state every T µs of simulated time (and when stopped by a signal) into
    /// .NAME.checkpoint beside --out; the same command run again resumes from it, to the same bits
    /// (needs --out; see docs/REPRODUCING.md).
    #[arg(long, value_name = "T", requires = "out")]
    pub checkpoint_every_us: Option<f64>,
    /// Do not write final.vtu.
    #[arg(long)]
    pub no_vtu: bool,
    /// Do not write frames.bin (the damage maps of every sample step, for `pdimpact view` and scrubbing).
    #[arg(long)]
    pub no_frames: bool,
    /// Encoding of final.vtu and the frames: zlib-compressed binary, or ASCII text.
    #[arg(long, value_enum, default_value_t = VtuFormat::Binary)]
    pub vtu_format: VtuFormat,
    /// No progress bar.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// Run the case, print the summary, write the files.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let started = Instant::now();
    let scenario = match (&args.from, &args.preset) {
        (Some(dir), _) => scenario_from(dir, &args.overrides)?,
        (None, Some(preset)) => load_case(&CaseArgs {
            preset: preset.clone(),
            overrides: args.overrides.clone(),
            threads: args.threads,
        })?,
        (None, None) => return Err(CliError::Input("give --preset NAME or --from DIR".into())),
    };
    let outputs = Outputs {
        dir: args.out.as_deref(),
        vtu: !args.no_vtu,
        frames: !args.no_frames,
        vtu_format: args.vtu_format,
        export_every_us: args.export_every_us,
        checkpoint_every_us: args.checkpoint_every_us,
    };
    if let (Some(dir), Some(_)) = (&args.out, args.export_every_us) {
        println!(
            "  VTU frames while the run goes on: {}/{} (the folder becomes {} when the run ends)",
            outdir::live_path(dir).display(),
            export::series::COLLECTION,
            dir.display()
        );
    }
    let stop = interrupt_flag();
    let mut bar: Option<ProgressBar> = None;
    let setup_bar = setup_bar(args.quiet);
    let foreign = if args.force {
        Foreign::Replace
    } else {
        Foreign::RefuseOfferForce
    };
    let outcome = execute_case(
        &scenario,
        args.threads,
        &outputs,
        foreign,
        Hooks {
            setup: &mut |stage, done| {
                setup_bar.set_message(match stage {
                    SetupStage::Bonds => "finding the bonds",
                    SetupStage::TimeStep => "computing the stable time step (ω_max)",
                    SetupStage::Contact => "listing the contact pairs",
                });
                setup_bar.set_position((done * 100.0) as u64);
                setup_bar.tick();
                if crate::stop::requested() {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
            stop: &|| stop.load(Ordering::SeqCst),
            progress: &mut |s| {
                setup_bar.finish_and_clear();
                let b = bar.get_or_insert_with(|| progress_bar(s, args.quiet));
                b.set_position(s.step_count());
                b.set_message(format!("t = {:7.2} µs", s.time_s() * 1e6));
            },
        },
        started,
    );
    setup_bar.finish_and_clear();
    let outcome = outcome?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    print!("{}", outcome.summary);
    if let Some(e) = outcome.write_error {
        // The result is on stdout above; the folder keeps what it held before this run.
        let dir = args.out.as_deref().unwrap_or(Path::new("?"));
        return Err(CliError::Runtime(e.context(format!(
            "the results above were not written to {} (it keeps what it held before this run)",
            dir.display()
        ))));
    }
    if let Some(dir) = &args.out {
        // Joined as paths, so that `--out out/` does not print `out//{…}`.
        let files = format!("{{{}}}", outcome.files.join(", "));
        println!("  wrote {}", dir.join(files).display());
        if let Some((frames, every)) = outcome.frames {
            println!(
                "  wrote {frames} VTU frames every {every} steps ({:.3} µs) into {}, listed in {}",
                every as f64 * outcome.summary.dt_s * 1e6,
                dir.join(export::series::FRAMES_DIR).display(),
                dir.join(export::series::COLLECTION).display()
            );
        }
    }
    match outcome.failure {
        Some(e) => Err(CliError::Runtime(e.into())),
        None if outcome.summary.interrupted => Err(CliError::Interrupted),
        None => Ok(()),
    }
}

/// The scenario recorded in `dir/manifest.json`, with `overrides` applied on top.
fn scenario_from(dir: &Path, overrides: &[Override]) -> Result<Scenario, CliError> {
    let stored = export::read_manifest(dir)
        .map_err(|e| CliError::Input(format!("--from {}: {e}", dir.display())))?;
    let here = Program::current();
    if stored.program != here {
        eprintln!(
            "note: {} was written by {}; this is {}: results can differ if the physics changed in between",
            dir.display(),
            stored.program.describe(),
            here.describe()
        );
    }
    let label = dir.join(manifest::MANIFEST).display().to_string();
    // The stored preset has the stored overrides folded in: applying them again changes nothing, and
    // records in the new manifest every override that made the case, not only the new ones.
    let mut all = Override::parse_all(&stored.case.overrides)?;
    all.extend_from_slice(overrides);
    Ok(stored.scenario(&label, &all)?)
}

/// The process-wide stop flag, set by SIGINT, SIGTERM and SIGHUP ([`crate::stop`]); runs poll it every
/// step.
pub(super) fn interrupt_flag() -> Arc<AtomicBool> {
    crate::stop::install()
}

/// What to write for one case.
#[derive(Debug, Clone, Copy)]
pub(super) struct Outputs<'a> {
    /// Result folder; `None` writes nothing.
    pub dir: Option<&'a Path>,
    /// Write `final.vtu`.
    pub vtu: bool,
    /// Write `frames.bin` (the maps of every sample step).
    pub frames: bool,
    /// Encoding of the `.vtu` files.
    pub vtu_format: VtuFormat,
    /// Write a VTU frame every this many µs of simulated time.
    pub export_every_us: Option<f64>,
    /// Write a checkpoint every this many µs of simulated time, and resume from one found.
    pub checkpoint_every_us: Option<f64>,
}

/// What a case reports to and asks of its caller while it sets up and runs.
struct Hooks<'h> {
    /// Setup progress; `Break` cancels the setup.
    setup: &'h mut SetupHook<'h>,
    /// Polled every step: `true` stops the run.
    stop: &'h dyn Fn() -> bool,
    /// Called every few steps.
    progress: &'h mut dyn FnMut(&Simulation),
}

/// What [`execute`] produced.
#[derive(Debug)]
pub(super) struct CaseOutcome {
    pub summary: Summary,
    /// Files written into the result folder, relative to it (frames not listed).
    pub files: Vec<String>,
    /// (frames written, steps between frames) with `--export-every-us`.
    pub frames: Option<(usize, u64)>,
    /// The run stopped on a non-finite state; everything up to then is written.
    pub failure: Option<SimError>,
    /// Writing the result folder failed (it keeps what it held before); the summary is still valid.
    pub write_error: Option<anyhow::Error>,
}

/// Build the simulation, run it to its end (or until `stop()`), and write the result folder:
/// `timeseries.csv`, `damage.csv`, `damage.png` (+ `delamination.png`), `final.vtu`, `manifest.json`
/// and `summary.json`, built beside the folder and swapped in whole ([`OutDir`]), so the folder holds
/// one complete run or what it held before. Nothing is written when the case cannot start, and a
/// folder that cannot be used is refused before the run. `progress` is called every few steps.
/// A failed write is an error here (for `sweep` and `compare`); `run` uses [`execute_case`].
pub(super) fn execute(
    scenario: &Scenario,
    threads: Option<usize>,
    out: &Outputs,
    stop: &dyn Fn() -> bool,
    progress: &mut dyn FnMut(&Simulation),
    started: Instant,
) -> Result<CaseOutcome, CliError> {
    let mut setup = |_, _| {
        if crate::stop::requested() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let hooks = Hooks {
        setup: &mut setup,
        stop,
        progress,
    };
    let mut outcome = execute_case(scenario, threads, out, Foreign::Refuse, hooks, started)?;
    match outcome.write_error.take() {
        Some(e) => Err(CliError::Runtime(e)),
        None => Ok(outcome),
    }
}

/// Run `scenario` headless and write its result folder `out` as `pdimpact run --quiet --out OUT`
/// does (every file, built beside the folder and swapped in whole; a folder holding files pdimpact
/// did not write is refused), for programs that embed pdimpact, such as the Python package. No
/// signal handler is installed: `stop` is polled during the setup and every step, and a stop writes
/// the folder marked interrupted and returns [`CliError::Interrupted`]. Returns the run's summary.
pub fn run_into(
    scenario: &Scenario,
    threads: Option<usize>,
    out: &Path,
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Summary, CliError> {
    let outputs = Outputs {
        dir: Some(out),
        vtu: true,
        frames: true,
        vtu_format: VtuFormat::Binary,
        export_every_us: None,
        checkpoint_every_us: None,
    };
    let mut setup = |_, _| {
        if stop() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let hooks = Hooks {
        setup: &mut setup,
        stop,
        progress: &mut |_| {},
    };
    let outcome = execute_case(
        scenario,
        threads,
        &outputs,
        Foreign::Refuse,
        hooks,
        Instant::now(),
    )?;
    if let Some(e) = outcome.write_error {
        return Err(CliError::Runtime(e.context(format!(
            "the results were not written to {} (it keeps what it held before this run)",
            out.display()
        ))));
    }
    match outcome.failure {
        Some(e) => Err(CliError::Runtime(e.into())),
        None if outcome.summary.interrupted => Err(CliError::Interrupted),
        None => Ok(outcome.summary),
    }
}

/// [`execute`], but a failed write comes back in [`CaseOutcome::write_error`] with the summary, so that
/// the result can still be shown; `foreign` says what to do with a folder that holds files pdimpact
/// did not write.
fn execute_case(
    scenario: &Scenario,
    threads: Option<usize>,
    out: &Outputs,
    foreign: Foreign,
    hooks: Hooks,
    started: Instant,
) -> Result<CaseOutcome, CliError> {
    let Hooks {
        setup,
        stop,
        progress,
    } = hooks;
    let started_unix_s = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    if let Some(t) = threads {
        super::check_threads(t).map_err(|e| CliError::Input(format!("--threads {e}")))?;
    }
    // A folder that cannot be used is refused before the setup (which can take minutes).
    let out_error = |e| CliError::Input(format!("--out {e}"));
    // The folder as resolved (a symlink followed): the checkpoint and the spool are named after it, as
    // the lock and the build folder are, whichever path reaches it.
    let resolved = out
        .dir
        .map(|d| outdir::check(d, foreign))
        .transpose()
        .map_err(out_error)?;
    // The intervals in steps. With a numeric `run.dt_s` they are checked before the setup (which only
    // checks Δt); with "auto" Δt is known after it.
    let intervals = |dt_s: f64| -> Result<(Option<u64>, Option<u64>), CliError> {
        let steps = |flag, t: Option<f64>| t.map(|t| interval_steps(flag, t, dt_s)).transpose();
        Ok((
            steps("--export-every-us", out.export_every_us)?,
            steps("--checkpoint-every-us", out.checkpoint_every_us)?,
        ))
    };
    let early = scenario
        .spec
        .run
        .dt_s
        .seconds()
        .map(intervals)
        .transpose()?;
    let (ckpt_path, resumed) = open_checkpoint(out, resolved.as_deref(), scenario)?;
    let (mut sim, prior) = match resumed {
        Some(p) => {
            let Payload {
                sim: saved,
                last_sample,
                samples,
                frames,
                wall_time_s,
            } = p;
            let sim = Simulation::resume(scenario, threads, saved, setup)
                .map_err(|e| sim_error(scenario, e))?;
            let prior = Prior {
                last_sample,
                samples,
                frames,
                wall_time_s,
            };
            (sim, Some(prior))
        }
        None => (
            Simulation::new_with(scenario, threads, setup).map_err(|e| sim_error(scenario, e))?,
            None,
        ),
    };
    let (every_steps, ckpt_every) = match early {
        Some(known) => known,
        None => intervals(sim.dt_s())?,
    };
    let how = Prepare {
        foreign,
        live: every_steps.is_some(),
    };
    let folder = out
        .dir
        .map(|d| OutDir::prepare(d, how))
        .transpose()
        .map_err(out_error)?;
    let mut series = None;
    if let (Some(folder), Some(every)) = (&folder, every_steps) {
        series = Some(
            VtuSeries::new(folder.path(), every, out.vtu_format).with_context(|| {
                format!(
                    "cannot create {}/{}",
                    folder.path().display(),
                    export::series::FRAMES_DIR
                )
            })?,
        );
    }
    let mut export_error = None;
    let prior_wall_s = prior.as_ref().map_or(0.0, |p| p.wall_time_s);
    // The samples and frame records go to the spool as they come (export::spool): beside the folder
    // with the checkpoint that records their lengths, or inside the build folder.
    let spool_dir = match (&folder, &ckpt_path, resolved.as_deref()) {
        (Some(_), Some(_), Some(dir)) => Some(spool::dir_beside(dir)),
        (Some(f), ..) => Some(f.path().join(spool::IN_BUILD)),
        _ => None,
    };
    let (mut log, mut frames) = open_spool(spool_dir.as_deref(), &prior, out.frames, &ckpt_path)?;
    let mut spool_error = None;
    let mut frames_error = None;
    let mut saver = ckpt_path
        .as_deref()
        .zip(ckpt_every)
        .map(|(path, every)| Saver {
            path,
            every,
            spec: &scenario.spec,
            prior_wall_s,
            start: Instant::now(),
            last_step: sim.step_count(),
        });
    // The last sample given to the hook (the one a checkpoint records).
    let mut last_due = prior.as_ref().map(|p| p.last_sample);
    let mut on_step = |s: &Simulation, sample: Option<&crate::snapshot::Sample>| {
        if let Some(sample) = sample {
            last_due = Some(*sample);
            if let Some(Err(e)) = log.as_mut().map(|l| l.push(sample)) {
                spool_error = Some(e);
                return ControlFlow::Break(());
            }
            if let Some(Err(e)) = frames.as_mut().map(|w| w.push_sim(s)) {
                frames_error = Some(e);
                return ControlFlow::Break(());
            }
        }
        if let Some(Err(e)) = series.as_mut().map(|v| v.observe(s)) {
            export_error = Some(e);
            return ControlFlow::Break(());
        }
        if let (Some(saver), Some(log), Some(last)) = (saver.as_mut(), log.as_mut(), last_due) {
            if s.step_count().is_multiple_of(saver.every) && !s.is_finished() {
                saver.save(s, last, log, frames.as_mut());
            }
        }
        ControlFlow::Continue(())
    };
    let mut result = match &prior {
        Some(p) => batch::continue_to_end_with(
            &mut sim,
            (p.last_sample, p.samples.samples),
            stop,
            progress,
            &mut on_step,
        ),
        None => batch::run_to_end_with(&mut sim, stop, progress, &mut on_step),
    };
    result.wall_time_s += prior_wall_s;
    // A run stopped by a signal, or at its end before the results are written, leaves a checkpoint
    // of where it is (without the closing sample of an interruption, which a run never stopped
    // does not have): a rerun resumes there. Not after a failure or a failed write.
    if let (Some(saver), Some(log), Some(last)) = (saver.as_mut(), log.as_mut(), last_due) {
        let clean = result.failure.is_none()
            && frames_error.is_none()
            && export_error.is_none()
            && spool_error.is_none();
        if clean && (sim.is_finished() || result.interrupted) {
            saver.save(&sim, last, log, frames.as_mut());
        }
    }
    // An interrupted or failed run ends with a sample of a step that was not due: record it and its
    // maps too.
    if result.closing_sample && spool_error.is_none() && frames_error.is_none() {
        if let Some(l) = log.as_mut() {
            spool_error = l.push(&result.last_sample).err();
        }
        if let Some(w) = frames.as_mut() {
            frames_error = w.push_sim(&sim).err();
        }
    }
    let summary = Summary::new(&sim, &result);
    let mut write_error = export_error
        .map(|e| anyhow::Error::new(e).context("cannot write a VTU frame"))
        .or_else(|| spool_error.map(|e| anyhow::anyhow!("cannot record the samples: {e}")))
        .or_else(|| {
            // A FramesError's message already holds its cause: keep the chain from saying it twice.
            frames_error.map(|e| anyhow::anyhow!("cannot record the frames: {e}"))
        });
    if write_error.is_none() {
        if let Some(v) = series.as_mut() {
            write_error = v
                .finish(&sim)
                .context("cannot write the last VTU frame")
                .err();
        }
    }
    let mut files = Vec::new();
    if let (Some(folder), Some(log), None) = (folder, log.as_mut(), &write_error) {
        let written = write_results(
            folder.path(),
            &sim,
            &result,
            &summary,
            out.vtu.then_some(out.vtu_format),
            (log, frames.as_mut()),
            (started, started_unix_s),
        )
        .and_then(|f| {
            // The spool of a run without checkpoints is not a result: it goes before the swap.
            if ckpt_path.is_none() {
                spool::remove(&folder.path().join(spool::IN_BUILD))
                    .context("cannot remove the samples' spool")?;
            }
            folder
                .commit()
                .context("cannot move the new results into place")?;
            Ok(f)
        });
        match written {
            Ok(f) => files = f,
            Err(e) => write_error = Some(e),
        }
    }
    // The results of a complete run are in place: its checkpoint (and spool) has served.
    if let (Some(path), Some(spool)) = (&ckpt_path, &spool_dir) {
        let complete = write_error.is_none() && !summary.interrupted && result.failure.is_none();
        if complete {
            if let Err(e) = checkpoint::remove(path, spool) {
                eprintln!("warning: cannot remove {}: {e}", path.display());
            }
        } else if path.exists() && result.failure.is_none() {
            // The step the checkpoint holds: the last one written (a failed write keeps the one before).
            let held = saver.as_ref().map_or(0, |s| s.last_step);
            eprintln!(
                "note: {} holds the run at step {held}{}; the same command resumes it",
                path.display(),
                if held == sim.step_count() {
                    String::new()
                } else {
                    format!(
                        " (not {}: the later checkpoints could not be written)",
                        sim.step_count()
                    )
                }
            );
        } else if !path.exists() {
            // No checkpoint was written (e.g. a failure before the first): nothing to resume.
            let _ = spool::remove(spool);
        }
    }
    Ok(CaseOutcome {
        summary,
        files,
        frames: series.map(|v| (v.frames(), v.every_steps())),
        failure: result.failure,
        write_error,
    })
}

/// What a resumed checkpoint brings besides the simulation ([`Payload`] without its `sim`).
struct Prior {
    /// The last sample taken.
    last_sample: crate::snapshot::Sample,
    /// The samples' spool length.
    samples: SampleLogState,
    /// The frames' spool lengths, when the run writes frames.
    frames: Option<FramesState>,
    /// Wall time of the earlier parts of the run (s).
    wall_time_s: f64,
}

/// The run's sample log and frames writer in the spool folder `dir` (none without a result folder):
/// created empty, or cut back to a resumed checkpoint's lengths. A spool that no longer holds what the
/// checkpoint recorded is refused (exit status 2), naming both.
fn open_spool(
    dir: Option<&Path>,
    prior: &Option<Prior>,
    with_frames: bool,
    ckpt_path: &Option<PathBuf>,
) -> Result<(Option<SampleLog>, Option<FramesWriter>), CliError> {
    let Some(dir) = dir else {
        return Ok((None, None));
    };
    let cannot = |e: std::io::Error| {
        CliError::Runtime(anyhow::anyhow!(
            "cannot create the spool {}: {e}",
            dir.display()
        ))
    };
    match prior {
        Some(Prior {
            samples,
            frames: frames_state,
            ..
        }) => {
            let refused = |e: std::io::Error| {
                CliError::Input(format!(
                    "--checkpoint-every-us: {} does not hold what {} recorded ({e}); delete the checkpoint to start the run afresh",
                    dir.display(),
                    ckpt_path.as_deref().unwrap_or(dir).display()
                ))
            };
            let log = SampleLog::reopen(dir, *samples).map_err(refused)?;
            let frames = match (frames_state, with_frames) {
                (Some(state), true) => {
                    Some(FramesWriter::reopen(dir, state.clone()).map_err(refused)?)
                }
                _ => None,
            };
            Ok((Some(log), frames))
        }
        None => {
            spool::create_dir(dir).map_err(cannot)?;
            let log = SampleLog::create(dir).map_err(cannot)?;
            let frames = with_frames
                .then(|| FramesWriter::create(dir))
                .transpose()
                .map_err(cannot)?;
            Ok((Some(log), frames))
        }
    }
}

/// The checkpoint file of a run with `--checkpoint-every-us`, and its contents when there is one to
/// resume. A checkpoint of another binary or case, or a damaged one, is refused (exit status 2) before
/// anything runs; so is `--checkpoint-every-us` with `--export-every-us` (the VTU series of the stopped
/// run is not part of a checkpoint).
fn open_checkpoint(
    out: &Outputs,
    resolved: Option<&Path>,
    scenario: &Scenario,
) -> Result<(Option<PathBuf>, Option<Payload>), CliError> {
    let Some(dir) = resolved else {
        return Ok((None, None));
    };
    if let Some(t) = out
        .checkpoint_every_us
        .filter(|t| !(t.is_finite() && *t > 0.0))
    {
        return Err(CliError::Input(format!(
            "--checkpoint-every-us {t}: allowed a finite interval > 0 (µs of simulated time, at least one time step)"
        )));
    }
    if out.checkpoint_every_us.is_none() {
        let path = checkpoint::path_for(dir);
        if path.exists() {
            eprintln!(
                "note: {} holds an unfinished run of this folder; this run starts afresh (add --checkpoint-every-us T to resume it instead)",
                path.display()
            );
        }
        return Ok((None, None));
    }
    if out.export_every_us.is_some() {
        return Err(CliError::Input(
            "--checkpoint-every-us cannot be combined with --export-every-us (a checkpoint does not hold the VTU series written so far): use one of them".into(),
        ));
    }
    let path = checkpoint::path_for(dir);
    let found = checkpoint::read(&path, &scenario.spec).map_err(|e| match e {
        CheckpointError::Refused { .. } => CliError::Input(format!("--checkpoint-every-us: {e}")),
        CheckpointError::Io { .. } => CliError::Runtime(anyhow::Error::new(e)),
    })?;
    let Some((header, payload)) = found else {
        return Ok((Some(path), None));
    };
    if out.frames && payload.frames.is_none() {
        return Err(CliError::Input(format!(
            "--checkpoint-every-us: {} was written by a run without frames.bin (--no-frames): resume it with --no-frames, or delete it to start afresh",
            path.display()
        )));
    }
    eprintln!(
        "note: resuming from {} at step {} (t = {:.3} µs)",
        path.display(),
        header.step,
        header.time_s * 1e6
    );
    Ok((Some(path), Some(payload)))
}

/// Writes the checkpoints of one run.
struct Saver<'a> {
    path: &'a Path,
    /// Steps between checkpoints.
    every: u64,
    spec: &'a crate::config::PresetFile,
    /// Wall time of the earlier parts of the run (s).
    prior_wall_s: f64,
    /// When this part's time loop started.
    start: Instant,
    /// The step of the last checkpoint written (or resumed).
    last_step: u64,
}

impl Saver<'_> {
    /// Write a checkpoint of `sim` with its last sample and the spool's lengths (after putting the
    /// spool on the disk), unless one of this step exists. A failed write is reported and the run goes
    /// on (the previous checkpoint stays whole).
    fn save(
        &mut self,
        sim: &Simulation,
        last_sample: crate::snapshot::Sample,
        log: &mut SampleLog,
        frames: Option<&mut FramesWriter>,
    ) {
        if sim.step_count() == self.last_step && self.path.exists() {
            return;
        }
        let payload = log.checkpoint().and_then(|samples| {
            Ok(Payload {
                sim: sim.capture(),
                last_sample,
                samples,
                frames: frames.map(FramesWriter::checkpoint).transpose()?,
                wall_time_s: self.prior_wall_s + self.start.elapsed().as_secs_f64(),
            })
        });
        let written = payload
            .map_err(|e| e.to_string())
            .and_then(|p| checkpoint::write(self.path, self.spec, &p).map_err(|e| e.to_string()));
        match written {
            Ok(()) => self.last_step = sim.step_count(),
            Err(e) => eprintln!(
                "warning: cannot write the checkpoint: {e}; the run goes on (a rerun resumes from the previous checkpoint, if any)"
            ),
        }
    }
}

/// Steps between two events every `t_us` µs (VTU frames, checkpoints; `flag` names the option for the
/// message): at least one time step.
fn interval_steps(flag: &str, t_us: f64, dt_s: f64) -> Result<u64, CliError> {
    let dt_us = dt_s * 1e6;
    if !(t_us.is_finite() && t_us > 0.0) || t_us < dt_us * (1.0 - 1e-9) {
        return Err(CliError::Input(format!(
            "{flag} {t_us}: allowed a finite interval ≥ the time step dt_s = {dt_s:e} s ({} µs)",
            (dt_us * 1e6).round() / 1e6
        )));
    }
    Ok(((t_us / dt_us).round() as u64).max(1))
}

/// Writes the result files; returns their names in writing order (`summary.json` last). `started`:
/// when the command started, as an instant and in Unix seconds.
fn write_results(
    dir: &Path,
    sim: &Simulation,
    result: &BatchResult,
    summary: &Summary,
    vtu: Option<VtuFormat>,
    (log, frames): (&mut SampleLog, Option<&mut FramesWriter>),
    (started, started_unix_s): (Instant, u64),
) -> anyhow::Result<Vec<String>> {
    let mut files = Vec::new();
    let mut done = |name: &str| files.push(name.to_string());
    report::write_timeseries_from(&dir.join("timeseries.csv"), &mut log.samples()?)
        .context("cannot write timeseries.csv")?;
    done("timeseries.csv");
    report::write_damage(&dir.join("damage.csv"), sim).context("cannot write damage.csv")?;
    done("damage.csv");
    // The figures draw the final state; the time series is in timeseries.csv, not held here.
    let snapshot = observe::snapshot(sim, 0, std::slice::from_ref(&result.last_sample));
    let label = format!(
        "{} at {} m/s",
        sim.scenario.name, sim.scenario.spec.projectile.velocity_m_s
    );
    for path in export::write_snapshot_pngs(
        dir,
        &snapshot,
        &label,
        &export::labels::plies(&sim.scenario.spec.material),
    )
    .context("cannot write damage.png")?
    {
        done(
            &path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        );
    }
    if let Some(format) = vtu {
        export::write_vtu_for(&dir.join("final.vtu"), sim, format)
            .context("cannot write final.vtu")?;
        done("final.vtu");
    }
    if let Some(w) = frames {
        frames::write_frames_from(dir, w, log, sim.end_time_s(), sim.dt_s())
            .map_err(|e| anyhow::anyhow!("cannot write frames.bin: {e}"))?;
        done(frames::FRAMES_FILE);
    }
    done(manifest::MANIFEST);
    done("summary.json");
    let scenario = &sim.scenario;
    let m = Manifest {
        format: manifest::FORMAT,
        program: Program::current(),
        node_order: manifest::NODE_ORDER,
        case: CaseInfo {
            name: scenario.name.clone(),
            source: scenario.source.label.clone(),
            overrides: scenario
                .source
                .overrides
                .iter()
                .map(Override::to_string)
                .collect(),
        },
        preset: &scenario.spec,
        preset_toml: manifest::preset_toml(&scenario.spec)
            .context("cannot write the preset as TOML")?,
        constants: &sim.body().constants,
        time_step: TimeStep {
            dt_s: sim.dt_s(),
            dt_crit_s: sim.stability.dt_crit_s,
            dt_eq14_s: sim.stability.dt_eq14_s,
            omega_max_rad_s: sim.stability.omega_max_rad_s,
        },
        run: RunInfo {
            nodes: summary.nodes,
            bonds: summary.bonds,
            steps: summary.steps,
            time_s: summary.time_s,
            end_time_s: summary.end_time_s,
            threads: summary.threads,
            wall_time_s: summary.wall_time_s,
            total_wall_time_s: started.elapsed().as_secs_f64(),
            started_unix_s,
            interrupted: summary.interrupted,
            failure: summary.failure.clone(),
        },
        files: files.clone(),
    };
    export::write_manifest(dir, &m).context("cannot write manifest.json")?;
    report::write_summary(&dir.join("summary.json"), summary)
        .context("cannot write summary.json")?;
    Ok(files)
}

/// The setup bar: percent of the current setup stage, with a spinner that keeps turning.
fn setup_bar(quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(100);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] setup: {msg} {pos:>3}%")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

fn progress_bar(sim: &Simulation, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(sim.total_steps());
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} steps  {msg}  {per_sec}  ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_interval_rounds_to_steps_and_rejects_bad_values() {
        let every = |t| interval_steps("--export-every-us", t, 2e-7).ok();
        assert_eq!(every(10.0), Some(50));
        assert_eq!(every(0.2), Some(1));
        assert_eq!(every(0.6), Some(3));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 0.1] {
            let e = interval_steps("--checkpoint-every-us", bad, 2e-7).expect_err("rejected");
            assert!(e.to_string().contains("--checkpoint-every-us"), "{e}");
        }
    }
}
