//! `pdimpact ballistic-limit`: bisection on perforation for the lowest impact velocity that
//! perforates a plate, then the Lambert–Jonas fit of residual velocity to the perforating probes
//! (`study::bisect`, `study::fit`). Each probe is a normal run in its own folder, reused when it is
//! asked for again (also by a later command with a wider range or a finer tolerance).
//!
//! The search is shared with `pdimpact paper`, which runs the limits of several plates at once: each
//! round asks every unfinished search for its next probe and runs those probes `--jobs` at a time.
//!
//! A probe ends perforated, stopped, or with the ball still moving into the plate (`study::outcome`). The
//! bracket holds decided outcomes only: a probe still moving where the limit may lie is run again for
//! twice as long, up to [`EXTEND_MAX`] times the case's own run length, and a search that still cannot
//! decide says so (`range_error`) instead of calling the probe "not perforated".

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::sweep::{number_text, run_points, velocity_label, Point, PoolArgs, PoolOptions};
use super::CliError;
use crate::config::{self, Override, Scenario};
use crate::export::manifest::preset_toml;
use crate::export::tables::SummaryRecord;
use crate::export::{plot, write_atomic, Program};
use crate::study::bisect::{self, Next, Probe, RangeError, RESOLUTION_M_S};
use crate::study::fit::{self, LambertJonas};
use crate::study::outcome::End;

/// A probe still moving at the end of its run is run again once, twice as long (a longer cap would
/// cost each undecided laminate probe a 1.2 ms run: 24,000 steps).
pub const EXTEND_MAX: f64 = 2.0;

/// Arguments of `pdimpact ballistic-limit`.
#[derive(Debug, clap::Args)]
pub struct BallisticArgs {
    /// Embedded preset name (see `pdimpact presets`) or path to a TOML file.
    #[arg(long, short = 'p')]
    pub preset: String,
    /// Override a preset value for every probe, e.g. `--set run.end_time_s=2e-4` (repeatable).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Velocity range LO:HI (m/s) searched: LO must not perforate, HI must.
    #[arg(
        long,
        value_name = "LO:HI",
        default_value = "10:400",
        allow_hyphen_values = true
    )]
    pub range: String,
    /// Half-width of the final bracket (m/s): the search stops when HI − LO ≤ 2·TOL (at least 1e-6,
    /// the resolution of the probe velocities).
    #[arg(long, default_value_t = 2.0)]
    pub tol: f64,
    /// Output folder: limit.json, limit.csv, limit.svg, limit.png and vXXX/ per probe.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Do not write each probe's final.vtu.
    #[arg(long)]
    pub no_vtu: bool,
    #[allow(missing_docs)]
    #[command(flatten)]
    pub pool: PoolArgs,
}

/// One limit search: a plate and its range.
#[derive(Debug, Clone)]
pub struct Search {
    /// Short name for messages and folder names, e.g. `iso` (empty for `ballistic-limit` itself).
    pub name: String,
    /// Preset name or path.
    pub preset: String,
    /// `--set` overrides of every probe.
    pub overrides: Vec<Override>,
    /// Range (m/s).
    pub lo: f64,
    pub hi: f64,
    /// Half-width of the final bracket (m/s).
    pub tol: f64,
    /// Longest run a still-moving probe may be extended to (s); `None`: probes are not extended (a
    /// run-length reading fixes the run length).
    pub max_end_time_s: Option<f64>,
}

/// One probe as `limit.json` records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbeRecord {
    /// Impact velocity (m/s).
    pub velocity_m_s: f64,
    /// The ball's centre passed below the bottom face.
    pub perforated: bool,
    /// Perforated, stopped or still moving at the end of the run.
    pub outcome: End,
    /// Final ball velocity along its travel (m/s; negative = rebounding).
    pub residual_velocity_m_s: f64,
    /// Length of its run (s): the case's own, or longer when it was extended.
    pub end_time_s: f64,
    /// The probe's folder.
    pub dir: PathBuf,
    /// Wall time of its time loop (s), as recorded when it ran.
    pub wall_time_s: f64,
}

