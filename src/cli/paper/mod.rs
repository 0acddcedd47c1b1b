//! `pdimpact paper`: the reproduction scorecard. Runs every case the fifteen statements of the paper
//! need under a hypothesis (issue 8, `study::rules`), the ballistic limits of the three plates, and
//! writes `scorecard.json` and `scorecard.md` with each statement reproduced or not, the numbers and
//! the rule that decided it.
//!
//! Runs live in a store (`--runs DIR`, default `OUT/runs`) named by case and a digest of the resolved
//! preset, so a case is run once for every hypothesis that leaves it unchanged, an interrupted
//! scorecard resumes where it stopped, and `--quick` reuses what a full scorecard ran and vice versa.
//!
//! Every card is made of its `evidence.json` (`card`): the runs are read once (`measure`), and
//! `--rescore DIR` rewrites the card from the evidence alone. A reading (`--run-length 50us`, or a
//! hypothesis's `[score] run_length_us`) reads every run at that time, from a longer run's frames
//! when the store has one, so it costs no runs. `--grid KEY=LIST` scores every combination of values
//! (`grid`).

pub mod card;
mod grid;
pub mod hypothesis;
mod measure;

use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::ballistic::{
    self, probe_case, probe_label, search_all, ProbeRecord, Prober, Search, Store, EXTEND_MAX,
};
use super::sweep::{emit_jobs, run_points, status, Point, PoolArgs, PoolOptions, Status};
use super::CliError;
use crate::config::{self, Override};
use crate::export::tables::SummaryRecord;
use crate::study::outcome::End;
use crate::study::rules::{self, Bonds, Case, Evidence, LimitProbe, Outcome, Plate};
use card::{EvidenceFile, HypothesisInfo, LimitInfo, RunInfo};
use hypothesis::{Hypothesis, Reading};
use measure::Geometry;

/// Velocities of the Fig. 9 series, full and `--quick` (m/s).
pub const FIG9_FULL: [u32; 18] = [
    30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 160, 170, 180, 190, 200,
];
/// Fig. 9 in `--quick`.
pub const FIG9_QUICK: [u32; 6] = [30, 60, 100, 130, 170, 200];
/// Range of the ballistic-limit searches (m/s).
pub const LIMIT_RANGE: (f64, f64) = (10.0, 400.0);
/// Half-width of the ballistic-limit brackets (m/s), full and quick.
pub const LIMIT_TOL: (f64, f64) = (2.0, 5.0);

/// Arguments of `pdimpact paper`.
#[derive(Debug, clap::Args)]
pub struct PaperArgs {
    /// Embedded hypothesis name (see --list) or path to a hypothesis TOML file.
    #[arg(long, default_value = "defaults")]
    pub hypothesis: String,
    /// Extra override of every case, e.g. `--set model.partial_volume=lammps` (repeatable).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Fewer runs: Fig. 9 at 30, 60, 100, 130, 170, 200 m/s, ballistic limits to ±5 m/s.
    #[arg(long)]
    pub quick: bool,
    /// A first look: only the Table 1 cases (the three plates at 60 m/s, rate-dependent bonds) and
    /// statements 1–4, no ballistic limits. Its runs are reused by a later scorecard.
    #[arg(long, conflicts_with = "quick")]
    pub screen: bool,
    /// List the embedded hypotheses and exit.
    #[arg(long)]
    pub list: bool,
    /// Read every run at this run length instead of at its end: `50us` or `1000steps` (1,000 steps
    /// is in.peri's run). Scored from a longer run's frames when the store has one (no new run).
    #[arg(long, value_name = "T")]
    pub run_length: Option<String>,
    /// Rewrite DIR/scorecard.json and scorecard.md from DIR/evidence.json under the current rules;
    /// runs nothing.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "runs", "emit_jobs", "grid"])]
    pub rescore: Option<PathBuf>,
    /// Score every combination of values: `--grid model.damping_s=1e-7,2e-7 --grid
    /// projectile.radius_m=0.0025,0.005` (one or two keys; LIST as in `sweep --vary`). Writes one
    /// card per combination under OUT, grid.csv and a heat map of the score.
    #[arg(long, value_name = "KEY=LIST")]
    pub grid: Vec<String>,
    /// Folder of the runs, shared between hypotheses (default: OUT/runs).
    #[arg(long, value_name = "DIR")]
    pub runs: Option<PathBuf>,
    /// Output folder: scorecard.json, scorecard.md, limits/PLATE/limit.*.
    #[arg(long, value_name = "DIR", required_unless_present_any = ["list", "emit_jobs", "rescore"])]
    pub out: Option<PathBuf>,
    /// Do not run: write the cases into DIR as cluster jobs (`points/*.toml`, `sweep.slurm`,
    /// `run-parallel.sh`); afterwards `paper --runs DIR --out OUT` reuses them and runs the
    /// ballistic-limit probes (a bisection, which cannot be planned ahead).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "runs"])]
    pub emit_jobs: Option<PathBuf>,
    /// Write each run's final.vtu (off by default: the scorecard does not need it).
    #[arg(long)]
    pub vtu: bool,
    #[allow(missing_docs)]
    #[command(flatten)]
    pub pool: PoolArgs,
}

