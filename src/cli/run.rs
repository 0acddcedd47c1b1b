//! `pdimpact run`: one preset, headless, with a progress bar and the result files.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use super::{load_case, sim_error, CaseArgs, CliError};
use crate::batch;
use crate::report::{self, Summary};
use crate::sim::Simulation;

/// Arguments of `pdimpact run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Folder for summary.json, timeseries.csv and damage.csv (created if missing).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The default job until the terminal explorer exists: the paper's first isotropic case.
pub fn run_default() -> Result<(), CliError> {
    run(&RunArgs {
        case: CaseArgs {
            preset: "iso-60".into(),
            overrides: Vec::new(),
            threads: None,
        },
        out: None,
        quiet: false,
    })
}

/// Run the case, print the summary, write the files.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let scenario = load_case(&args.case)?;
    let mut sim =
        Simulation::new(&scenario, args.case.threads).map_err(|e| sim_error(&scenario, e))?;
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create output folder {}", dir.display()))?;
    }
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second handler cannot be installed (e.g. in tests running several commands); then Ctrl-C
        // simply ends the process as usual.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let bar = progress_bar(&sim, args.quiet);
    let result = batch::run_to_end(&mut sim, &|| stop.load(Ordering::SeqCst), &mut |s| {
        bar.set_position(s.step_count());
        bar.set_message(format!("t = {:7.2} µs", s.time_s() * 1e6));
    });
    bar.finish_and_clear();
    let summary = Summary::new(&sim, &result);
    print!("{}", summary.text());
    if let Some(dir) = &args.out {
        report::write_summary(&dir.join("summary.json"), &summary)
            .context("cannot write summary.json")?;
        report::write_timeseries(&dir.join("timeseries.csv"), &result.history)
            .context("cannot write timeseries.csv")?;
        report::write_damage(&dir.join("damage.csv"), &sim).context("cannot write damage.csv")?;
        println!(
            "  wrote {}/{{summary.json, timeseries.csv, damage.csv}}",
            dir.display()
        );
    }
    match result.failure {
        Some(e) => Err(CliError::Runtime(e.into())),
        None if result.interrupted => Err(CliError::Interrupted),
        None => Ok(()),
    }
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