/// The outcome of one search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Limit {
    /// Preset as given.
    pub preset: String,
    /// `--set` overrides.
    pub overrides: Vec<Override>,
    /// Range searched (m/s).
    pub range_m_s: [f64; 2],
    /// Half-width of the final bracket (m/s).
    pub tol_m_s: f64,
    /// Highest velocity that did not perforate and lowest that did (m/s); `None` when the range did
    /// not bracket the limit (see `range_error`).
    pub bracket_m_s: Option<[f64; 2]>,
    /// Why the range does not bracket the limit.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub range_error: Option<String>,
    /// Ballistic limit of the Lambert–Jonas fit (m/s).
    pub v_bl_fit_m_s: Option<f64>,
    /// The fit `v_r = a·(v^p − v_bl^p)^(1/p)` to the perforating probes at or above the bracket.
    pub lambert_jonas: Option<LambertJonas>,
    /// The bounds of its search the fit sits on (a fit at a bound is the edge of the box, not a
    /// minimum); empty normally.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fit_at_bounds: Vec<String>,
    /// A probe inside the bracket still moving at the end of the longest run allowed (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub undecided_m_s: Option<f64>,
    /// Probes above the bracket that did not perforate (a non-monotone response; empty normally).
    pub non_monotone_m_s: Vec<f64>,
    /// Every probe in the range, by velocity.
    pub probes: Vec<ProbeRecord>,
}

/// Where probes live: `root/vXXX` (`ballistic-limit`), or `root/NAME-vXXX-HASH` (`paper`), HASH a
/// digest of the probe's resolved preset so that runs of different hypotheses never share a folder
/// and identical cases always do.
#[derive(Debug, Clone)]
pub struct Store {
    /// Folder of the runs.
    pub root: PathBuf,
    /// Name folders by preset digest.
    pub hashed: bool,
}

impl Store {
    /// The point of `scenario` labelled `label` (e.g. `iso-v060`).
    pub fn point(&self, label: &str, scenario: Scenario) -> Result<Point, CliError> {
        let folder = if self.hashed {
            format!("{label}-{}", digest(&scenario)?)
        } else {
            label.to_string()
        };
        Ok(Point {
            label: label.to_string(),
            dir: self.root.join(folder),
            scenario,
        })
    }
}

/// FNV-1a (64 bit) of the resolved preset without its description, as 16 hex digits: stable across
/// runs and machines (std's hasher is not).
pub fn digest(scenario: &Scenario) -> Result<String, CliError> {
    let mut spec = scenario.spec.clone();
    spec.description.clear();
    let text = preset_toml(&spec).context("cannot write a preset as TOML")?;
    Ok(format!(
        "{:016x}",
        crate::study::rules::fnv1a(text.as_bytes())
    ))
}

/// Parses `--range LO:HI`.
pub fn parse_range(text: &str) -> Result<(f64, f64), String> {
    let fail = |why: &str| {
        format!("--range {text:?}: {why}; expected LO:HI in m/s with 0 < LO < HI, e.g. 10:400")
    };
    let (lo, hi) = text.split_once(':').ok_or_else(|| fail("no ':'"))?;
    let num = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    let (Some(lo), Some(hi)) = (num(lo), num(hi)) else {
        return Err(fail("LO and HI must be numbers"));
    };
    if lo <= 0.0 {
        return Err(fail(&format!("LO = {lo} is not > 0")));
    }
    if lo >= hi {
        return Err(fail(&format!("LO = {lo} is not below HI = {hi}")));
    }
    Ok((lo, hi))
}

/// Loads a probe's case, its run made `end_time_s` long when given; an out-of-range velocity is
/// reported against the search.
pub fn probe_case(s: &Search, v: f64, end_time_s: Option<f64>) -> Result<Scenario, CliError> {
    if let Some(o) = s
        .overrides
        .iter()
        .find(|o| o.key() == "projectile.velocity_m_s")
    {
        return Err(CliError::Input(format!(
            "--set {o}: the velocity of each probe comes from the search; drop this override"
        )));
    }
    let mut sets = s.overrides.clone();
    sets.push(Override::number("projectile.velocity_m_s", v));
    if let Some(t) = end_time_s {
        sets.push(Override::text("run.end_time_s", number_text(t)));
    }
    Ok(config::load(&s.preset, &sets)?)
}