/// The embedded base preset of a plate and bond model (its velocity is overridden per case).
fn base_preset(plate: Plate, bonds: Bonds) -> &'static str {
    match (plate, bonds) {
        (Plate::Iso, Bonds::Rate) => "iso-60",
        (Plate::Iso, Bonds::Pmb) => "iso-60-pmb",
        (Plate::Lam0, _) => "lam0-60",
        (Plate::Lam45, Bonds::Rate) => "lam45-60",
        (Plate::Lam45, Bonds::Pmb) => "lam45-pmb-60",
    }
}

/// The overrides of every case of `plate` under `h` and `--set`.
fn overrides(h: &Hypothesis, plate: Plate, extra: &[String]) -> Vec<String> {
    let group = if plate == Plate::Iso {
        &h.iso
    } else {
        &h.laminate
    };
    h.set.iter().chain(group).chain(extra).cloned().collect()
}

/// How much of the paper a scorecard covers: `--quick` and `--screen` read as one choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Depth {
    /// Every case: Fig. 9 at 18 velocities, limits to ±2 m/s.
    Full,
    /// Fig. 9 at 6 velocities, limits to ±5 m/s.
    Quick,
    /// The Table 1 cases and statements 1–4 only, no limits.
    Screen,
}

impl Depth {
    /// The Fig. 9 velocities it runs (none in a screen).
    pub fn fig9(self) -> &'static [u32] {
        match self {
            Depth::Full => &FIG9_FULL,
            Depth::Quick => &FIG9_QUICK,
            Depth::Screen => &[],
        }
    }

    /// Half-width of the ballistic-limit brackets (m/s).
    fn limit_tol(self) -> f64 {
        match self {
            Depth::Full => LIMIT_TOL.0,
            Depth::Quick | Depth::Screen => LIMIT_TOL.1,
        }
    }

    /// The flag that selects it, with a leading space ("" for a full scorecard).
    fn flag(self) -> &'static str {
        match self {
            Depth::Full => "",
            Depth::Quick => " --quick",
            Depth::Screen => " --screen",
        }
    }

    /// Its name in `evidence.json`.
    fn name(self) -> &'static str {
        match self {
            Depth::Full => "full",
            Depth::Quick => "quick",
            Depth::Screen => "screen",
        }
    }
}

impl PaperArgs {
    /// `--quick` / `--screen` as one value (clap refuses both at once).
    pub fn depth(&self) -> Depth {
        match (self.quick, self.screen) {
            (_, true) => Depth::Screen,
            (true, false) => Depth::Quick,
            (false, false) => Depth::Full,
        }
    }
}

/// Statements a `--screen` decides: those of Table 1.
pub const SCREEN_STATEMENTS: std::ops::RangeInclusive<u32> = 1..=4;

/// Every case the statements need at `depth`; a screen needs only the Table 1 cases.
pub fn cases(depth: Depth) -> BTreeSet<Case> {
    if depth == Depth::Screen {
        return Plate::ALL.iter().map(|&p| Case::rate(p, 60)).collect();
    }
    let mut set = BTreeSet::new();
    for p in Plate::ALL {
        for v in [60, 100, 200] {
            set.insert(Case::rate(p, v));
        }
    }
    for &v in depth.fig9() {
        set.insert(Case::rate(Plate::Lam45, v));
    }
    for v in [60, 100, 140] {
        set.insert(Case::rate(Plate::Lam45, v));
        set.insert(Case {
            plate: Plate::Lam45,
            bonds: Bonds::Pmb,
            velocity_m_s: v,
        });
    }
    set
}

