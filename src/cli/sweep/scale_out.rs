//! Scaling a sweep out to a cluster: `sweep --emit-jobs DIR` writes one preset per point, a Slurm
//! job-array script and a GNU parallel script; each job runs `sweep --run-point LABEL` in DIR; `sweep
//! --collect DIR` merges the results into the same `sweep.csv` and plot as a local sweep.
//!
//! Layout of DIR (the same as `sweep --out DIR`, so a local sweep can resume an emitted one):
//! `sweep.json`, `jobs.json`, `points/LABEL.toml`, `sweep.slurm`, `run-parallel.sh`, `logs/`, and
//! after the jobs ran, `LABEL/` with each point's results.

mod cost;
mod scripts;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::points::{run_points, status, Point, PoolOptions, Status};
use super::{write_outputs, SweepInfo};
use crate::cli::CliError;
use crate::config::text::plural;
use crate::config::{self, Override};
use crate::export::manifest::preset_toml;
use crate::export::tables::SummaryRecord;
use crate::export::{write_atomic, Program};
pub use cost::Cost;

/// Folder of the per-point presets inside DIR.
pub const POINTS_DIR: &str = "points";
/// File name of the job description inside DIR.
pub const JOBS_FILE: &str = "jobs.json";
/// Threads (Slurm CPUs per task) of a point when `--threads` is not given: one, so a task starts on
/// any node; the points of a sweep already run side by side as array tasks.
pub const DEFAULT_THREADS: usize = 1;

/// What `--emit-jobs` takes from the other `sweep` flags.
#[derive(Debug, Clone, Copy)]
pub struct EmitOptions {
    /// `--threads`: threads per point.
    pub threads: Option<usize>,
    /// `--jobs`: the default of `run-parallel.sh`.
    pub jobs: usize,
    /// Write each point's `final.vtu` (`--no-vtu` clears it).
    pub vtu: bool,
    /// Write each point's `frames.bin` (`--no-frames` clears it).
    pub frames: bool,
    /// `--checkpoint-every-us`: each point's checkpoint interval.
    pub checkpoint_every_us: Option<f64>,
}

/// Serde default of a flag that was always on before it became optional.
fn yes() -> bool {
    true
}

/// `jobs.json`: how each point is run, so a job needs nothing but DIR.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobsFile {
    /// Program that wrote the jobs.
    pub program: Program,
    /// Write each point's `final.vtu`.
    pub vtu: bool,
    /// Write each point's `frames.bin` (absent in job files written before it existed: yes).
    #[serde(default = "yes")]
    pub frames: bool,
    /// Checkpoint each point every this many µs of simulated time, so that a task killed by its time
    /// limit resumes when run again (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_every_us: Option<f64>,
    /// The points, in array-index order.
    pub points: Vec<JobPoint>,
}

/// One point of `jobs.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobPoint {
    /// Folder name, e.g. `v060`.
    pub label: String,
    /// The base preset as given to `sweep --preset`: the point's results record it as their case.
    pub preset: String,
    /// Every `--set` of the point (the sweep's and the point's own), as a direct sweep records them.
    pub overrides: Vec<Override>,
    /// Size of the run, for the time and memory requests.
    pub cost: Cost,
}

impl JobsFile {
    fn read(dir: &Path) -> Result<JobsFile, String> {
        let path = dir.join(JOBS_FILE);
        let text = crate::input_file::read_text(&path, crate::input_file::DOCUMENT_CAP)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        serde_json::from_str(&text)
            .map_err(|e| format!("{} is not a pdimpact job description: {e}", path.display()))
    }
}