/// Label of a probe of search `s` at `v`, with `-tNNNus` when its run was extended to `end_time_s`.
pub fn probe_label(s: &Search, v: f64, end_time_s: Option<f64>) -> String {
    let mut label = if s.name.is_empty() {
        velocity_label(v)
    } else {
        format!("{}-{}", s.name, velocity_label(v))
    };
    if let Some(t) = end_time_s {
        label.push_str(&format!("-t{}us", number_text(t * 1e6)));
    }
    label
}

/// How a search's probes are run and read: `ballistic-limit` and `paper` share the search and differ
/// in where probes live and at which time they are read.
pub trait Prober {
    /// The point of a probe of search `i` at `v`, its run `end_time_s` long when given.
    fn point(&self, i: usize, v: f64, end_time_s: Option<f64>) -> Result<Point, CliError>;
    /// The record of a finished probe.
    fn record(
        &self,
        i: usize,
        v: f64,
        point: &Point,
        s: &SummaryRecord,
    ) -> Result<ProbeRecord, CliError>;
}

/// Probes in a [`Store`], read at the end of their runs (`ballistic-limit`).
pub struct StoreProber<'a> {
    /// The searches.
    pub searches: &'a [Search],
    /// Where their probes live.
    pub store: &'a Store,
}

impl Prober for StoreProber<'_> {
    fn point(&self, i: usize, v: f64, end_time_s: Option<f64>) -> Result<Point, CliError> {
        let s = &self.searches[i];
        self.store.point(
            &probe_label(s, v, end_time_s),
            probe_case(s, v, end_time_s)?,
        )
    }

    fn record(
        &self,
        _: usize,
        v: f64,
        point: &Point,
        s: &SummaryRecord,
    ) -> Result<ProbeRecord, CliError> {
        Ok(record(v, s, &point.dir))
    }
}

/// The run length to extend a still-moving probe `p` of search `s` to, if it may be extended.
fn extension(s: &Search, p: &ProbeRecord) -> Option<f64> {
    let cap = s.max_end_time_s?;
    (p.outcome == End::Moving && p.end_time_s < cap * (1.0 - 1e-9))
        .then(|| (2.0 * p.end_time_s).min(cap))
}

/// Runs the searches side by side until each has its bracket (or has found that its range does not
/// bracket the limit, or that a probe inside it stays undecided). `seeds` are probes known already (same
/// preset and overrides), per search. Every round checks the stop flag.
pub fn search_all(
    searches: &[Search],
    seeds: &[Vec<ProbeRecord>],
    prober: &dyn Prober,
    opts: &PoolOptions,
) -> Result<(Vec<Limit>, usize), CliError> {
    let mut ran = 0;
    let mut probes: Vec<Vec<ProbeRecord>> = searches
        .iter()
        .enumerate()
        .map(|(i, _)| seeds.get(i).cloned().unwrap_or_default())
        .collect();
    // Check every probe case can start before running anything.
    for (i, s) in searches.iter().enumerate() {
        prober.point(i, s.lo, None)?;
        prober.point(i, s.hi, None)?;
    }
    loop {
        if crate::stop::requested() {
            eprintln!(
                "interrupted: run the same command again to resume (finished probes are reused)"
            );
            return Err(CliError::Interrupted);
        }
        let mut todo: Vec<(usize, f64, Option<f64>)> = Vec::new();
        for (i, s) in searches.iter().enumerate() {
            let plain: Vec<Probe> = probes[i].iter().map(plain).collect();
            match bisect::next(&plain, s.lo, s.hi, s.tol) {
                Ok(Next::Probe(v)) => todo.push((i, v, None)),
                Err(RangeError::Undecided(v)) => {
                    let longer = probes[i]
                        .iter()
                        .find(|p| p.velocity_m_s == v)
                        .and_then(|p| extension(s, p));
                    if let Some(t) = longer {
                        todo.push((i, v, Some(t)));
                    }
                }
                _ => {}
            }
        }
        if todo.is_empty() {
            break;
        }
        let points: Vec<Point> = todo
            .iter()
            .map(|&(i, v, t)| prober.point(i, v, t))
            .collect::<Result<_, CliError>>()?;
        let report = run_points(&points, opts, &mut |_| Ok(()))?;
        ran += report.ran;
        if report.interrupted {
            eprintln!(
                "interrupted: run the same command again to resume (finished probes are reused)"
            );
            return Err(CliError::Interrupted);
        }
        report.check_failed("probes failed")?;
        for ((i, v, _), (point, result)) in todo.iter().zip(points.iter().zip(&report.results)) {
            let Some(s) = result else {
                return Err(CliError::Runtime(anyhow::anyhow!(
                    "probe {} has no result",
                    point.label
                )));
            };
            let rec = prober.record(*i, *v, point, s)?;
            probes[*i].retain(|p| p.velocity_m_s != *v);
            probes[*i].push(rec);
        }
    }
    let limits = searches
        .iter()
        .zip(probes)
        .map(|(s, p)| finish(s, p))
        .collect();
    Ok((limits, ran))
}