/// Loads a case under the hypothesis; an override error names the hypothesis file and the key it
/// set, also when the value it set makes another field fail (issue 19, item 13).
fn load_case(h: &Hypothesis, case: Case, extra: &[String]) -> Result<config::Scenario, CliError> {
    let mut sets = Override::parse_all(&overrides(h, case.plate, extra))?;
    sets.push(Override::number(
        "projectile.velocity_m_s",
        f64::from(case.velocity_m_s),
    ));
    let preset = base_preset(case.plate, case.bonds);
    let scenario = config::load(preset, &sets).map_err(|mut e| {
        if let Some(set) = e.origin.strip_prefix("--set ") {
            if !extra.iter().any(|x| x == set) {
                e.origin = format!("{}: set {set}", h.origin);
            }
            return e.into();
        }
        // The preset's own field failed: find the hypothesis's key that made it fail.
        let own = Override::parse_all(&overrides(h, case.plate, &[])).unwrap_or_default();
        if config::load(preset, &[]).is_ok() {
            if let Some(culprit) = own
                .iter()
                .find(|set| config::load(preset, &[(*set).clone()]).is_err())
            {
                return CliError::Input(format!(
                    "{}: set {culprit}: with this value the preset {preset} is refused: {e}",
                    h.origin
                ));
            }
        }
        e.into()
    })?;
    stable(scenario)
}

/// 0.8 × Δt_crit of a case (s), found from its body as a run finds it (docs/MODEL.md §6); cached by
/// everything that shapes the body and the damping (the velocity does not).
fn stable_dt(scenario: &config::Scenario) -> Result<f64, CliError> {
    static CACHE: std::sync::Mutex<BTreeMap<String, f64>> = std::sync::Mutex::new(BTreeMap::new());
    let mut key = scenario.clone();
    key.spec.projectile.velocity_m_s = 0.0;
    key.spec.run = config::RunSpec::default().with_end_time(0.0);
    let key = ballistic::digest(&key)?;
    if let Some(&dt) = CACHE
        .lock()
        .map_err(|_| CliError::Runtime(anyhow::anyhow!("cache")))?
        .get(&key)
    {
        return Ok(dt);
    }
    let body = crate::model::Body::build(scenario)
        .map_err(|e| CliError::Input(format!("{}: {e}", scenario.source.label)))?;
    let chi = match scenario.spec.model.constitutive {
        config::Constitutive::Pmb => 0.0,
        config::Constitutive::Rate => scenario.spec.model.damping_s,
    };
    let dt = 0.8 * crate::sim::stability::Stability::of(&body, chi).dt_crit_s;
    if let Ok(mut c) = CACHE.lock() {
        c.insert(key, dt);
    }
    Ok(dt)
}

/// A case whose Δt exceeds 0.8 × Δt_crit (a larger χ, a finer spacing) runs at `run.dt_s = "auto"`
/// (0.8 × Δt_crit) instead of being refused at its start; the card says which cases did.
fn stable(mut scenario: config::Scenario) -> Result<config::Scenario, CliError> {
    let run = &scenario.spec.run;
    if let (Some(dt), false) = (run.dt_s.seconds(), run.allow_unstable_dt) {
        if dt > stable_dt(&scenario)? {
            scenario.spec.run.dt_s = config::TimeStep::Auto;
        }
    }
    Ok(scenario)
}

/// Run length of a case (s).
fn end_time(s: &config::Scenario) -> f64 {
    s.spec.run.end_time_s
}

