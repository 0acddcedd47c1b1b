//! `pdimpact sweep`: one preset at many impact velocities (or at many values of any preset key, one
//! key a line, two a grid: [`vary`]), each point in its own folder, then `sweep.csv` and the plot of
//! damaged area against the varied key (the paper's Fig. 9 for velocities; a heat map for a grid).
//!
//! Resumable (complete points are skipped), `--jobs` points at a time, and scalable out to a cluster
//! with `--emit-jobs` / `--collect` ([`scale_out`]).

mod points;
mod scale_out;
mod vary;
mod velocities;

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::CliError;
use crate::config::{self, Override, Scenario};
use crate::export::tables::{write_keyed_sweep_csv, write_sweep_csv, SummaryRecord, SweepRow};
use crate::export::{plot, write_atomic, Program};
pub(super) use points::{run_points, status, Point, PoolArgs, PoolOptions, Status};

pub(super) use vary::{check_keys, grid, parse_vary, point_label, VELOCITY_KEY};
pub(super) use vary::{number_text, Vary};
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
    /// The short form of `--vary projectile.velocity_m_s=LIST`.
    #[arg(
        long,
        value_name = "LIST",
        required_unless_present_any = ["collect", "run_point", "vary"],
        allow_hyphen_values = true
    )]
    pub velocities: Option<String>,
    /// Vary any preset key: KEY=START:STOP:STEP (inclusive), KEY=a,b,c (numbers or words). Once: a line
    /// of points; twice: a grid (with --velocities, velocity is the first key).
    #[arg(long, value_name = "KEY=LIST", allow_hyphen_values = true)]
    pub vary: Vec<String>,
    /// Override a preset value for every point, e.g. `--set run.end_time_s=2e-4` (repeatable).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Sweep folder: DIR/sweep.csv, DIR/sweep.svg, DIR/sweep.png and DIR/vXXX/ per point. Points
    /// already complete in DIR are skipped.
    #[arg(long, value_name = "DIR", required_unless_present_any = ["emit_jobs", "collect", "run_point"], conflicts_with_all = ["emit_jobs", "collect"])]
    pub out: Option<PathBuf>,
    /// Do not run: write DIR/points/vXXX.toml, a Slurm job array DIR/sweep.slurm and a GNU parallel
    /// script DIR/run-parallel.sh.
    #[arg(long, value_name = "DIR", conflicts_with = "collect")]
    pub emit_jobs: Option<PathBuf>,
    /// Do not run: merge the per-point results in DIR (from --emit-jobs) into DIR/sweep.csv and the plot.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["preset", "velocities", "vary", "overrides"])]
    pub collect: Option<PathBuf>,
    /// Run one point of an --emit-jobs folder, DIR/LABEL (what the job scripts call); skipped when
    /// its results are complete.
    #[arg(long, value_name = "DIR/LABEL", conflicts_with_all = ["preset", "velocities", "vary", "overrides", "out", "emit_jobs", "collect"])]
    pub run_point: Option<PathBuf>,
    /// Do not write each point's final.vtu.
    #[arg(long)]
    pub no_vtu: bool,
    #[allow(missing_docs)]
    #[command(flatten)]
    pub pool: PoolArgs,
}

/// `sweep.json`: what a sweep folder holds, so `--collect` and people know the points and the case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepInfo {
    /// Program that planned the sweep.
    pub program: Program,
    /// `--preset` as given.
    pub preset: String,
    /// `--set` overrides applied to every point.
    pub overrides: Vec<Override>,
    /// Damage threshold φ_c of the areas (from the preset).
    pub damage_threshold: f64,
    /// The varied keys with their values (absent in sweeps written before `--vary`: velocity only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vary: Vec<Vary>,
    /// The points in order: by the first key, then by the second.
    pub points: Vec<PointInfo>,
}

/// One point of `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointInfo {
    /// Folder name, e.g. `v060`.
    pub label: String,
    /// Impact velocity (m/s).
    pub velocity_m_s: f64,
    /// The value of each varied key.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub values: Vec<String>,
}

impl SweepInfo {
    /// Title of the plot.
    fn title(&self) -> String {
        let against = match self.keys()[..] {
            [] => "impact velocity".to_string(),
            [k] if k == VELOCITY_KEY => "impact velocity".to_string(),
            [k] => k.to_string(),
            [a, b] => format!("{a} × {b}"),
            _ => String::new(),
        };
        format!(
            "{}: damaged area (φ >= {}) vs {against}",
            self.preset, self.damage_threshold
        )
    }

    /// The varied keys (empty for a velocity sweep written before `--vary`).
    fn keys(&self) -> Vec<&str> {
        self.vary.iter().map(|v| v.key.as_str()).collect()
    }

