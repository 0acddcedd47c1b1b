//! `pdimpact sweep`: one preset at many impact velocities, each point in its own folder, then
//! `sweep.csv` and the damaged-area-against-velocity plot (the paper's Fig. 9).
//!
//! Resumable (complete points are skipped), `--jobs` points at a time, and scalable out to a cluster
//! with `--emit-jobs` / `--collect` ([`scale_out`]).

mod points;
mod scale_out;
mod velocities;

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::CliError;
use crate::config::{self, Scenario};
use crate::export::tables::{write_sweep_csv, SummaryRecord, SweepRow};
use crate::export::{plot, write_atomic, Program};
pub(super) use points::{run_points, Point, PoolOptions};
pub(super) use velocities::{parse_velocities, velocity_label};

/// File name of the sweep description in the sweep folder.
pub const SWEEP_INFO: &str = "sweep.json";

/// Arguments of `pdimpact sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// Embedded preset name (see `pdimpact presets`) or path to a TOML file.
    #[arg(long, short = 'p', required_unless_present_any = ["collect", "run_point"])]
    pub preset: Option<String>,
    /// Impact velocities (m/s): START:STOP:STEP, inclusive (e.g. 30:200:10), or a list (60,100,140).
    #[arg(
        long,
        value_name = "LIST",
        required_unless_present_any = ["collect", "run_point"],
        allow_hyphen_values = true
    )]
    pub velocities: Option<String>,
    /// Override a preset value for every point, e.g. `--set run.end_time_s=2e-4` (repeatable).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Points run at the same time. Results do not depend on it.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=256))]
    pub jobs: u64,
    /// Threads per point (default: cores / jobs). Results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Sweep folder: DIR/sweep.csv, DIR/sweep.svg, DIR/sweep.png and DIR/vXXX/ per point. Points
    /// already complete in DIR are skipped.
    #[arg(long, value_name = "DIR", required_unless_present_any = ["emit_jobs", "collect", "run_point"], conflicts_with_all = ["emit_jobs", "collect"])]
    pub out: Option<PathBuf>,
    /// Do not run: write DIR/points/vXXX.toml, a Slurm job array DIR/sweep.slurm and a GNU parallel
    /// script DIR/run-parallel.sh.
    #[arg(long, value_name = "DIR", conflicts_with = "collect")]
    pub emit_jobs: Option<PathBuf>,
    /// Do not run: merge the per-point results in DIR (from --emit-jobs) into DIR/sweep.csv and the plot.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["preset", "velocities", "overrides"])]
    pub collect: Option<PathBuf>,
    /// Run one point of an --emit-jobs folder, DIR/LABEL (what the job scripts call); skipped when
    /// its results are complete.
    #[arg(long, value_name = "DIR/LABEL", conflicts_with_all = ["preset", "velocities", "overrides", "out", "emit_jobs", "collect"])]
    pub run_point: Option<PathBuf>,
    /// Do not write each point's final.vtu.
    #[arg(long)]
    pub no_vtu: bool,
    /// No progress bars.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// `sweep.json`: what a sweep folder holds, so `--collect` and people know the points and the case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepInfo {
    /// Program that planned the sweep.
    pub program: Program,
    /// `--preset` as given.
    pub preset: String,
    /// `--set` overrides applied to every point.
    pub overrides: Vec<String>,
    /// Damage threshold φ_c of the areas (from the preset).
    pub damage_threshold: f64,
    /// The points in velocity order.
    pub points: Vec<PointInfo>,
}

/// One point of `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointInfo {
    /// Folder name, e.g. `v060`.
    pub label: String,
    /// Impact velocity (m/s).
    pub velocity_m_s: f64,
}

impl SweepInfo {
    /// Title of the plot.
    fn title(&self) -> String {
        format!(
            "{}: damaged area (φ >= {}) vs impact velocity",
            self.preset, self.damage_threshold
        )
    }

    /// Writes `dir/sweep.json` atomically.
    fn write(&self, dir: &Path) -> Result<(), CliError> {
        let json = serde_json::to_vec_pretty(self).map_err(anyhow::Error::from)?;
        write_atomic(&dir.join(SWEEP_INFO), &json)
            .with_context(|| format!("cannot write {}", dir.join(SWEEP_INFO).display()))?;
        Ok(())
    }

    /// Reads `dir/sweep.json`.
    fn read(dir: &Path) -> Result<SweepInfo, String> {
        let path = dir.join(SWEEP_INFO);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| {
            format!(
                "{} is not a pdimpact sweep description: {e}",
                path.display()
            )
        })
    }
}