/// The point a case is read from under `reading`: the case itself when it is to be read at its end,
/// or when it is in the store and has a frame at the reading's step; else the case cut to the
/// reading's run length (what a run that ends there would be, and cheaper to run).
fn plan(
    store: &Store,
    label: &str,
    scenario: config::Scenario,
    reading: Reading,
) -> Result<Point, CliError> {
    let run = &scenario.spec.run;
    let every = run.sample_every_steps.max(1);
    // A Δt found when the run starts ("auto") cannot be planned for: such a case runs whole.
    let Some(step) = run.dt_s.seconds().and_then(|dt| reading.step(dt)) else {
        return store.point(label, scenario);
    };
    let dt = run.dt_s.seconds().unwrap_or(1.0);
    let total = crate::sim::total_steps(end_time(&scenario), dt);
    let full = store.point(label, scenario.clone())?;
    let has_frame = step <= total && (step % every == 0 || step == total);
    if has_frame && matches!(status(&full), Status::Done(_)) {
        return Ok(full);
    }
    let mut cut = scenario;
    cut.spec.run.end_time_s = match reading {
        Reading::Time(t) => t,
        _ => step as f64 * dt,
    };
    store.point(label, cut)
}

/// The step a run is read at under `reading` (`None`: its last frame), at the Δt it ran with.
fn read_step(s: &SummaryRecord, reading: Reading) -> Option<u64> {
    reading.step(s.dt_s)
}

/// One scored combination: a hypothesis with extra overrides, its output folder and its cards.
struct Job<'a> {
    h: &'a Hypothesis,
    extra: Vec<String>,
    depth: Depth,
}

/// Run the scorecard.
pub fn paper(args: &PaperArgs) -> Result<(), CliError> {
    if args.list {
        for (name, text) in hypothesis::HYPOTHESES {
            let h = hypothesis::parse(name, name, text)?;
            println!("{name:<22} {}", h.description);
        }
        return Ok(());
    }
    if let Some(dir) = &args.rescore {
        return rescore(dir);
    }
    let mut h = hypothesis::load(&args.hypothesis)?;
    if let Some(t) = &args.run_length {
        h.reading = Reading::parse(t).map_err(CliError::Input)?;
    }
    let out = args.out.clone().unwrap_or_default();
    let store = Store {
        root: args
            .emit_jobs
            .clone()
            .or_else(|| args.runs.clone())
            .unwrap_or_else(|| out.join("runs")),
        hashed: true,
    };
    if !args.grid.is_empty() {
        return grid::grid(args, &h, &store, &out);
    }
    if args.pool.no_frames {
        return Err(CliError::Input(
            "--no-frames: paper reads every run from its frames.bin (the damage of any sample step); drop --no-frames".into(),
        ));
    }
    let job = Job {
        h: &h,
        extra: args.overrides.iter().map(Override::to_string).collect(),
        depth: args.depth(),
    };
    let points = plan_cases(&job, &store)?;
    if let Some(dir) = &args.emit_jobs {
        return emit(
            args,
            &h,
            dir,
            &points.iter().map(|(_, p)| p.clone()).collect::<Vec<_>>(),
        );
    }
    let _lock = match &args.out {
        Some(dir) => Some(super::lock_folder("--out", dir)?),
        None => None,
    };
    let opts = args.pool.options(args.vtu);
    let (e, ran) = score(&job, &store, &points, &opts, Some(&out))?;
    let c = card::card(&e);
    println!(
        "{}{}: {}/{} statements reproduced{} ({} runs, {} run now, {:.0} s of time loops) → {d}/scorecard.md, {d}/evidence.json",
        h.name,
        if h.reading == Reading::End { String::new() } else { format!(" read at {}", h.reading.name()) },
        c.score,
        c.of,
        match args.depth() {
            Depth::Full => "",
            Depth::Quick => " (quick)",
            Depth::Screen => " (screen: Table 1 only)",
        },
        c.runs.len(),
        ran,
        c.run_time_s,
        d = out.display()
    );
    Ok(())
}

/// `--rescore DIR`.
fn rescore(dir: &Path) -> Result<(), CliError> {
    let files = card::rescored(dir)?;
    for (name, bytes) in &files {
        crate::export::write_atomic(&dir.join(name), bytes)
            .map_err(|e| CliError::Runtime(anyhow::anyhow!("cannot write {name}: {e}")))?;
    }
    let c = card::card(&card::read_evidence(dir)?);
    println!(
        "{}: {}/{} statements reproduced under rules {} → {d}/scorecard.md",
        c.hypothesis.name,
        c.score,
        c.of,
        c.rules_version,
        d = dir.display()
    );
    Ok(())
}

