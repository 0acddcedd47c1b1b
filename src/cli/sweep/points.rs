//! Running many cases ("points") into their own folders, `--jobs` at a time, skipping the ones already
//! complete: the engine of `sweep` and `compare`.
//!
//! A point is complete when its folder holds a `summary.json` of a run that reached its end and a
//! `manifest.json` whose preset equals the point's resolved preset (all but the description) and
//! whose node order is this version's (so `damage.csv` rows mean the same nodes). Results are read back from
//! `summary.json` for fresh and skipped points alike, and each point's physics does not depend on the
//! thread count, so tables do not depend on `--jobs`, `--threads` or on how often a sweep was resumed.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::super::run::{execute, interrupt_flag, Outputs};
use super::super::CliError;
use crate::config::{PresetFile, Scenario};
use crate::export::read_manifest;
use crate::export::tables::{SummaryRecord, SUMMARY};

/// One case to run into its own folder.
#[derive(Debug, Clone)]
pub struct Point {
    /// Short name for messages, e.g. `v060` or `v060/lam45-100`.
    pub label: String,
    /// The resolved case.
    pub scenario: Scenario,
    /// Its result folder.
    pub dir: PathBuf,
}

impl Point {
    /// Steps the point's run takes (without an early stop); 0 when its Δt is found at the start
    /// (`run.dt_s = "auto"`).
    pub(super) fn total_steps(&self) -> u64 {
        let run = &self.scenario.spec.run;
        run.dt_s
            .seconds()
            .map_or(0, |dt| crate::sim::total_steps(run.end_time_s, dt))
    }
}

/// Whether a point has to run.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// Complete: the run's summary.
    Done(Box<SummaryRecord>),
    /// Has to run; with the reason when the folder holds something that cannot be reused.
    Todo(Option<String>),
}

/// Looks at a point's folder.
pub fn status(point: &Point) -> Status {
    if !point.dir.join(SUMMARY).exists() {
        let leftover = point
            .dir
            .exists()
            .then(|| "the folder holds no summary.json".to_string());
        return Status::Todo(leftover);
    }
    let summary = match SummaryRecord::read(&point.dir) {
        Ok(s) => s,
        Err(e) => return Status::Todo(Some(format!("summary.json is unreadable ({e})"))),
    };
    if summary.interrupted {
        return Status::Todo(Some("the previous run was interrupted".into()));
    }
    if let Some(f) = &summary.failure {
        return Status::Todo(Some(format!("the previous run failed ({f})")));
    }
    let stored = match read_manifest(&point.dir) {
        Ok(m) => m,
        Err(e) => return Status::Todo(Some(e.to_string())),
    };
    if !stored.same_node_order() {
        return Status::Todo(Some(format!(
            "its damage.csv lists nodes in another order ({}, this version: {})",
            stored.node_order.as_deref().unwrap_or("x,y,z of v0.1"),
            crate::export::manifest::NODE_ORDER
        )));
    }
    match stored.scenario(&point.dir.join("manifest.json").display().to_string(), &[]) {
        Ok(s) if same_case(&s.spec, &point.scenario.spec) => Status::Done(Box::new(summary)),
        Ok(s) => Status::Todo(Some(format!(
            "it holds results of a different case ({} differ)",
            differing_fields(&s.spec, &point.scenario.spec).join(", ")
        ))),
        Err(e) => Status::Todo(Some(format!("its manifest does not load ({e})"))),
    }
}

/// Whether two resolved presets describe the same case: every field equal but the free-text
/// `description` (so `lam45-60` at 100 m/s reuses a run of `lam45-100`).
pub fn same_case(a: &PresetFile, b: &PresetFile) -> bool {
    let plain = |p: &PresetFile| PresetFile {
        description: String::new(),
        ..p.clone()
    };
    plain(a) == plain(b)
}