/// Writes the job files for `points` into `dir`.
pub fn emit(
    dir: &Path,
    info: &SweepInfo,
    points: &[Point],
    opts: EmitOptions,
) -> Result<(), CliError> {
    // Everything is checked before the folder is made, so a refusal leaves nothing behind.
    let planned =
        std::path::absolute(dir).with_context(|| format!("cannot resolve {}", dir.display()))?;
    check_job_path(dir, &planned)?;
    let threads = opts.threads.unwrap_or(DEFAULT_THREADS).max(1);
    let job_points = plan_jobs(points)?;
    let existed = dir.exists();
    let _lock = crate::cli::lock_folder("--emit-jobs", dir)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let abs =
        std::fs::canonicalize(dir).with_context(|| format!("cannot resolve {}", dir.display()))?;
    // A symlink on the way may lead somewhere the scripts cannot name.
    if let Err(e) = check_job_path(dir, &abs) {
        if !existed {
            let _ = std::fs::remove_dir(dir);
        }
        return Err(e);
    }
    let abs_text = abs.display().to_string();
    let points_dir = dir.join(POINTS_DIR);
    std::fs::create_dir_all(&points_dir)
        .with_context(|| format!("cannot create {}", points_dir.display()))?;
    std::fs::create_dir_all(dir.join("logs"))
        .with_context(|| format!("cannot create {}/logs", dir.display()))?;
    let program = Program::current();
    for (p, j) in points.iter().zip(&job_points) {
        let header = format!(
            "# Sweep point {} of preset {}{}; written by {}.\n# Run: pdimpact sweep --run-point {} (in {abs_text})\n\n",
            p.label,
            j.preset,
            if j.overrides.is_empty() {
                String::new()
            } else {
                format!(" with --set {}", j.overrides.iter().map(Override::to_string).collect::<Vec<_>>().join(" --set "))
            },
            program.describe(),
            p.label,
        );
        let body = preset_toml(&p.scenario.spec).context("cannot write a preset as TOML")?;
        let path = point_file(dir, &p.label);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create {}", parent.display()))?;
        }
        write_atomic(&path, format!("{header}{body}").as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    let jobs_file = JobsFile {
        program: program.clone(),
        vtu: opts.vtu,
        frames: opts.frames,
        checkpoint_every_us: opts.checkpoint_every_us,
        points: job_points,
    };
    let json = serde_json::to_vec_pretty(&jobs_file).map_err(anyhow::Error::from)?;
    write_atomic(&dir.join(JOBS_FILE), &json)
        .with_context(|| format!("cannot write {}", dir.join(JOBS_FILE).display()))?;

    let binary = std::env::current_exe()
        .and_then(std::fs::canonicalize)
        .map_or_else(|_| "pdimpact".to_string(), |p| p.display().to_string());
    let labels: Vec<&str> = points.iter().map(|p| p.label.as_str()).collect();
    let (time, mem, note) = requests(&jobs_file.points, threads);
    let name = job_name(&abs);
    let jobs = scripts::Jobs {
        name: &name,
        dir: &abs_text,
        binary: &binary,
        labels: &labels,
        threads,
        threads_given: opts.threads.is_some(),
        jobs: opts.jobs.max(1),
        time,
        mem,
        estimate_note: note,
    };
    write_script(&dir.join("sweep.slurm"), &scripts::slurm_script(&jobs))?;
    write_script(
        &dir.join("run-parallel.sh"),
        &scripts::parallel_script(&jobs),
    )?;
    info.write(dir)?;
    println!(
        "wrote {} into {}/ ({}, time {} and memory {} per task)\n  Slurm:        sbatch {d}/sweep.slurm\n  GNU parallel: {d}/run-parallel.sh [JOBS]\n  binary:       {} ($PDIMPACT overrides it)\n  then:         pdimpact sweep --collect {d}",
        plural(points.len(), "point preset", "point presets"),
        points_dir.display(),
        plural(threads, "thread", "threads"),
        jobs.time,
        jobs.mem,
        scripts::sh_quote(&binary),
        d = scripts::sh_quote(&abs_text),
    );
    Ok(())
}

/// Refuses a job folder whose absolute path `abs` the scripts cannot name: Slurm reads `#SBATCH
/// --chdir=` and `--output=` without a shell, so whitespace, `%` (its file-name patterns), quotes and
/// the other characters a shell treats specially would break them or change their meaning.
fn check_job_path(dir: &Path, abs: &Path) -> Result<(), CliError> {
    let text = abs.display().to_string();
    let bad =
        |c: char| c.is_whitespace() || c.is_control() || "%'\"$`\\!;&|<>()*?[]{}#^".contains(c);
    match text.chars().find(|&c| bad(c)) {
        None => Ok(()),
        Some(c) => Err(CliError::Input(format!(
            "--emit-jobs {}: the folder's absolute path {text:?} holds {c:?}, which Slurm's #SBATCH \
             --chdir/--output lines cannot take (they are read without a shell): choose a folder whose \
             path has only letters, digits and . _ - + = : @ , / ~",
            dir.display()
        ))),
    }
}

/// The Slurm job name of the array: `pdimpact-` and the job folder's name (its safe characters, at
/// most 48), so that `squeue` tells two sweeps apart.
fn job_name(abs: &Path) -> String {
    let name: String = abs
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || "-_.+".contains(*c))
        .take(48)
        .collect();
    if name.is_empty() {
        "pdimpact-sweep".into()
    } else {
        format!("pdimpact-{name}")
    }
}