/// Every case of a job with the point it is read from; bad input stops here, before anything runs.
fn plan_cases(job: &Job, store: &Store) -> Result<Vec<(Case, Point)>, CliError> {
    cases(job.depth)
        .into_iter()
        .map(|c| {
            Ok((
                c,
                plan(
                    store,
                    &c.label(),
                    load_case(job.h, c, &job.extra)?,
                    job.h.reading,
                )?,
            ))
        })
        .collect()
}

/// The threshold of a job's areas: the hypothesis's, or the runs' own.
fn threshold(h: &Hypothesis, points: &[(Case, Point)]) -> f64 {
    h.damage_threshold.unwrap_or_else(|| {
        points
            .first()
            .map_or(0.3, |(_, p)| p.scenario.spec.output.damage_threshold)
    })
}

/// Runs (what is missing of) a job's cases and limit probes, reads them, and writes `evidence.json`,
/// the card and the limit files into `out` when given. Returns the evidence and the runs run now.
fn score(
    job: &Job,
    store: &Store,
    points: &[(Case, Point)],
    opts: &PoolOptions,
    out: Option<&Path>,
) -> Result<(EvidenceFile, usize), CliError> {
    let h = job.h;
    let plain: Vec<Point> = points.iter().map(|(_, p)| p.clone()).collect();
    let report = run_points(&plain, opts, &mut |_| Ok(()))?;
    if report.interrupted {
        eprintln!("interrupted: run the same command again to resume (finished runs are reused)");
        return Err(CliError::Interrupted);
    }
    let phi_c = threshold(h, points);
    let mut runs: BTreeMap<String, RunInfo> = BTreeMap::new();
    let mut ev = Evidence {
        fig9_velocities: job.depth.fig9().to_vec(),
        ..Evidence::default()
    };
    let mut measured: BTreeMap<Case, (Point, SummaryRecord, Outcome)> = BTreeMap::new();
    for ((case, point), result) in points.iter().zip(&report.results) {
        let Some(s) = result else { continue };
        let o = measure::read(
            &point.dir,
            Geometry::of(&point.scenario),
            read_step(s, h.reading),
            phi_c,
        )?;
        add_run(&mut runs, point, s, &case.label(), o.time_s);
        ev.cases.insert(case.label(), o);
        measured.insert(*case, (point.clone(), s.clone(), o));
    }
    let mut ran = report.ran;
    let mut limits = BTreeMap::new();
    let mut limit_files = Vec::new();
    if job.depth != Depth::Screen {
        let (found, probes_ran, prober_runs) = search_limits(job, store, &measured, opts, phi_c)?;
        ran += probes_ran;
        for (point, s, role, read_at) in prober_runs {
            add_run(&mut runs, &point, &s, &role, read_at);
        }
        for (p, (l, rl, extended)) in Plate::ALL.iter().zip(found) {
            ev.limits.insert(p.name().into(), rl);
            limits.insert(
                p.name().to_string(),
                LimitInfo {
                    range_m_s: l.range_m_s,
                    tol_m_s: l.tol_m_s,
                    bracket_m_s: l.bracket_m_s,
                    range_error: l.range_error.clone(),
                    lambert_jonas: l.lambert_jonas,
                    fit_at_bounds: l.fit_at_bounds.clone(),
                    extended,
                },
            );
            limit_files.push((*p, l));
        }
    }
    let mut notes = Vec::new();
    let auto: BTreeSet<String> = points
        .iter()
        .filter(|(_, p)| p.scenario.spec.run.dt_s.seconds().is_none())
        .filter_map(|(c, _)| {
            measured
                .get(c)
                .map(|(_, s, _)| format!("{} Δt = {} s", c.label(), config::num(s.dt_s)))
        })
        .collect();
    if !auto.is_empty() {
        notes.push(format!(
            "the preset's Δt exceeds 0.8 × Δt_crit for these cases (or run.dt_s = \"auto\" was asked for), so they run at 0.8 × Δt_crit of their own case: {}",
            auto.into_iter().collect::<Vec<_>>().join(", ")
        ));
    }
    if h.reading != Reading::End {
        notes.push(format!(
            "every run is read at {} ({}): from the frames of a longer run where the store has one, else from a run that ends there",
            h.reading.name(),
            match h.reading {
                Reading::Steps(n) => format!("step {n} at each case's own Δt"),
                _ => "the step ⌈t/Δt⌉ of each case".into(),
            }
        ));
    }
    let e = EvidenceFile {
        format: card::EVIDENCE_FORMAT.into(),
        hypothesis: HypothesisInfo {
            name: h.name.clone(),
            source: h.source.clone(),
            description: h.description.clone(),
            basis: h.basis.clone(),
            overrides: card::Overrides {
                all: h.set.iter().chain(&job.extra).cloned().collect(),
                iso: h.iso.clone(),
                laminate: h.laminate.clone(),
            },
        },
        depth: job.depth.name().into(),
        reading: h.reading.name(),
        damage_threshold: phi_c,
        evidence: ev,
        limits,
        runs: runs.into_values().collect(),
        notes,
    };
    if let Some(out) = out {
        std::fs::create_dir_all(out).map_err(|e| {
            CliError::Runtime(anyhow::anyhow!("cannot create {}: {e}", out.display()))
        })?;
        for (p, l) in &limit_files {
            ballistic::write_limit(&out.join("limits").join(p.name()), p.paper_name(), l)?;
        }
        card::write_evidence(out, &e)?;
        card::write_card(out, &e)?;
    }
    report.check_failed("runs failed (their statements are scored as not reproduced)")?;
    Ok((e, ran))
}