/// A probe record from a run's summary.
pub fn record(v: f64, s: &SummaryRecord, dir: &Path) -> ProbeRecord {
    let outcome = s.projectile.end();
    ProbeRecord {
        velocity_m_s: v,
        perforated: outcome == End::Perforated,
        outcome,
        residual_velocity_m_s: s.projectile.v_final_m_s,
        end_time_s: s.end_time_s,
        dir: dir.to_path_buf(),
        wall_time_s: s.wall_time_s,
    }
}

fn plain(p: &ProbeRecord) -> Probe {
    Probe {
        velocity_m_s: p.velocity_m_s,
        end: p.outcome,
        residual_velocity_m_s: p.residual_velocity_m_s,
    }
}

/// The bracket, the fit and the probe list of a finished search.
fn finish(s: &Search, mut probes: Vec<ProbeRecord>) -> Limit {
    probes.retain(|p| p.velocity_m_s >= s.lo && p.velocity_m_s <= s.hi);
    probes.sort_by(|a, b| a.velocity_m_s.total_cmp(&b.velocity_m_s));
    probes.dedup_by(|a, b| a.velocity_m_s == b.velocity_m_s);
    let plain: Vec<Probe> = probes.iter().map(plain).collect();
    let mut undecided = None;
    let (bracket, range_error) = match bisect::next(&plain, s.lo, s.hi, s.tol) {
        Ok(Next::Done { lo, hi }) => (Some([lo, hi]), None),
        Ok(Next::Probe(v)) => (None, Some(format!("unfinished: the next probe is {v} m/s"))),
        Err(e) => {
            if let RangeError::Undecided(v) = e {
                undecided = Some(v);
            }
            (None, Some(e.to_string()))
        }
    };
    let fitted = bracket.and_then(|[lo, hi]| {
        let points: Vec<(f64, f64)> = probes
            .iter()
            .filter(|p| p.perforated && p.velocity_m_s >= hi)
            .map(|p| (p.velocity_m_s, p.residual_velocity_m_s))
            .collect();
        fit::fit(&points, lo, hi)
    });
    let fit_at_bounds = match (fitted, bracket) {
        (Some(f), Some([lo, hi])) => fit::at_bounds(&f, lo, hi),
        _ => Vec::new(),
    };
    Limit {
        preset: s.preset.clone(),
        overrides: s.overrides.clone(),
        range_m_s: [s.lo, s.hi],
        tol_m_s: s.tol,
        bracket_m_s: bracket,
        range_error,
        v_bl_fit_m_s: fitted.map(|f| f.v_bl_m_s),
        lambert_jonas: fitted,
        fit_at_bounds,
        undecided_m_s: undecided,
        non_monotone_m_s: bisect::non_monotone(&plain, s.lo, s.hi),
        probes,
    }
}