    /// The sweep is a plain velocity sweep (the original `sweep.csv` and Fig. 9 plot).
    fn is_velocity_line(&self) -> bool {
        matches!(self.keys()[..], [] | [VELOCITY_KEY])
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
        let text = crate::input_file::read_text(&path, crate::input_file::DOCUMENT_CAP)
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
        return scale_out::run_point(point, args.pool.threads(), args.pool.quiet);
    }
    let Some(preset) = &args.preset else {
        return Err(CliError::Input(
            "give --preset NAME and --velocities LIST or --vary KEY=LIST (or --collect DIR)".into(),
        ));
    };
    let vary = parse_keys(args.velocities.as_deref(), &args.vary).map_err(CliError::Input)?;
    let root = args
        .out
        .as_ref()
        .or(args.emit_jobs.as_ref())
        .cloned()
        .unwrap_or_default();
    let (points, values) = plan(preset, &args.overrides, &vary, &root)?;
    let info = SweepInfo {
        program: Program::current(),
        preset: preset.clone(),
        overrides: args.overrides.clone(),
        damage_threshold: points[0].scenario.spec.output.damage_threshold,
        vary,
        points: points
            .iter()
            .zip(values)
            .map(|(p, values)| PointInfo {
                label: p.label.clone(),
                velocity_m_s: p.scenario.spec.projectile.velocity_m_s,
                values,
            })
            .collect(),
    };
    if let Some(dir) = &args.emit_jobs {
        let opts = scale_out::EmitOptions {
            threads: args.pool.threads(),
            jobs: args.pool.jobs as usize,
            vtu: !args.no_vtu,
            frames: !args.pool.no_frames,
            checkpoint_every_us: args.pool.checkpoint_every_us,
        };
        return scale_out::emit(dir, &info, &points, opts);
    }
    let _lock = super::lock_folder("--out", &root)?;
    let opts = args.pool.options(!args.no_vtu);
    let report = run_points(&points, &opts, &mut |results| {
        write_outputs(&root, &info, results)
    })?;
    let done = report.results.iter().flatten().count();
    if done > 0 {
        write_outputs(&root, &info, &report.results)?;
    } else {
        remove_tables(&root);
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
    report.check_failed("points failed")?;
    Ok(())
}

/// Writes the cluster job files of arbitrary points into `dir` (for `paper --emit-jobs`): one preset per
/// point, the Slurm array and the GNU parallel script, each point run into `dir/LABEL`.
pub(super) fn emit_jobs(
    dir: &Path,
    preset: &str,
    overrides: &[Override],
    points: &[Point],
    threads: Option<usize>,
    vtu: bool,
    frames: bool,
) -> Result<(), CliError> {
    let info = SweepInfo {
        program: Program::current(),
        preset: preset.into(),
        overrides: overrides.to_vec(),
        damage_threshold: points
            .first()
            .map_or(0.3, |p| p.scenario.spec.output.damage_threshold),
        vary: Vec::new(),
        points: points
            .iter()
            .map(|p| PointInfo {
                label: p.label.clone(),
                velocity_m_s: p.scenario.spec.projectile.velocity_m_s,
                values: Vec::new(),
            })
            .collect(),
    };
    let opts = scale_out::EmitOptions {
        threads,
        jobs: std::thread::available_parallelism().map_or(1, |n| n.get()),
        vtu,
        frames,
        checkpoint_every_us: None,
    };
    scale_out::emit(dir, &info, points, opts)
}

/// The varied keys of `--velocities LIST` (first) and each `--vary KEY=LIST`.
fn parse_keys(velocities: Option<&str>, vary: &[String]) -> Result<Vec<Vary>, String> {
    let mut keys = Vec::new();
    if let Some(list) = velocities {
        let v = parse_velocities(list)?;
        keys.push(Vary {
            key: VELOCITY_KEY.into(),
            values: v.iter().map(|&x| number_text(x)).collect(),
            numeric: true,
        });
    }
    for arg in vary {
        let v = parse_vary(arg)?;
        if v.key == VELOCITY_KEY && velocities.is_some() {
            return Err(format!(
                "--vary {arg}: the velocity is already varied by --velocities; give one of them"
            ));
        }
        keys.push(v);
    }
    check_keys(&keys)?;
    Ok(keys)
}

/// The points of a sweep: the preset with `--set` overrides and one value of each varied key, each
/// validated now so that bad input stops the sweep before anything is written. Also returns each
/// point's values.
fn plan(
    preset: &str,
    overrides: &[Override],
    vary: &[Vary],
    root: &Path,
) -> Result<(Vec<Point>, Vec<Vec<String>>), CliError> {
    for v in vary {
        if let Some(o) = overrides.iter().find(|o| o.key() == v.key) {
            let by = if v.key == VELOCITY_KEY {
                "--velocities"
            } else {
                "--vary"
            };
            return Err(CliError::Input(format!(
                "--set {o}: {} of each point comes from {by}; drop this override",
                v.key
            )));
        }
    }
    let mut points = Vec::new();
    let mut values = Vec::new();
    for index in grid(vary) {
        let mut sets = overrides.to_vec();
        let mut these = Vec::new();
        for (v, &i) in vary.iter().zip(&index) {
            // The velocity as the number it is; other values as written (a word, an integer).
            sets.push(match v.numbers() {
                Some(n) if v.key == VELOCITY_KEY => Override::number(&v.key, n[i]),
                _ => Override::text(&v.key, &v.values[i]),
            });
            these.push(v.values[i].clone());
        }
        let scenario = config::load(preset, &sets).map_err(|mut e| {
            if let Some((v, &i)) = vary.iter().zip(&index).find(|(v, _)| {
                e.origin.starts_with("--set ") && e.position.is_none() && e.field == v.key
            }) {
                let value = &v.values[i];
                e.origin = if v.key == VELOCITY_KEY && vary.len() == 1 {
                    format!("--velocities: {value} m/s")
                } else {
                    format!("--vary {}: value {value}", v.key)
                };
            }
            CliError::from(e)
        })?;
        let label = point_label(vary, &index);
        points.push(Point {
            dir: root.join(&label),
            label,
            scenario,
        });
        values.push(these);
    }
    Ok((points, values))
}

/// Loads `preset` with `overrides` and, when given, the impact velocity `v` (m/s); an out-of-range
/// velocity is reported against `--velocities`.
pub(super) fn load_at(
    preset: &str,
    overrides: &[Override],
    v: Option<f64>,
) -> Result<Scenario, CliError> {
    let mut sets = overrides.to_vec();
    let Some(v) = v else {
        return Ok(config::load(preset, &sets)?);
    };
    let set = Override::number(VELOCITY_KEY, v);
    sets.push(set.clone());
    config::load(preset, &sets).map_err(|mut e| {
        if e.origin == format!("--set {set}") {
            e.origin = format!("--velocities: {v} m/s");
        }
        e.into()
    })
}

/// Removes `sweep.csv` and the plot (when no point is complete: a table left from an earlier sweep of
/// another case must not pass for this one's).
fn remove_tables(dir: &Path) {
    for name in ["sweep.csv", "sweep.svg", "sweep.png"] {
        let _ = std::fs::remove_file(dir.join(name));
    }
}

/// Rewrites `sweep.json`, `sweep.csv` and the plot from the complete points (atomically, so an
/// interrupted sweep always leaves a consistent table).
fn write_outputs(
    dir: &Path,
    info: &SweepInfo,
    results: &[Option<SummaryRecord>],
) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    info.write(dir)?;
    let csv = dir.join("sweep.csv");
    if info.is_velocity_line() {
        let rows: Vec<SweepRow> = results
            .iter()
            .flatten()
            .map(SweepRow::from_summary)
            .collect();
        write_sweep_csv(&csv, &rows).context("cannot write sweep.csv")?;
        plot::write_sweep_plot(dir, &info.title(), &rows).context("cannot write the sweep plot")?;
        return Ok(());
    }
    // One column per varied key other than the velocity (which has its own column).
    let keyed: Vec<usize> = (0..info.vary.len())
        .filter(|&k| info.vary[k].key != VELOCITY_KEY)
        .collect();
    let names: Vec<String> = keyed.iter().map(|&k| info.vary[k].key.clone()).collect();
    let mut rows = Vec::new();
    let mut cells = Vec::new();
    for (point, result) in info.points.iter().zip(results) {
        let Some(s) = result else { continue };
        let row = SweepRow::from_summary(s);
        rows.push((
            keyed.iter().map(|&k| point.values[k].clone()).collect(),
            row,
        ));
        let index: Vec<usize> = info
            .vary
            .iter()
            .zip(&point.values)
            .map(|(v, x)| v.values.iter().position(|y| y == x).unwrap_or(0))
            .collect();
        cells.push((index, row));
    }
    write_keyed_sweep_csv(&csv, &names, &rows).context("cannot write sweep.csv")?;
    let axes: Vec<plot::Axis> = info
        .vary
        .iter()
        .map(|v| plot::Axis {
            label: if v.key == VELOCITY_KEY {
                "impact velocity (m/s)".into()
            } else {
                v.key.clone()
            },
            values: v.values.clone(),
            numbers: v.numbers(),
        })
        .collect();
    plot::write_vary_plot(dir, &info.title(), &axes, &cells)
        .context("cannot write the sweep plot")?;
    Ok(())
}