/// The base preset, overrides and cost of every point; points that share a lattice (all but the
/// projectile, run and output sections equal) share one body build.
fn plan_jobs(points: &[Point]) -> Result<Vec<JobPoint>, CliError> {
    let mut built: HashMap<String, (usize, usize)> = HashMap::new();
    points
        .iter()
        .map(|p| {
            let spec = &p.scenario.spec;
            let key = serde_json::to_string(&(&spec.geometry, &spec.material, &spec.model))
                .map_err(anyhow::Error::from)?;
            let steps = p.total_steps();
            let (nodes, directed_bonds) = match built.get(&key) {
                Some(&c) => c,
                None => {
                    let c = Cost::of(&p.scenario, steps)
                        .map_err(|e| CliError::Input(format!("sweep point {}: {e}", p.label)))?;
                    built.insert(key, (c.nodes, c.directed_bonds));
                    (c.nodes, c.directed_bonds)
                }
            };
            Ok(JobPoint {
                label: p.label.clone(),
                preset: p.scenario.name.clone(),
                overrides: p.scenario.source.overrides.clone(),
                cost: Cost {
                    nodes,
                    directed_bonds,
                    steps,
                },
            })
        })
        .collect()
}

/// Slurm `--time`, `--mem` and the comment lines that say how they were estimated: the largest point
/// decides, since one array has one request.
fn requests(points: &[JobPoint], threads: usize) -> (String, String, Vec<String>) {
    let seconds = points
        .iter()
        .map(|p| p.cost.seconds(threads))
        .fold(0.0, f64::max);
    let bytes = points.iter().map(|p| p.cost.bytes()).fold(0.0, f64::max);
    let biggest = points
        .iter()
        .max_by(|a, b| a.cost.seconds(threads).total_cmp(&b.cost.seconds(threads)));
    let mut note = vec![
        "Time and memory requests, estimated by pdimpact's cost model for the largest point:"
            .into(),
    ];
    if let Some(b) = biggest {
        note.push(format!(
            "  {}: {} directed bonds × {} steps ÷ ({:.0e} bond updates/s per thread × {}) = {:.1} s,",
            b.label, b.cost.directed_bonds, b.cost.steps, cost::RATE_PER_THREAD, threads, seconds
        ));
        note.push(format!(
            "  × {} margin, at least {} min; memory {:.0} MiB ({} nodes, {} bonds, {} steps) × {} margin,",
            cost::TIME_MARGIN,
            cost::MIN_TIME_S / 60.0,
            bytes / (1024.0 * 1024.0),
            b.cost.nodes,
            b.cost.directed_bonds / 2,
            b.cost.steps,
            cost::MEM_MARGIN
        ));
        note.push(format!(
            "  at least {} MiB. The rates are measured (see src/cli/sweep/scale_out/cost.rs).",
            cost::MIN_MEM_BYTES / (1024.0 * 1024.0)
        ));
    }
    (cost::slurm_time(seconds), cost::slurm_mem(bytes), note)
}