/// The bracket as the scorecard uses it: `[lo, hi]`, with 0 below and ∞ above an unbracketed range.
pub fn bracket_or_open(l: &Limit) -> (f64, f64) {
    if let Some([lo, hi]) = l.bracket_m_s {
        return (lo, hi);
    }
    let plain: Vec<Probe> = l.probes.iter().map(plain).collect();
    match bisect::next(&plain, l.range_m_s[0], l.range_m_s[1], l.tol_m_s) {
        Err(RangeError::LoPerforates(lo)) => (0.0, lo),
        Err(RangeError::HiHolds(hi)) => (hi, f64::INFINITY),
        _ => {
            let (lo, hi) = bisect::bracket(&plain, l.range_m_s[0], l.range_m_s[1]);
            (lo.unwrap_or(0.0), hi.unwrap_or(f64::INFINITY))
        }
    }
}

/// Writes `limit.json`, `limit.csv`, `limit.svg` and `limit.png` into `dir`.
pub fn write_limit(dir: &Path, name: &str, limit: &Limit) -> Result<(), CliError> {
    #[derive(Serialize)]
    struct File<'a> {
        program: Program,
        #[serde(flatten)]
        limit: &'a Limit,
    }
    let json = serde_json::to_vec_pretty(&File {
        program: Program::current(),
        limit,
    })
    .map_err(anyhow::Error::from)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_atomic(&dir.join("limit.json"), &json).context("cannot write limit.json")?;
    let mut csv = String::from(
        "velocity_m_s,outcome,perforated,residual_velocity_m_s,end_time_s,fit_residual_velocity_m_s,wall_time_s\n",
    );
    for p in &limit.probes {
        let fit = limit
            .lambert_jonas
            .map_or(String::new(), |f| format!("{}", f.residual(p.velocity_m_s)));
        csv.push_str(&format!(
            "{},{},{},{},{},{fit},{}\n",
            p.velocity_m_s,
            p.outcome.name(),
            p.perforated,
            p.residual_velocity_m_s,
            p.end_time_s,
            p.wall_time_s
        ));
    }
    write_atomic(&dir.join("limit.csv"), csv.as_bytes()).context("cannot write limit.csv")?;
    let probes: Vec<(f64, f64, bool)> = limit
        .probes
        .iter()
        .map(|p| (p.velocity_m_s, p.residual_velocity_m_s, p.perforated))
        .collect();
    let curve: Vec<(f64, f64)> = limit.lambert_jonas.map_or(Vec::new(), |f| {
        let (lo, hi) = (limit.range_m_s[0], limit.range_m_s[1]);
        (0..=400)
            .map(|k| {
                let v = lo + (hi - lo) * f64::from(k) / 400.0;
                (v, f.residual(v))
            })
            .collect()
    });
    let title = match &limit.lambert_jonas {
        Some(f) => format!(
            "{name}: v_bl = {:.1} m/s (a = {:.3}, p = {:.2})",
            f.v_bl_m_s, f.a, f.p
        ),
        None => format!("{name}: residual vs impact velocity"),
    };
    plot::write_limit_plot(dir, &title, &probes, &curve, limit.bracket_m_s)
        .context("cannot write the limit plot")?;
    Ok(())
}

/// Checks `--tol`: positive, below half the range, and no finer than the probe velocities can be
/// (they are rounded to [`RESOLUTION_M_S`], so a finer bracket cannot be told apart).
fn check_tol(tol: f64, lo: f64, hi: f64) -> Result<(), CliError> {
    if !(tol.is_finite() && tol >= RESOLUTION_M_S) || 2.0 * tol >= hi - lo {
        return Err(CliError::Input(format!(
            "--tol {}: allowed {} (the resolution of the probe velocities) to below half the range ({} m/s)",
            config::num(tol),
            config::num(RESOLUTION_M_S),
            config::num(0.5 * (hi - lo))
        )));
    }
    Ok(())
}