/// Dotted names of the preset fields that differ between `a` and `b` (at most five).
pub fn differing_fields(a: &PresetFile, b: &PresetFile) -> Vec<String> {
    fn flatten(prefix: &str, v: &toml::Value, out: &mut Vec<(String, String)>) {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    flatten(&key, v, out);
                }
            }
            other => out.push((prefix.to_string(), other.to_string())),
        }
    }
    let flat = |p: &PresetFile| {
        let mut out = Vec::new();
        if let Ok(v) = toml::Value::try_from(p) {
            flatten("", &v, &mut out);
        }
        out
    };
    let (fa, fb) = (flat(a), flat(b));
    let mut keys: Vec<String> = fa.iter().chain(&fb).map(|(k, _)| k.clone()).collect();
    keys.sort();
    keys.dedup();
    let value =
        |f: &[(String, String)], k: &str| f.iter().find(|(x, _)| x == k).map(|(_, v)| v.clone());
    let mut diff: Vec<String> = keys
        .into_iter()
        .filter(|k| k != "description" && value(&fa, k) != value(&fb, k))
        .collect();
    if diff.is_empty() {
        diff.push("a value".into());
    }
    diff.truncate(5);
    diff
}

/// The flags of every command that runs many cases (sweep, compare, ballistic-limit, paper), written
/// once so that they read and check the same everywhere.
#[derive(Debug, Clone, clap::Args)]
pub struct PoolArgs {
    /// Runs at the same time. Results do not depend on it.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=256))]
    pub jobs: u64,
    /// Threads per run (default: cores / jobs). Results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Do not write each run's frames.bin (the maps of every sample step, for `pdimpact view`).
    #[arg(long)]
    pub no_frames: bool,
    /// No progress bars.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Write each run's whole state every T µs of simulated time beside its folder; a rerun resumes
    /// an unfinished run from it (docs/REPRODUCING.md).
    #[arg(long, value_name = "T")]
    pub checkpoint_every_us: Option<f64>,
}

impl PoolArgs {
    /// Threads per run, as given.
    pub fn threads(&self) -> Option<usize> {
        self.threads.map(|t| t as usize)
    }

    /// The pool's options; `vtu`: write each run's `final.vtu`.
    pub fn options(&self, vtu: bool) -> PoolOptions {
        PoolOptions {
            jobs: self.jobs as usize,
            threads: self.threads(),
            vtu,
            frames: !self.no_frames,
            quiet: self.quiet,
            checkpoint_every_us: self.checkpoint_every_us,
        }
    }
}

/// How to run the points.
#[derive(Debug, Clone, Copy)]
pub struct PoolOptions {
    /// Points run at the same time (≥ 1).
    pub jobs: usize,
    /// Threads of each point's simulation; `None` gives each job an equal share of the cores.
    pub threads: Option<usize>,
    /// Write each point's `final.vtu`.
    pub vtu: bool,
    /// Write each point's `frames.bin`.
    pub frames: bool,
    /// No progress bars.
    pub quiet: bool,
    /// Checkpoint each run every this many µs of simulated time, and resume from its checkpoint.
    pub checkpoint_every_us: Option<f64>,
}

/// What happened to the points.
#[derive(Debug, Clone, Default)]
pub struct PoolReport {
    /// Summary of every complete point, by point index (`None`: not complete).
    pub results: Vec<Option<SummaryRecord>>,
    /// Points skipped because they were complete.
    pub skipped: usize,
    /// Points run to their end now.
    pub ran: usize,
    /// (label, reason) of points whose run failed.
    pub failed: Vec<(String, String)>,
    /// Ctrl-C stopped the run; unfinished points stay incomplete.
    pub interrupted: bool,
}

impl PoolReport {
    /// `Ok` when no point failed, else one error listing every failed point as `label: reason`, after
    /// `"N {what}"` (e.g. `points failed`, `probes failed`).
    pub fn check_failed(&self, what: &str) -> Result<(), CliError> {
        if self.failed.is_empty() {
            return Ok(());
        }
        let list: Vec<String> = self
            .failed
            .iter()
            .map(|(l, w)| format!("{l}: {w}"))
            .collect();
        Err(CliError::Runtime(anyhow::anyhow!(
            "{} {what}: {}",
            list.len(),
            list.join("; ")
        )))
    }
}

/// What a worker reports back for one point.
enum Outcome {
    /// The point ran to its end: its summary and the wall time (s).
    Ran(Box<SummaryRecord>, f64),
    /// Ctrl-C (or an abort of the pool) stopped it after this many steps.
    Interrupted(u64),
    /// The run failed (e.g. an unstable state): the reason.
    Failed(String),
    /// The point's case is invalid: the message; the whole sweep stops with exit status 2.
    BadInput(String),
}

/// Called with the summaries of the complete points (by point index) whenever one more completes.
pub type OnChange<'a> = dyn FnMut(&[Option<SummaryRecord>]) -> Result<(), CliError> + 'a;

