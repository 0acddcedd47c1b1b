//! Command-line interface: argument parsing and the subcommands. The binary's `main` only calls
//! [`main`]. Exit status: 0 success (complete results, even when a signal came after the last step),
//! 1 runtime failure, 2 bad input (preset, override or arguments), 128 + the signal number when SIGINT
//! (130), SIGHUP (129) or SIGTERM (143) stopped a run before its end (its results are marked
//! interrupted) or ended the explorer.

mod ballistic;
mod bench;
mod compare;
mod paper;
mod presets;
mod run;
mod screenshots;
mod sweep;
mod tui;
pub mod view;

pub use run::run_into;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::config::{self, ConfigError, Override, Scenario};
use crate::sim::SimError;

/// Bond-based peridynamic simulation of a rigid ball hitting a clamped circular plate.
#[derive(Debug, Parser)]
#[command(name = "pdimpact", version, about, long_about = None)]
pub struct Cli {
    // The command to run; none opens the terminal explorer. No doc comment: clap would turn it into
    // help text and change `pdimpact --help`.
    #[allow(missing_docs)]
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Preset selection shared by the commands that run a case.
#[derive(Debug, Clone, clap::Args)]
pub struct CaseArgs {
    /// Embedded preset name (see `pdimpact presets`) or path to a TOML file.
    #[arg(long, short = 'p')]
    pub preset: String,
    /// Override a preset value, e.g. `--set projectile.velocity_m_s=100` (repeatable).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Worker threads, 1 to 4 × the cores (default: all cores).
    #[arg(long, value_parser = parse_threads)]
    pub threads: Option<usize>,
}

/// The most worker threads a run may use: 4 × the cores. More only slows the run down (each step
/// waits for every thread) and, in the thousands, exhausts the system.
pub fn max_threads() -> usize {
    4 * std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Check a thread count: 1 to [`max_threads`]. Zero is refused rather than read as "all cores",
/// because leaving the option out already means that.
pub fn check_threads(threads: usize) -> Result<usize, String> {
    let max = max_threads();
    if (1..=max).contains(&threads) {
        Ok(threads)
    } else {
        Err(format!(
            "{threads} threads: allowed 1 to {max} (4 × the {} cores); leave --threads out to use all cores",
            max / 4
        ))
    }
}

/// The clap parser of `--threads`: a whole number checked by [`check_threads`].
pub fn parse_threads(arg: &str) -> Result<usize, String> {
    let n: usize = arg.trim().parse().map_err(|_| {
        format!(
            "{}: allowed a whole number from 1 to {}",
            config::clip(arg),
            max_threads()
        )
    })?;
    check_threads(n)
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a preset headless, with a progress bar: summary.json, timeseries.csv, damage.csv, damage.png,
    /// final.vtu and manifest.json.
    Run(run::RunArgs),
    /// Run a preset at many impact velocities: sweep.csv, sweep.png (Fig. 9) and one folder per point.
    Sweep(sweep::SweepArgs),
    /// Ballistic limit of a preset: bisection on perforation, then the Lambert–Jonas fit:
    /// limit.json, limit.csv, limit.png and one folder per probe. The bisection's probes run one after
    /// another; `--jobs` runs the fit's extra probes at the same time.
    BallisticLimit(ballistic::BallisticArgs),
    /// The paper, statement by statement: run what its 15 statements need under a hypothesis and
    /// write scorecard.md / scorecard.json (`--list` shows the hypotheses).
    Paper(paper::PaperArgs),
    /// Run two presets side by side: A | B | B − A damage pictures, compare.csv and compare.md.
    Compare(compare::CompareArgs),
    /// List the embedded presets, or print one (`presets show NAME [--derived]`).
    Presets(presets::PresetsArgs),
    /// Measure the force kernel and the whole step: directed bond updates per second.
    Bench(bench::BenchArgs),
    /// The terminal explorer: watch a run live, edit it, compare bond models, export (the default).
    Tui(tui::TuiArgs),
    /// Render explorer states of short real runs to PNG, without a display.
    Screenshots(screenshots::ScreenshotsArgs),
    /// Browse what a command wrote, read-only: a run, a sweep, a compare, a ballistic limit or a
    /// paper scorecard folder (tables, charts, runs side by side).
    View(view::ViewArgs),
}

/// A failure of a command, with the exit status it maps to.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad user input: exit status 2.
    #[error("{0}")]
    Input(String),
    /// A signal (SIGINT, SIGTERM, SIGHUP) stopped the run after its results were written: exit status
    /// 128 + the signal number ([`crate::stop::exit_status`]).
    #[error("interrupted: what was computed is written, marked \"interrupted\": true (nothing, if the stop came during the setup)")]
    Interrupted,
    /// Anything else: exit status 1.
    #[error(transparent)]
    Runtime(#[from] anyhow::Error),
}

impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> Self {
        CliError::Input(e.to_string())
    }
}

/// Takes the lock of a folder a command writes in place (a sweep, compare, ballistic-limit or paper
/// folder): a second command writing it at the same time is refused with exit status 2, naming the
/// first. `flag` names the option in the message.
pub fn lock_folder(
    flag: &str,
    dir: &std::path::Path,
) -> Result<crate::export::FolderLock, CliError> {
    crate::export::FolderLock::take(dir).map_err(|e| CliError::Input(format!("{flag} {e}")))
}

/// Load a case and map its errors to input errors.
pub fn load_case(args: &CaseArgs) -> Result<Scenario, CliError> {
    Ok(config::load(&args.preset, &args.overrides)?)
}

/// Turn a simulation start-up error into a CLI error; an unstable step is bad input located at
/// `run.dt_s`.
pub fn sim_error(scenario: &Scenario, e: SimError) -> CliError {
    match e {
        SimError::UnstableStep { .. } => {
            CliError::Input(scenario.source.error("run.dt_s", e.to_string()).to_string())
        }
        SimError::Model(m) => CliError::Input(format!("{}: {m}", scenario.source.label)),
        // A stop request during the setup: nothing was computed, nothing is written.
        SimError::Cancelled => CliError::Interrupted,
        other => CliError::Runtime(other.into()),
    }
}

/// Parse the arguments, run the command, print errors, return the exit status.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    // The explorer and the viewer end cleanly on a signal (terminal restored) and report it as a
    // shell does. A command that writes results does not: once its results are complete it exits 0
    // even if a signal came while it wrote them, and when a signal cut its work short it returns
    // `Interrupted` itself. Never complete results and a failing status at once.
    let interactive = matches!(
        cli.command,
        None | Some(Command::Tui(_)) | Some(Command::View(_))
    );
    let result = match cli.command {
        Some(Command::Run(args)) => run::run(&args),
        Some(Command::Sweep(args)) => sweep::sweep(&args),
        Some(Command::Compare(args)) => compare::compare(&args),
        Some(Command::BallisticLimit(args)) => ballistic::ballistic_limit(&args),
        Some(Command::Paper(args)) => paper::paper(&args),
        Some(Command::Presets(args)) => presets::presets(&args),
        Some(Command::Bench(args)) => bench::bench(&args),
        Some(Command::Tui(args)) => tui::tui(&args),
        Some(Command::Screenshots(args)) => screenshots::screenshots(&args),
        Some(Command::View(args)) => view::view(&args),
        None => tui::tui(&tui::TuiArgs::default()),
    };
    match result {
        // A command that ended cleanly on a signal (the explorer restores the terminal and returns)
        // still reports the signal, as a shell does.
        Ok(()) if interactive && crate::stop::signal().is_some() => {
            ExitCode::from(crate::stop::exit_status())
        }
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Input(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
        Err(CliError::Interrupted) => {
            eprintln!(
                "stopped by {}; {}",
                crate::stop::describe(),
                CliError::Interrupted
            );
            ExitCode::from(crate::stop::exit_status())
        }
        Err(CliError::Runtime(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
