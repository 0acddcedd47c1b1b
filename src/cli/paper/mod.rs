//! `pdimpact paper`: the reproduction scorecard. Runs every case the fifteen statements of the paper
//! need under a hypothesis (issue 8, `study::rules`), the ballistic limits of the three plates, and
//! writes `scorecard.json` and `scorecard.md` with each statement reproduced or not, the numbers and
//! the rule that decided it.
//!
//! Runs live in a store (`--runs DIR`, default `OUT/runs`) named by case and a digest of the resolved
//! preset, so a case is run once for every hypothesis that leaves it unchanged, an interrupted
//! scorecard resumes where it stopped, and `--quick` reuses what a full scorecard ran and vice versa.

pub mod hypothesis;
mod score;

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::time::Instant;

use super::ballistic::{self, record, search_all, ProbeRecord, Search, Store};
use super::sweep::{emit_jobs, run_points, Point, PoolArgs, PoolOptions};
use super::CliError;
use crate::config;
use crate::export::tables::SummaryRecord;
use crate::study::rules::{Bonds, Case, Plate};
use hypothesis::Hypothesis;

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
    pub overrides: Vec<String>,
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
    /// Folder of the runs, shared between hypotheses (default: OUT/runs).
    #[arg(long, value_name = "DIR")]
    pub runs: Option<PathBuf>,
    /// Output folder: scorecard.json, scorecard.md, limits/PLATE/limit.*.
    #[arg(long, value_name = "DIR", required_unless_present_any = ["list", "emit_jobs"])]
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

/// Loads a case under the hypothesis; an override error names the hypothesis.
fn load_case(h: &Hypothesis, case: Case, extra: &[String]) -> Result<config::Scenario, CliError> {
    let mut sets = overrides(h, case.plate, extra);
    sets.push(format!("projectile.velocity_m_s={}", case.velocity_m_s));
    config::load(base_preset(case.plate, case.bonds), &sets).map_err(|mut e| {
        if let Some(set) = e.origin.strip_prefix("--set ") {
            if !extra.iter().any(|x| x == set) {
                e.origin = format!("{}: set {set}", h.origin);
            }
        }
        e.into()
    })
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
    let h = hypothesis::load(&args.hypothesis)?;
    let started = Instant::now();
    let out = args.out.clone().unwrap_or_default();
    let store = Store {
        root: args
            .emit_jobs
            .clone()
            .or_else(|| args.runs.clone())
            .unwrap_or_else(|| out.join("runs")),
        hashed: true,
    };
    // Plan every case first: bad input stops here, before anything runs.
    let cases: Vec<Case> = cases(args.depth()).into_iter().collect();
    let points: Vec<Point> = cases
        .iter()
        .map(|&c| store.point(&c.label(), load_case(&h, c, &args.overrides)?))
        .collect::<Result<_, CliError>>()?;
    if let Some(dir) = &args.emit_jobs {
        return emit(args, &h, dir, &points);
    }
    let _lock = match &args.out {
        Some(dir) => Some(super::lock_folder("--out", dir)?),
        None => None,
    };
    let opts = args.pool.options(args.vtu);
    let report = run_points(&points, &opts, &mut |_| Ok(()))?;
    if report.interrupted {
        eprintln!("interrupted: run the same command again to resume (finished runs are reused)");
        return Err(CliError::Interrupted);
    }
    let mut results = BTreeMap::new();
    for ((case, point), result) in cases.iter().zip(&points).zip(&report.results) {
        if let Some(s) = result {
            results.insert(*case, (point.clone(), s.clone()));
        }
    }
    let (limits, probes_ran) = if args.depth() == Depth::Screen {
        (Vec::new(), 0)
    } else {
        limits(args, &h, &results, &store, &opts)?
    };
    let ran_now = report.ran + probes_ran;
    std::fs::create_dir_all(&out)
        .map_err(|e| CliError::Runtime(anyhow::anyhow!("cannot create {}: {e}", out.display())))?;
    for (p, l) in Plate::ALL.iter().zip(&limits) {
        ballistic::write_limit(&out.join("limits").join(p.name()), p.paper_name(), l)?;
    }
    let card = score::scorecard(
        &h,
        args,
        &results,
        &limits,
        ran_now,
        started.elapsed().as_secs_f64(),
    )?;
    score::write(&out, &card)?;
    println!(
        "{}: {}/{} statements reproduced{} ({} runs, {} run now, {:.0} s) → {d}/scorecard.md, {d}/scorecard.json",
        h.name,
        card.score,
        card.statements.len(),
        match args.depth() {
            Depth::Full => "",
            Depth::Quick => " (quick)",
            Depth::Screen => " (screen: Table 1 only)",
        },
        card.runs.len(),
        ran_now,
        card.wall_time_s,
        d = out.display()
    );
    report.check_failed("runs failed (their statements are scored as not reproduced)")?;
    Ok(())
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

/// The ballistic limits of the three plates, each search seeded with the plate's rate-dependent
/// cases; also how many probes were run now.
fn limits(
    args: &PaperArgs,
    h: &Hypothesis,
    results: &BTreeMap<Case, (Point, SummaryRecord)>,
    store: &Store,
    opts: &PoolOptions,
) -> Result<(Vec<ballistic::Limit>, usize), CliError> {
    let tol = args.depth().limit_tol();
    let searches: Vec<Search> = Plate::ALL
        .iter()
        .map(|&p| Search {
            name: p.name().into(),
            preset: base_preset(p, Bonds::Rate).into(),
            overrides: overrides(h, p, &args.overrides),
            lo: LIMIT_RANGE.0,
            hi: LIMIT_RANGE.1,
            tol,
        })
        .collect();
    let seeds: Vec<Vec<ProbeRecord>> = Plate::ALL
        .iter()
        .map(|&p| {
            results
                .iter()
                .filter(|(c, _)| c.plate == p && c.bonds == Bonds::Rate)
                .map(|(c, (pt, s))| record(f64::from(c.velocity_m_s), s, &pt.dir))
                .collect()
        })
        .collect();
    search_all(&searches, &seeds, store, opts)
}
