//! Scaling a sweep out to a cluster: `sweep --emit-jobs DIR` writes one preset per point, a Slurm
//! job-array script and a GNU parallel script; `sweep --collect DIR` merges the results into the same
//! `sweep.csv` and plot as a local sweep.
//!
//! Layout of DIR (the same as `sweep --out DIR`, so a local sweep can resume an emitted one):
//! `sweep.json`, `points/vXXX.toml`, `sweep.slurm`, `run-parallel.sh`, `logs/`, and after the jobs ran,
//! `vXXX/` with each point's results.

use std::path::Path;

use anyhow::Context;

use super::points::{status, Point, Status};
use super::{write_outputs, SweepInfo};
use crate::cli::CliError;
use crate::export::manifest::preset_toml;
use crate::export::tables::SummaryRecord;
use crate::export::{write_atomic, Program};

/// Folder of the per-point presets inside DIR.
pub const POINTS_DIR: &str = "points";

/// Slurm CPUs per task when `--threads` is not given.
const DEFAULT_SLURM_THREADS: usize = 4;

/// Writes the job files for `points` into `dir`; `threads` is each task's thread count (default: 4 per
/// Slurm task, cores / jobs with GNU parallel).
pub fn emit(
    dir: &Path,
    info: &SweepInfo,
    points: &[Point],
    threads: Option<usize>,
) -> Result<(), CliError> {
    let points_dir = dir.join(POINTS_DIR);
    std::fs::create_dir_all(&points_dir)
        .with_context(|| format!("cannot create {}", points_dir.display()))?;
    std::fs::create_dir_all(dir.join("logs"))
        .with_context(|| format!("cannot create {}/logs", dir.display()))?;
    let program = Program::current().describe();
    for p in points {
        let header = format!(
            "# Sweep point {} of preset {} ({} m/s){}; written by {program}.\n# Run: pdimpact run --preset {POINTS_DIR}/{}.toml --out {}\n\n",
            p.label,
            info.preset,
            p.scenario.spec.projectile.velocity_m_s,
            if info.overrides.is_empty() {
                String::new()
            } else {
                format!(" with --set {}", info.overrides.join(" --set "))
            },
            p.label,
            p.label
        );
        let body = preset_toml(&p.scenario.spec).context("cannot write a preset as TOML")?;
        let path = points_dir.join(format!("{}.toml", p.label));
        write_atomic(&path, format!("{header}{body}").as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    let labels: Vec<&str> = points.iter().map(|p| p.label.as_str()).collect();
    write_script(
        &dir.join("sweep.slurm"),
        &slurm_script(&labels, threads.unwrap_or(DEFAULT_SLURM_THREADS)),
    )?;
    write_script(
        &dir.join("run-parallel.sh"),
        &parallel_script(&labels, threads),
    )?;
    info.write(dir)?;
    println!(
        "wrote {n} point presets into {pd}/, {d}/sweep.slurm and {d}/run-parallel.sh\n  Slurm:        cd {d} && sbatch sweep.slurm\n  GNU parallel: {d}/run-parallel.sh [JOBS]\n  then:         pdimpact sweep --collect {d}",
        n = points.len(),
        pd = points_dir.display(),
        d = dir.display()
    );
    Ok(())
}

fn write_script(path: &Path, text: &str) -> Result<(), CliError> {
    write_atomic(path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
            .with_context(|| format!("cannot make {} executable", path.display()))?;
    }
    Ok(())
}

/// A Slurm job array with one task per point, run from DIR (`cd DIR && sbatch sweep.slurm`).
pub fn slurm_script(labels: &[&str], threads: usize) -> String {
    format!(
        r#"#!/bin/bash
# pdimpact sweep as a Slurm job array: one task per velocity. Submit from this folder
# (`sbatch sweep.slurm`), then merge the results with `pdimpact sweep --collect .`
# Set PDIMPACT to the binary's path if it is not on PATH.
#SBATCH --job-name=pdimpact-sweep
#SBATCH --array=0-{last}
#SBATCH --cpus-per-task={threads}
#SBATCH --output=logs/%x-%A_%a.out
set -euo pipefail
cd "${{SLURM_SUBMIT_DIR:-.}}"
POINTS=({points})
P=${{POINTS[$SLURM_ARRAY_TASK_ID]}}
"${{PDIMPACT:-pdimpact}}" run --preset "points/$P.toml" --out "$P" --quiet --threads "${{SLURM_CPUS_PER_TASK:-{threads}}}"
"#,
        last = labels.len().saturating_sub(1),
        points = labels.join(" "),
    )
}

/// A GNU parallel command line over the points: `./run-parallel.sh [JOBS]` (default 1), each point
/// with `threads` threads (default: cores / JOBS).
pub fn parallel_script(labels: &[&str], threads: Option<usize>) -> String {
    let threads = match threads {
        Some(t) => t.to_string(),
        None => "$(( $(nproc) / JOBS ))".to_string(),
    };
    format!(
        r#"#!/bin/sh
# pdimpact sweep with GNU parallel, JOBS points at a time: ./run-parallel.sh [JOBS]
# then merge the results with: pdimpact sweep --collect .
# Set PDIMPACT to the binary's path if it is not on PATH, THREADS to the threads per point.
set -eu
cd "$(dirname "$0")"
JOBS=${{1:-1}}
THREADS=${{THREADS:-{threads}}}
[ "$THREADS" -ge 1 ] || THREADS=1
parallel --jobs "$JOBS" --joblog logs/parallel.log \
  "${{PDIMPACT:-pdimpact}}" run --preset points/{{}}.toml --out {{}} --quiet --threads "$THREADS" \
  ::: {points}
"#,
        points = labels.join(" "),
    )
}

/// `sweep --collect DIR`: the complete points of DIR into `sweep.csv` and the plot.
pub fn collect(dir: &Path) -> Result<(), CliError> {
    let info = SweepInfo::read(dir).map_err(|e| {
        CliError::Input(format!(
            "--collect {}: {e} (write it with `pdimpact sweep --emit-jobs {}` or `sweep --out {}`)",
            dir.display(),
            dir.display(),
            dir.display()
        ))
    })?;
    let mut results = Vec::new();
    let mut missing = Vec::new();
    for p in &info.points {
        let point_dir = dir.join(&p.label);
        let stored = dir.join(POINTS_DIR).join(format!("{}.toml", p.label));
        // Check against the emitted preset when there is one, else take a complete run as it is.
        let verdict = match crate::config::load(&stored.display().to_string(), &[]) {
            Ok(scenario) if stored.is_file() => status(&Point {
                label: p.label.clone(),
                scenario,
                dir: point_dir.clone(),
            }),
            _ => match SummaryRecord::read(&point_dir) {
                Ok(s) if s.is_complete() => Status::Done(Box::new(s)),
                Ok(_) => Status::Todo(Some("interrupted or failed".into())),
                Err(_) => Status::Todo(None),
            },
        };
        match verdict {
            Status::Done(s) => results.push(Some(*s)),
            Status::Todo(why) => {
                missing.push(match why {
                    Some(w) => format!("{} ({w})", p.label),
                    None => p.label.clone(),
                });
                results.push(None);
            }
        }
    }
    let found = results.iter().flatten().count();
    if found == 0 {
        return Err(CliError::Input(format!(
            "--collect {}: none of the {} points has finished results in {}/vXXX/",
            dir.display(),
            info.points.len(),
            dir.display()
        )));
    }
    write_outputs(dir, &info, &results)?;
    println!(
        "collected {found} of {} points into {}/sweep.csv and sweep.png",
        info.points.len(),
        dir.display()
    );
    if !missing.is_empty() {
        eprintln!(
            "warning: {} points have no finished results: {}",
            missing.len(),
            missing.join(", ")
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slurm_array_covers_every_point() {
        let s = slurm_script(&["v030", "v040", "v050"], 4);
        assert!(s.contains("#SBATCH --array=0-2\n"));
        assert!(s.contains("POINTS=(v030 v040 v050)"));
        assert!(s.contains(r#"run --preset "points/$P.toml" --out "$P""#));
        let p = parallel_script(&["v030", "v040"], Some(2));
        assert!(p.contains("::: v030 v040"));
        assert!(p.contains("THREADS=${THREADS:-2}"));
        assert!(parallel_script(&["v030"], None).contains("$(( $(nproc) / JOBS ))"));
        assert!(p.contains("--preset points/{}.toml --out {}"));
    }
}