/// Run the sweep, or write / collect its cluster jobs.
pub fn sweep(args: &SweepArgs) -> Result<(), CliError> {
    if let Some(dir) = &args.collect {
        return scale_out::collect(dir);
    }
    if let Some(point) = &args.run_point {
        return scale_out::run_point(point, args.threads.map(|t| t as usize), args.quiet);
    }
    let (Some(preset), Some(list)) = (&args.preset, &args.velocities) else {
        return Err(CliError::Input(
            "give --preset NAME and --velocities LIST (or --collect DIR)".into(),
        ));
    };
    let velocities = parse_velocities(list).map_err(CliError::Input)?;
    let root = args
        .out
        .as_ref()
        .or(args.emit_jobs.as_ref())
        .cloned()
        .unwrap_or_default();
    let points = plan(preset, &args.overrides, &velocities, &root)?;
    let info = SweepInfo {
        program: Program::current(),
        preset: preset.clone(),
        overrides: args.overrides.clone(),
        damage_threshold: points[0].scenario.spec.output.damage_threshold,
        points: points
            .iter()
            .zip(&velocities)
            .map(|(p, &v)| PointInfo {
                label: p.label.clone(),
                velocity_m_s: v,
            })
            .collect(),
    };
    if let Some(dir) = &args.emit_jobs {
        let opts = scale_out::EmitOptions {
            threads: args.threads.map(|t| t as usize),
            jobs: args.jobs as usize,
            vtu: !args.no_vtu,
        };
        return scale_out::emit(dir, &info, &points, opts);
    }
    let opts = PoolOptions {
        jobs: args.jobs as usize,
        threads: args.threads.map(|t| t as usize),
        vtu: !args.no_vtu,
        quiet: args.quiet,
    };
    let report = run_points(&points, &opts, &mut |results| {
        write_outputs(&root, &info, results)
    })?;
    let done = report.results.iter().flatten().count();
    if done > 0 {
        write_outputs(&root, &info, &report.results)?;
    }
    println!(
        "sweep {}: {done} of {} points complete ({} run now, {} skipped){}",
        preset,
        points.len(),
        report.ran,
        report.skipped,
        if done > 0 {
            format!(" → {d}/sweep.csv, {d}/sweep.png", d = root.display())
        } else {
            String::new()
        }
    );
    if report.interrupted {
        eprintln!(
            "interrupted with {} points left: run the same command again to resume",
            points.len() - done
        );
        return Err(CliError::Interrupted);
    }
    if !report.failed.is_empty() {
        let list: Vec<String> = report
            .failed
            .iter()
            .map(|(l, w)| format!("{l}: {w}"))
            .collect();
        return Err(CliError::Runtime(anyhow::anyhow!(
            "{} points failed: {}",
            report.failed.len(),
            list.join("; ")
        )));
    }
    Ok(())
}

/// The points of a sweep: the preset with `--set` overrides and the velocity, each validated now so
/// that bad input stops the sweep before anything is written.
fn plan(
    preset: &str,
    overrides: &[String],
    velocities: &[f64],
    root: &Path,
) -> Result<Vec<Point>, CliError> {
    if let Some(o) = overrides
        .iter()
        .find(|o| o.split('=').next().map(str::trim) == Some("projectile.velocity_m_s"))
    {
        return Err(CliError::Input(format!(
            "--set {o}: the velocity of each point comes from --velocities; drop this override"
        )));
    }
    velocities
        .iter()
        .map(|&v| {
            let scenario = load_at(preset, overrides, Some(v))?;
            let label = velocity_label(v);
            Ok(Point {
                dir: root.join(&label),
                label,
                scenario,
            })
        })
        .collect()
}

/// Loads `preset` with `overrides` and, when given, the impact velocity `v` (m/s); an out-of-range
/// velocity is reported against `--velocities`.
pub(super) fn load_at(
    preset: &str,
    overrides: &[String],
    v: Option<f64>,
) -> Result<Scenario, CliError> {
    let mut sets = overrides.to_vec();
    let Some(v) = v else {
        return Ok(config::load(preset, &sets)?);
    };
    let set = format!("projectile.velocity_m_s={v}");
    sets.push(set.clone());
    config::load(preset, &sets).map_err(|mut e| {
        if e.origin == format!("--set {set}") {
            e.origin = format!("--velocities: {v} m/s");
        }
        e.into()
    })
}

/// Rewrites `sweep.json`, `sweep.csv` and the plot from the complete points (atomically, so an
/// interrupted sweep always leaves a consistent table).
fn write_outputs(
    dir: &Path,
    info: &SweepInfo,
    results: &[Option<SummaryRecord>],
) -> Result<(), CliError> {
    let rows: Vec<SweepRow> = results
        .iter()
        .flatten()
        .map(SweepRow::from_summary)
        .collect();
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    info.write(dir)?;
    write_sweep_csv(&dir.join("sweep.csv"), &rows).context("cannot write sweep.csv")?;
    plot::write_sweep_plot(dir, &info.title(), &rows).context("cannot write the sweep plot")?;
    Ok(())
}