fn point_file(dir: &Path, label: &str) -> PathBuf {
    dir.join(POINTS_DIR).join(format!("{label}.toml"))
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

/// The point `path` (`DIR/LABEL`, or `LABEL` inside DIR) of an emitted sweep, as a direct sweep would
/// plan it: the stored preset, named by the base preset and its overrides.
fn job_point(path: &Path) -> Result<(Point, [bool; 2], Option<f64>), CliError> {
    let bad = |why: String| CliError::Input(format!("--run-point {}: {why}", path.display()));
    let label = path
        .file_name()
        .and_then(|l| l.to_str())
        .ok_or_else(|| bad("give DIR/LABEL, e.g. v060".into()))?
        .to_string();
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let jobs = JobsFile::read(&dir).map_err(|e| {
        bad(format!(
            "{e} (write it with `pdimpact sweep --emit-jobs {}`)",
            dir.display()
        ))
    })?;
    let Some(j) = jobs.points.iter().find(|p| p.label == label) else {
        let known: Vec<&str> = jobs.points.iter().map(|p| p.label.as_str()).collect();
        return Err(bad(format!(
            "no point {label:?} in {}; its points: {}",
            dir.join(JOBS_FILE).display(),
            known.join(", ")
        )));
    };
    let file = point_file(&dir, &label);
    let text = crate::input_file::read_text(&file, crate::input_file::DOCUMENT_CAP)
        .map_err(|e| bad(format!("cannot read {}: {e}", file.display())))?;
    let label_text = format!("{POINTS_DIR}/{label}.toml");
    // The point's preset file is the one source of truth: what it says is what runs. When it is as
    // emitted, applying the point's overrides again changes nothing, and records them in its
    // manifest as a direct sweep does; when it was edited since, they would undo the edit, so the
    // file runs as it is and its manifest names the file as the case's source.
    let as_is = config::parse(&label_text, &j.preset, &text, &[])?;
    let scenario = match config::parse(&label_text, &j.preset, &text, &j.overrides) {
        Ok(s) if s.spec == as_is.spec => s,
        Ok(s) => {
            eprintln!(
                "note: {} was edited after --emit-jobs ({} differ from its --set in {}): running it as it is",
                file.display(),
                super::points::differing_fields(&as_is.spec, &s.spec).join(", "),
                JOBS_FILE
            );
            as_is
        }
        Err(_) => as_is,
    };
    Ok((
        Point {
            dir: dir.join(&label),
            label,
            scenario,
        },
        [jobs.vtu, jobs.frames],
        jobs.checkpoint_every_us,
    ))
}

/// `sweep --run-point DIR/LABEL`: one emitted point, skipped when its results are complete. Why a
/// point failed is kept in `DIR/logs/LABEL.failed` (removed when it runs again), for `--collect`.
pub fn run_point(path: &Path, threads: Option<usize>, quiet: bool) -> Result<(), CliError> {
    let record = failure_record(path);
    if let Some(r) = &record {
        let _ = std::fs::remove_file(r);
    }
    let result = run_one_point(path, threads, quiet);
    if let (Some(r), Err(e @ (CliError::Input(_) | CliError::Runtime(_)))) = (&record, &result) {
        let text = match e {
            CliError::Runtime(e) => format!("{e:#}"),
            other => other.to_string(),
        };
        if r.parent().is_some_and(Path::is_dir) {
            let _ = write_atomic(r, format!("{text}\n").as_bytes());
        }
    }
    result
}

/// `DIR/logs/LABEL.failed` of the point `DIR/LABEL`.
fn failure_record(path: &Path) -> Option<PathBuf> {
    let label = path.file_name()?.to_str()?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    Some(dir.join("logs").join(format!("{label}.failed")))
}

/// Why the point `label` of `dir` failed last, from its `logs/LABEL.failed` (first line).
fn recorded_failure(dir: &Path, label: &str) -> Option<String> {
    let path = failure_record(&dir.join(label))?;
    let text = crate::input_file::read_text(&path, 1 << 20).ok()?;
    let line = text.lines().find(|l| !l.trim().is_empty())?;
    Some(format!("failed: {}", config::clip_to(line.trim(), 300)))
}

fn run_one_point(path: &Path, threads: Option<usize>, quiet: bool) -> Result<(), CliError> {
    let (point, [vtu, frames], checkpoint_every_us) = job_point(path)?;
    let opts = PoolOptions {
        jobs: 1,
        threads,
        vtu,
        frames,
        quiet,
        checkpoint_every_us,
    };
    let report = run_points(std::slice::from_ref(&point), &opts, &mut |_| Ok(()))?;
    if report.interrupted {
        return Err(CliError::Interrupted);
    }
    if let Some((label, why)) = report.failed.first() {
        return Err(CliError::Runtime(anyhow::anyhow!("{label} failed: {why}")));
    }
    Ok(())
}

/// `sweep --collect DIR`: the complete points of DIR into `sweep.csv` and the plot; an error (after
/// writing them) when points are missing, with the command that reruns just those.
pub fn collect(dir: &Path) -> Result<(), CliError> {
    let _lock = crate::cli::lock_folder("--collect", dir)?;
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
        let stored = point_file(dir, &p.label);
        // Check against the emitted preset when there is one, else take a complete run as it is.
        let verdict = match config::load(&stored.display().to_string(), &[]) {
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
                let why = why
                    .or_else(|| recorded_failure(dir, &p.label))
                    .unwrap_or_else(|| "not run".into());
                missing.push((p.label.clone(), why));
                results.push(None);
            }
        }
    }
    let found = results.iter().flatten().count();
    let total = info.points.len();
    if found > 0 {
        write_outputs(dir, &info, &results)?;
        println!(
            "collected {found} of {} into {}/sweep.csv and sweep.png",
            plural(total, "point", "points"),
            dir.display()
        );
    } else {
        super::remove_tables(dir);
    }
    if missing.is_empty() {
        return Ok(());
    }
    let list: Vec<String> = missing.iter().map(|(l, w)| format!("{l} ({w})")).collect();
    let labels: Vec<&str> = missing.iter().map(|(l, _)| l.as_str()).collect();
    let message = format!(
        "--collect {}: {} of {} {} no finished results: {}\n{}",
        dir.display(),
        missing.len(),
        plural(total, "point", "points"),
        if missing.len() == 1 { "has" } else { "have" },
        list.join(", "),
        rerun_hint(dir, &labels)
    );
    if found == 0 {
        Err(CliError::Input(message))
    } else {
        Err(CliError::Runtime(anyhow::anyhow!(message)))
    }
}