/// Runs every incomplete point, `jobs` at a time; calls `on_change(results)` after each point that
/// completes (and once up front when some were complete already) so the caller can rewrite its table.
/// Bad input (a case that cannot start) stops everything and is returned as the error; a point that
/// fails while running is reported in [`PoolReport::failed`] and the others go on.
pub fn run_points(
    points: &[Point],
    opts: &PoolOptions,
    on_change: &mut OnChange,
) -> Result<PoolReport, CliError> {
    if let Some(t) = opts.threads {
        super::super::check_threads(t).map_err(|e| CliError::Input(format!("--threads {e}")))?;
    }
    let multi = if opts.quiet {
        MultiProgress::with_draw_target(ProgressDrawTarget::hidden())
    } else {
        MultiProgress::new()
    };
    let log = |line: String| multi.suspend(|| println!("{line}"));
    let mut report = PoolReport {
        results: vec![None; points.len()],
        ..PoolReport::default()
    };
    let todo = triage(points, &mut report, &log);
    if report.skipped > 0 {
        on_change(&report.results)?;
    }
    if todo.is_empty() {
        return Ok(report);
    }
    let jobs = opts.jobs.max(1).min(todo.len());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = opts.threads.unwrap_or((cores / jobs).max(1));
    let total_steps: u64 = todo.iter().map(|&i| points[i].total_steps()).sum();
    let overall = overall_bar(&multi, total_steps);
    let done_points = AtomicUsize::new(0);
    let point_message = |done: usize| format!("{done}/{} points to run", todo.len());
    overall.set_message(point_message(0));
    let interrupt = interrupt_flag();
    let abort = AtomicBool::new(false);
    let next = AtomicUsize::new(0);
    let stop = || interrupt.load(Ordering::SeqCst) || abort.load(Ordering::SeqCst);
    let (tx, rx) = mpsc::channel::<(usize, Outcome)>();
    let mut first_error = None;
    // Points that sent an outcome; the others never started.
    let mut reported = vec![false; points.len()];
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let (todo, next, stop, overall, multi) = (&todo, &next, &stop, &overall, &multi);
            scope.spawn(move || loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= todo.len() || stop() {
                    break;
                }
                let i = todo[k];
                let outcome = run_one(&points[i], threads, opts, stop, overall, multi);
                if tx.send((i, outcome)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        for (i, outcome) in rx {
            reported[i] = true;
            let p = &points[i];
            match outcome {
                Outcome::Ran(s, wall) => {
                    log(format!(
                        "{}: done in {wall:.2} s: {}",
                        p.label,
                        describe(&s)
                    ));
                    report.results[i] = Some(*s);
                    report.ran += 1;
                    let n = done_points.fetch_add(1, Ordering::SeqCst) + 1;
                    overall.set_message(point_message(n));
                    if let Err(e) = on_change(&report.results) {
                        abort.store(true, Ordering::SeqCst);
                        first_error.get_or_insert(e);
                    }
                }
                Outcome::Interrupted(steps) => {
                    log(format!(
                        "{}: stopped after {steps} of {} steps{}; it runs again when the command is repeated",
                        p.label,
                        p.total_steps(),
                        if abort.load(Ordering::SeqCst) {
                            " because of the error below"
                        } else {
                            ""
                        }
                    ));
                    report.interrupted = true;
                }
                Outcome::Failed(why) => {
                    log(format!("{}: FAILED: {why}", p.label));
                    report.failed.push((p.label.clone(), why));
                }
                Outcome::BadInput(msg) => {
                    abort.store(true, Ordering::SeqCst);
                    first_error.get_or_insert(CliError::Input(msg));
                }
            }
        }
    });
    overall.finish_and_clear();
    let unstarted: Vec<&str> = todo
        .iter()
        .filter(|&&i| !reported[i])
        .map(|&i| points[i].label.as_str())
        .collect();
    if !unstarted.is_empty() && (first_error.is_some() || interrupt.load(Ordering::SeqCst)) {
        log(format!(
            "not started: {} (they run when the command is repeated)",
            unstarted.join(", ")
        ));
    }
    if let Some(e) = first_error {
        return Err(e);
    }
    // A signal that came after the last point completed cut nothing short: the results are whole.
    let unfinished = report.results.iter().any(Option::is_none);
    report.interrupted = unfinished && (report.interrupted || interrupt.load(Ordering::SeqCst));
    Ok(report)
}