/// Notes a run a card used, by its store folder.
fn add_run(
    runs: &mut BTreeMap<String, RunInfo>,
    point: &Point,
    s: &SummaryRecord,
    role: &str,
    read_at_s: f64,
) {
    let folder = point
        .dir
        .file_name()
        .map_or_else(|| point.label.clone(), |n| n.to_string_lossy().into_owned());
    let commit = crate::export::read_manifest(&point.dir)
        .map_or_else(|_| "unknown".into(), |m| m.program.git_commit);
    runs.entry(folder.clone()).or_insert(RunInfo {
        run: folder,
        role: role.into(),
        steps: s.steps,
        dt_s: s.dt_s,
        end_time_s: s.end_time_s,
        read_at_s,
        wall_time_s: s.wall_time_s,
        commit,
    });
}

/// The probes of a paper's limit searches: in the shared store, read at the job's reading, and
/// remembered with what they measured.
struct PaperProber<'a> {
    searches: &'a [Search],
    store: &'a Store,
    reading: Reading,
    phi_c: f64,
    /// Every probe read so far: (point, summary, outcome) by folder.
    seen: RefCell<BTreeMap<PathBuf, (Point, SummaryRecord, Outcome)>>,
}

impl Prober for PaperProber<'_> {
    fn point(&self, i: usize, v: f64, end_time_s: Option<f64>) -> Result<Point, CliError> {
        let s = &self.searches[i];
        let scenario = stable(probe_case(s, v, end_time_s)?)?;
        let label = probe_label(s, v, end_time_s);
        match end_time_s {
            Some(_) => self.store.point(&label, scenario),
            None => plan(self.store, &label, scenario, self.reading),
        }
    }

    fn record(
        &self,
        _: usize,
        v: f64,
        point: &Point,
        s: &SummaryRecord,
    ) -> Result<ProbeRecord, CliError> {
        let o = measure::read(
            &point.dir,
            Geometry::of(&point.scenario),
            read_step(s, self.reading),
            self.phi_c,
        )?;
        self.seen
            .borrow_mut()
            .insert(point.dir.clone(), (point.clone(), s.clone(), o));
        Ok(probe_record(v, point, s, &o))
    }
}

/// A limit probe's record from what it measured.
fn probe_record(v: f64, point: &Point, s: &SummaryRecord, o: &Outcome) -> ProbeRecord {
    ProbeRecord {
        velocity_m_s: v,
        perforated: o.end == End::Perforated,
        outcome: o.end,
        residual_velocity_m_s: o.residual_m_s,
        end_time_s: o.time_s,
        dir: point.dir.clone(),
        wall_time_s: s.wall_time_s,
    }
}

/// One plate's search: as `limit.json` writes it, as the rules read it, and how many probes were
/// extended.
type PlateLimit = (ballistic::Limit, rules::Limit, usize);

/// Probe runs of a job's limits: (point, summary, role, read at).
type ProbeRuns = Vec<(Point, SummaryRecord, String, f64)>;