/// Array indices as Slurm takes them, runs of consecutive ones as ranges: `0-5,7,9-10`.
fn index_ranges(indices: &[usize]) -> String {
    let mut sorted = indices.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < sorted.len() {
        let mut j = i;
        while j + 1 < sorted.len() && sorted[j + 1] == sorted[j] + 1 {
            j += 1;
        }
        parts.push(if j == i {
            sorted[i].to_string()
        } else {
            format!("{}-{}", sorted[i], sorted[j])
        });
        i = j + 1;
    }
    parts.join(",")
}

/// The commands that run only the `missing` points of `dir` again.
fn rerun_hint(dir: &Path, missing: &[&str]) -> String {
    let d = scripts::sh_quote(&dir.display().to_string());
    let slash = |name: &str| scripts::sh_quote(&dir.join(name).display().to_string());
    match JobsFile::read(dir) {
        Ok(jobs) => {
            let indices: Vec<usize> = missing
                .iter()
                .filter_map(|l| jobs.points.iter().position(|p| p.label == *l))
                .collect();
            let names: Vec<String> = missing.iter().map(|l| scripts::sh_quote(l)).collect();
            format!(
                "rerun them with:  sbatch --array={} {}\n              or:  {} 1 {}\n(logs in {}), then collect again",
                index_ranges(&indices),
                slash("sweep.slurm"),
                slash("run-parallel.sh"),
                names.join(" "),
                slash("logs")
            )
        }
        Err(_) => format!(
            "rerun them with the same `pdimpact sweep ... --out {d}` (it skips the finished points)"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_collapse_into_ranges() {
        assert_eq!(index_ranges(&[0, 1, 2, 3, 4, 5, 7]), "0-5,7");
        assert_eq!(index_ranges(&[9, 3, 4, 3]), "3-4,9");
        assert_eq!(index_ranges(&[2]), "2");
        assert_eq!(index_ranges(&[]), "");
    }

    #[test]
    fn job_paths_with_shell_characters_are_refused_and_names_kept_safe() {
        for ok in ["/data/run-1/fig_9", "/scratch/u@x/a+b,c=d:e~f"] {
            assert!(check_job_path(Path::new(ok), Path::new(ok)).is_ok(), "{ok}");
        }
        for bad in ["/a b", "/50%", "/it's", "/$HOME", "/a\"b", "/`x`", "/a;b"] {
            assert!(
                check_job_path(Path::new(bad), Path::new(bad)).is_err(),
                "{bad}"
            );
        }
        assert_eq!(job_name(Path::new("/data/fig9")), "pdimpact-fig9");
        assert_eq!(job_name(Path::new("/")), "pdimpact-sweep");
    }
}