/// Sorts the points into complete ones (their summaries go into `report`, counted as skipped) and
/// ones to run (returned, in order), logging why a point with stale results runs again.
fn triage(points: &[Point], report: &mut PoolReport, log: &dyn Fn(String)) -> Vec<usize> {
    let mut todo = Vec::new();
    for (i, p) in points.iter().enumerate() {
        match status(p) {
            Status::Done(s) => {
                log(format!(
                    "{}: complete in {}, skipped",
                    p.label,
                    p.dir.display()
                ));
                report.results[i] = Some(*s);
                report.skipped += 1;
            }
            Status::Todo(reason) => {
                if let Some(r) = reason {
                    log(format!(
                        "{}: re-running: {} ({r})",
                        p.label,
                        p.dir.display()
                    ));
                }
                todo.push(i);
            }
        }
    }
    todo
}

/// The overall progress bar of a pool: `total_steps` steps over every point to run.
fn overall_bar(multi: &MultiProgress, total_steps: u64) -> ProgressBar {
    let overall = multi.add(ProgressBar::new(total_steps));
    overall.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {bar:30} {msg}  ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    overall
}

/// Runs one point with its own progress bar; reads its summary back from disk.
fn run_one(
    point: &Point,
    threads: usize,
    opts: &PoolOptions,
    stop: &(dyn Fn() -> bool + Sync),
    overall: &ProgressBar,
    multi: &MultiProgress,
) -> Outcome {
    let bar = multi.insert_before(overall, ProgressBar::new(point.total_steps()));
    bar.set_style(
        ProgressStyle::with_template("  {prefix:>12} {bar:30} {pos}/{len} steps  {per_sec}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix(point.label.clone());
    let mut counted = 0;
    let outputs = Outputs {
        dir: Some(&point.dir),
        vtu: opts.vtu,
        frames: opts.frames,
        vtu_format: crate::export::VtuFormat::Binary,
        export_every_us: None,
        checkpoint_every_us: opts.checkpoint_every_us,
    };
    let result = execute(
        &point.scenario,
        Some(threads),
        &outputs,
        stop,
        &mut |s| {
            bar.set_position(s.step_count());
            overall.inc(s.step_count().saturating_sub(counted));
            counted = counted.max(s.step_count());
        },
        Instant::now(),
    );
    bar.finish_and_clear();
    multi.remove(&bar);
    // An early stop ends a point before its planned steps: count the rest as done.
    overall.inc(point.total_steps().saturating_sub(counted));
    match result {
        Err(CliError::Input(msg)) => Outcome::BadInput(msg),
        Err(CliError::Runtime(e)) => Outcome::Failed(format!("{e:#}")),
        Err(CliError::Interrupted) => Outcome::Interrupted(0),
        Ok(o) if o.summary.interrupted => Outcome::Interrupted(o.summary.steps),
        Ok(o) => match o.failure {
            Some(f) => Outcome::Failed(f.to_string()),
            None => match SummaryRecord::read(&point.dir) {
                Ok(s) => Outcome::Ran(Box::new(s), o.summary.wall_time_s),
                Err(e) => Outcome::Failed(format!("cannot read back summary.json: {e}")),
            },
        },
    }
}

/// One line about a finished point.
pub fn describe(s: &SummaryRecord) -> String {
    let d = &s.damage;
    let p = &s.projectile;
    format!(
        "top {:.2} mm², bottom {:.2} mm², edge {:.2} mm², residual {:.1} m/s{}",
        d.top_area_mm2,
        d.bottom_area_mm2,
        d.edge_area_mm2,
        p.v_final_m_s,
        if p.perforated { ", perforated" } else { "" }
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;

    #[test]
    fn the_description_does_not_make_another_case() {
        let a = config::load_sets("lam45-60", &["projectile.velocity_m_s=100"]).expect("preset");
        let b = config::load("lam45-100", &[]).expect("preset");
        assert_ne!(a.spec.description, b.spec.description);
        assert!(same_case(&a.spec, &b.spec));
        let c = config::load("lam45-pmb-100", &[]).expect("preset");
        assert!(!same_case(&b.spec, &c.spec));
        assert_eq!(differing_fields(&b.spec, &c.spec), ["model.constitutive"]);
    }
}