/// The ballistic limits of the three plates, each search seeded with the plate's rate-dependent
/// cases: the searches, the rules' view of them, the probes run now and every probe run used.
fn search_limits(
    job: &Job,
    store: &Store,
    measured: &BTreeMap<Case, (Point, SummaryRecord, Outcome)>,
    opts: &PoolOptions,
    phi_c: f64,
) -> Result<(Vec<PlateLimit>, usize, ProbeRuns), CliError> {
    let h = job.h;
    let tol = job.depth.limit_tol();
    let mut searches = Vec::new();
    let mut base_end = Vec::new();
    for p in Plate::ALL {
        let base = load_case(h, Case::rate(p, 60), &job.extra)?;
        base_end.push(end_time(&base));
        searches.push(Search {
            name: p.name().into(),
            preset: base_preset(p, Bonds::Rate).into(),
            overrides: Override::parse_all(&overrides(h, p, &job.extra))?,
            lo: LIMIT_RANGE.0,
            hi: LIMIT_RANGE.1,
            tol,
            max_end_time_s: (h.reading == Reading::End).then(|| EXTEND_MAX * end_time(&base)),
        });
    }
    let prober = PaperProber {
        searches: &searches,
        store,
        reading: h.reading,
        phi_c,
        seen: RefCell::new(BTreeMap::new()),
    };
    for (point, s, o) in measured.values() {
        prober
            .seen
            .borrow_mut()
            .insert(point.dir.clone(), (point.clone(), s.clone(), *o));
    }
    let seeds: Vec<Vec<ProbeRecord>> = Plate::ALL
        .iter()
        .map(|&p| {
            measured
                .iter()
                .filter(|(c, _)| c.plate == p && c.bonds == Bonds::Rate)
                .map(|(c, (pt, s, o))| probe_record(f64::from(c.velocity_m_s), pt, s, o))
                .collect()
        })
        .collect();
    let (limits, ran) = search_all(&searches, &seeds, &prober, opts)?;
    let seen = prober.seen.into_inner();
    let case_dirs: BTreeSet<&PathBuf> = measured.values().map(|(p, _, _)| &p.dir).collect();
    let mut used = Vec::new();
    let mut out = Vec::new();
    for (l, base) in limits.into_iter().zip(base_end) {
        let extended = l
            .probes
            .iter()
            .filter(|p| p.end_time_s > base * (1.0 + 1e-9))
            .count();
        let mut probes = Vec::new();
        for p in &l.probes {
            let Some((point, s, o)) = seen.get(&p.dir) else {
                continue;
            };
            if !case_dirs.contains(&p.dir) {
                used.push((point.clone(), s.clone(), point.label.clone(), o.time_s));
            }
            probes.push(LimitProbe {
                velocity_m_s: p.velocity_m_s,
                end: p.outcome,
                residual_m_s: p.residual_velocity_m_s,
                areas: o.areas,
                run: p
                    .dir
                    .file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            });
        }
        let (lo, hi) = ballistic::bracket_or_open(&l);
        let rl = rules::Limit {
            lo_m_s: lo,
            hi_m_s: hi,
            error: l.range_error.clone(),
            undecided_m_s: l.undecided_m_s,
            probes,
        };
        out.push((l, rl, extended));
    }
    Ok((out, ran, used))
}

/// `--emit-jobs DIR`: the cases as cluster jobs, each running into the store folder the scorecard
/// will look in.
fn emit(
    args: &PaperArgs,
    h: &Hypothesis,
    dir: &std::path::Path,
    points: &[Point],
) -> Result<(), CliError> {
    let named: Vec<Point> = points
        .iter()
        .map(|p| Point {
            label: p
                .dir
                .file_name()
                .map_or(p.label.clone(), |n| n.to_string_lossy().into_owned()),
            ..p.clone()
        })
        .collect();
    emit_jobs(
        dir,
        &format!("paper --hypothesis {}", h.name),
        &args.overrides,
        &named,
        args.pool.threads(),
        args.vtu,
        !args.pool.no_frames,
    )?;
    println!(
        "  then:         pdimpact paper --hypothesis {}{} --runs {} --out OUT   (reuses these runs, runs the ballistic-limit probes)",
        args.hypothesis,
        args.depth().flag(),
        dir.display()
    );
    Ok(())
}