/// Run `ballistic-limit`.
pub fn ballistic_limit(args: &BallisticArgs) -> Result<(), CliError> {
    let (lo, hi) = parse_range(&args.range).map_err(CliError::Input)?;
    check_tol(args.tol, lo, hi)?;
    let base = config::load(&args.preset, &args.overrides)?;
    let search = Search {
        name: String::new(),
        preset: args.preset.clone(),
        overrides: args.overrides.clone(),
        lo,
        hi,
        tol: args.tol,
        max_end_time_s: Some(EXTEND_MAX * base.spec.run.end_time_s),
    };
    let store = Store {
        root: args.out.clone(),
        hashed: false,
    };
    let _lock = super::lock_folder("--out", &args.out)?;
    let opts = args.pool.options(!args.no_vtu);
    let searches = std::slice::from_ref(&search);
    let prober = StoreProber {
        searches,
        store: &store,
    };
    let limit = search_all(searches, &[], &prober, &opts)?
        .0
        .pop()
        .expect("one search");
    if let Some(e) = &limit.range_error {
        return Err(CliError::Input(format!(
            "--range {}: {e} (the probes are kept in {} and reused)",
            args.range,
            args.out.display()
        )));
    }
    write_limit(&args.out, &args.preset, &limit)?;
    let [b_lo, b_hi] = limit.bracket_m_s.unwrap_or([f64::NAN; 2]);
    if !limit.fit_at_bounds.is_empty() {
        eprintln!(
            "warning: the Lambert–Jonas fit sits at a bound of its search ({}): it is not a minimum",
            limit.fit_at_bounds.join("; ")
        );
    }
    println!(
        "ballistic limit of {}: between {b_lo} (stopped) and {b_hi} (perforated) m/s ({} probes){} → {d}/limit.json, {d}/limit.png",
        args.preset,
        limit.probes.len(),
        match limit.lambert_jonas {
            Some(f) => format!(
                "; Lambert–Jonas fit v_bl = {:.2} m/s, a = {:.4}, p = {:.3}",
                f.v_bl_m_s, f.a, f.p
            ),
            None => "; too few perforating probes for the Lambert–Jonas fit".into(),
        },
        d = args.out.display()
    );
    if !limit.non_monotone_m_s.is_empty() {
        eprintln!(
            "warning: not perforated above the bracket at {:?} m/s: the response is not monotone",
            limit.non_monotone_m_s
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_checked() {
        assert_eq!(parse_range("10:400"), Ok((10.0, 400.0)));
        for (bad, why) in [
            ("400:10", "not below HI"),
            ("50:50", "not below HI"),
            ("0:100", "not > 0"),
            ("abc", "no ':'"),
            ("10:x", "must be numbers"),
        ] {
            let e = parse_range(bad).expect_err(bad);
            assert!(e.starts_with("--range ") && e.contains(why), "{e}");
        }
    }

    #[test]
    fn the_digest_ignores_the_description_only() {
        let a = config::load_sets("lam45-60", &["projectile.velocity_m_s=100"]).expect("a");
        let b = config::load("lam45-100", &[]).expect("b");
        assert_eq!(digest(&a).expect("a"), digest(&b).expect("b"));
        let c = config::load("lam45-pmb-100", &[]).expect("c");
        assert_ne!(digest(&b).expect("b"), digest(&c).expect("c"));
        // The store's folder names must not change when the schema gains fields: the paper study's
        // runs are found by them. lam45-100's name as the frozen binary b8eb85c wrote it.
        assert_eq!(digest(&b).expect("b"), "2071d5c78c6ba0a4");
    }

    #[test]
    fn a_tolerance_finer_than_the_velocities_is_refused() {
        // Issue 19 item 1: --tol 1e-7 used to spin forever on a repeated probe.
        let e = check_tol(1e-7, 10.0, 200.0)
            .expect_err("too fine")
            .to_string();
        assert!(e.contains("--tol 1e-7") && e.contains("resolution"), "{e}");
        assert!(check_tol(1e-6, 10.0, 200.0).is_ok());
        assert!(check_tol(95.0, 10.0, 200.0).is_err());
        assert!(check_tol(f64::NAN, 10.0, 200.0).is_err());
    }
}
