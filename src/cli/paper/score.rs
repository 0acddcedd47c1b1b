//! Reading the runs of a scorecard back from disk into `study` evidence, and writing
//! `scorecard.json` and `scorecard.md`.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context;
use serde::Serialize;

use super::hypothesis::Hypothesis;
use super::PaperArgs;
use crate::cli::ballistic::{bracket_or_open, Limit};
use crate::cli::sweep::Point;
use crate::cli::CliError;
use crate::export::tables::{open_csv, SummaryRecord};
use crate::export::{write_atomic, Program};
use crate::study::field::{Field, Node};
use crate::study::fit::LambertJonas;
use crate::study::rules::{self, Case, Evidence, Onset, Outcome, Plate, Statement};

/// Overrides of a scorecard, by group.
#[derive(Debug, Clone, Serialize)]
pub struct Overrides {
    /// Every case.
    pub all: Vec<String>,
    /// The isotropic plate.
    pub iso: Vec<String>,
    /// The laminates.
    pub laminate: Vec<String>,
}

/// One plate's ballistic limit in the scorecard.
#[derive(Debug, Clone, Serialize)]
pub struct LimitSummary {
    /// Highest velocity not perforating, lowest perforating (m/s; 0 / null when open).
    pub bracket_m_s: [f64; 2],
    /// Lambert–Jonas v_bl (m/s).
    pub v_bl_fit_m_s: Option<f64>,
    /// The fit.
    pub lambert_jonas: Option<LambertJonas>,
    /// Why the range did not bracket the limit.
    pub range_error: Option<String>,
    /// Probes in the search (cases at the table velocities included).
    pub probes: usize,
}

/// One run and what it cost.
#[derive(Debug, Clone, Serialize)]
pub struct RunCost {
    /// Case label, e.g. `lam45-60` or `lam45-v075` (a limit probe).
    pub label: String,
    /// Its folder.
    pub dir: String,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of its time loop when it ran (s).
    pub wall_time_s: f64,
}

/// `scorecard.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Scorecard {
    pub program: Program,
    /// Hypothesis name.
    pub hypothesis: String,
    /// Its file, or `hypothesis NAME`.
    pub origin: String,
    pub description: String,
    pub basis: String,
    /// Overrides applied (hypothesis and `--set`).
    pub overrides: Overrides,
    /// Threshold φ_c of every area.
    pub damage_threshold: f64,
    /// Scored on the `--quick` set of runs.
    pub quick: bool,
    /// A `--screen`: the Table 1 cases and statements 1–4 only, no ballistic limits.
    pub screen: bool,
    /// Fig. 9 velocities used (m/s).
    pub fig9_velocities_m_s: Vec<u32>,
    /// Statements reproduced (of 15, or of 4 in a screen).
    pub score: usize,
    pub statements: Vec<Statement>,
    /// Ballistic limits by plate.
    pub limits: BTreeMap<String, LimitSummary>,
    /// Every run used, with its cost.
    pub runs: Vec<RunCost>,
    /// Runs this invocation ran (the rest were reused).
    pub runs_run_now: usize,
    /// Wall time of this invocation (s).
    pub wall_time_s: f64,
}

/// Reads a run's damage field (`damage.csv`) for the plate of `point`.
fn field(point: &Point) -> Result<Field, CliError> {
    let g = &point.scenario.spec.geometry;
    let a = g.spacing_m;
    let path = point.dir.join("damage.csv");
    let bad = |why: String| CliError::Runtime(anyhow::anyhow!("{}: {why}", path.display()));
    let (mut reader, [cx, cy, cl, cd]) =
        open_csv(&path, ["x_m", "y_m", "layer", "damage"]).map_err(|e| bad(e.to_string()))?;
    let mut nodes = Vec::new();
    for r in reader.records() {
        let r = r.map_err(|e| bad(e.to_string()))?;
        let num = |c: usize| -> Result<f64, CliError> {
            r.get(c)
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| bad(format!("bad value in column {c}")))
        };
        nodes.push(Node {
            i: (num(cx)? / a).round() as i32,
            j: (num(cy)? / a).round() as i32,
            layer: num(cl)? as usize,
            damage: num(cd)?,
        });
    }
    Ok(Field {
        spacing_m: a,
        radius_m: g.radius_m,
        horizon_m: g.horizon_m,
        n_layers: (g.thickness_m / a).round() as usize,
        nodes,
    })
}

/// Reads `(t, top, bottom, edge)` of a run's `timeseries.csv`.
fn series(dir: &Path) -> Result<Vec<(f64, f64, f64, f64)>, CliError> {
    let path = dir.join("timeseries.csv");
    let bad = |why: String| CliError::Runtime(anyhow::anyhow!("{}: {why}", path.display()));
    let (mut reader, cols) = open_csv(
        &path,
        ["t_s", "top_area_mm2", "bottom_area_mm2", "edge_area_mm2"],
    )
    .map_err(|e| bad(e.to_string()))?;
    let mut rows = Vec::new();
    for r in reader.records() {
        let r = r.map_err(|e| bad(e.to_string()))?;
        let v: Vec<f64> = cols
            .iter()
            .map(|&c| r.get(c).and_then(|x| x.parse().ok()).unwrap_or(f64::NAN))
            .collect();
        rows.push((v[0], v[1], v[2], v[3]));
    }
    Ok(rows)
}

/// The rules' view of one finished run at threshold `phi_c`.
pub fn outcome(point: &Point, s: &SummaryRecord, phi_c: f64) -> Result<Outcome, CliError> {
    let f = field(point)?;
    Ok(Outcome {
        areas: f.areas(phi_c),
        perforated: s.projectile.perforated,
        residual_m_s: s.projectile.v_final_m_s,
        ring: f.ring(point.scenario.spec.projectile.radius_m),
        symmetry: f.bottom_symmetry(phi_c),
        onset: Onset::from_series(&series(&point.dir)?),
    })
}

/// Scores the runs.
pub fn scorecard(
    h: &Hypothesis,
    args: &PaperArgs,
    results: &BTreeMap<Case, (Point, SummaryRecord)>,
    limits: &[Limit],
    runs_run_now: usize,
    wall_time_s: f64,
) -> Result<Scorecard, CliError> {
    let phi_c = h.damage_threshold.unwrap_or_else(|| {
        results
            .values()
            .next()
            .map_or(0.3, |(p, _)| p.scenario.spec.output.damage_threshold)
    });
    let depth = args.depth();
    let fig9 = depth.fig9().to_vec();
    let mut ev = Evidence {
        fig9_velocities: fig9.clone(),
        ..Evidence::default()
    };
    for (case, (point, s)) in results {
        ev.cases.insert(*case, outcome(point, s, phi_c)?);
    }
    let mut limit_table = BTreeMap::new();
    for (p, l) in Plate::ALL.iter().zip(limits) {
        let (lo, hi) = bracket_or_open(l);
        ev.limits.insert(
            *p,
            rules::Limit {
                lo_m_s: lo,
                hi_m_s: hi,
            },
        );
        limit_table.insert(
            p.name().to_string(),
            LimitSummary {
                bracket_m_s: [lo, hi],
                v_bl_fit_m_s: l.v_bl_fit_m_s,
                lambert_jonas: l.lambert_jonas,
                range_error: l.range_error.clone(),
                probes: l.probes.len(),
            },
        );
    }
    let mut statements = rules::score(&ev);
    if depth == super::Depth::Screen {
        statements.retain(|s| super::SCREEN_STATEMENTS.contains(&s.id));
    }
    let mut runs: BTreeMap<String, RunCost> = BTreeMap::new();
    for (case, (point, s)) in results {
        runs.insert(
            point.dir.display().to_string(),
            RunCost {
                label: case.label(),
                dir: point.dir.display().to_string(),
                steps: s.steps,
                wall_time_s: s.wall_time_s,
            },
        );
    }
    for l in limits {
        for p in &l.probes {
            let key = p.dir.display().to_string();
            if runs.contains_key(&key) {
                continue;
            }
            let steps = SummaryRecord::read(&p.dir).map_or(0, |s| s.steps);
            let label = p
                .dir
                .file_name()
                .map(|n| {
                    n.to_string_lossy()
                        .rsplit_once('-')
                        .map_or(String::new(), |x| x.0.to_string())
                })
                .unwrap_or_default();
            runs.insert(
                key.clone(),
                RunCost {
                    label,
                    dir: key,
                    steps,
                    wall_time_s: p.wall_time_s,
                },
            );
        }
    }
    Ok(Scorecard {
        program: Program::current(),
        hypothesis: h.name.clone(),
        origin: h.origin.clone(),
        description: h.description.clone(),
        basis: h.basis.clone(),
        overrides: Overrides {
            all: h.set.iter().chain(&args.overrides).cloned().collect(),
            iso: h.iso.clone(),
            laminate: h.laminate.clone(),
        },
        damage_threshold: phi_c,
        quick: depth == super::Depth::Quick,
        screen: depth == super::Depth::Screen,
        fig9_velocities_m_s: fig9,
        score: statements.iter().filter(|s| s.reproduced).count(),
        statements,
        limits: limit_table,
        runs: runs.into_values().collect(),
        runs_run_now,
        wall_time_s,
    })
}

/// A number for the Markdown table: 4 significant digits, "–" for NaN, "∞" for infinity.
fn num(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else if v.is_infinite() {
        "∞".into()
    } else if v == v.round() && v.abs() < 1e6 {
        format!("{v:.0}")
    } else {
        format!("{v:.4}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    }
}

/// `scorecard.md`.
pub fn markdown(c: &Scorecard) -> String {
    let mut md = format!(
        "# Scorecard: {}\n\n{}\n\n- basis: {}\n- overrides: all {:?}, isotropic {:?}, laminates {:?}\n- damage threshold φ_c = {}\n- {}\n- **{} of {} statements reproduced**\n- {} runs ({} run now), wall time of this invocation {:.0} s; written by {}\n\n",
        c.hypothesis,
        c.description,
        if c.basis.is_empty() { "–" } else { &c.basis },
        c.overrides.all,
        c.overrides.iso,
        c.overrides.laminate,
        c.damage_threshold,
        if c.screen {
            "SCREEN: the Table 1 cases (60 m/s) and statements 1–4 only, no ballistic limits".to_string()
        } else if c.quick {
            format!("QUICK scorecard: Fig. 9 at {:?} m/s only, ballistic limits to ±{} m/s", c.fig9_velocities_m_s, super::LIMIT_TOL.1)
        } else {
            format!("full scorecard: Fig. 9 at {:?} m/s, ballistic limits to ±{} m/s", c.fig9_velocities_m_s, super::LIMIT_TOL.0)
        },
        c.score,
        c.statements.len(),
        c.runs.len(),
        c.runs_run_now,
        c.wall_time_s,
        c.program.describe()
    );
    md.push_str("| # | statement | reproduced | numbers | rule |\n|---|---|---|---|---|\n");
    for s in &c.statements {
        let numbers: Vec<String> = s
            .numbers
            .iter()
            .map(|(k, v)| format!("{k} {}", num(*v)))
            .collect();
        md.push_str(&format!(
            "| {} | {} | {} | {}{} | {} |\n",
            s.id,
            s.text,
            if s.reproduced { "**yes**" } else { "no" },
            numbers.join("; "),
            s.missing
                .as_ref()
                .map_or(String::new(), |m| format!(" ({m})")),
            s.rule
        ));
    }
    if !c.limits.is_empty() {
        md.push_str("\n## Ballistic limits\n\n| plate | bracket (m/s) | Lambert–Jonas v_bl (m/s) | a | p | probes |\n|---|---|---|---|---|---|\n");
        for (name, l) in &c.limits {
            let f = l.lambert_jonas;
            md.push_str(&format!(
                "| {name} | {} – {}{} | {} | {} | {} | {} |\n",
                num(l.bracket_m_s[0]),
                num(l.bracket_m_s[1]),
                l.range_error
                    .as_ref()
                    .map_or(String::new(), |e| format!(" ({e})")),
                f.map_or("–".into(), |f| num(f.v_bl_m_s)),
                f.map_or("–".into(), |f| num(f.a)),
                f.map_or("–".into(), |f| num(f.p)),
                l.probes
            ));
        }
    }
    md.push_str("\n## Runs\n\n| run | steps | wall time (s) |\n|---|---|---|\n");
    for r in &c.runs {
        md.push_str(&format!(
            "| {} | {} | {:.1} |\n",
            r.label, r.steps, r.wall_time_s
        ));
    }
    md.push_str(&format!(
        "\nTotal run time {:.0} s over {} runs.\n",
        c.runs.iter().map(|r| r.wall_time_s).sum::<f64>(),
        c.runs.len()
    ));
    md
}

/// Writes `scorecard.json` and `scorecard.md` into `dir`, atomically.
pub fn write(dir: &Path, c: &Scorecard) -> Result<(), CliError> {
    let json = serde_json::to_vec_pretty(c).map_err(anyhow::Error::from)?;
    write_atomic(&dir.join("scorecard.json"), &json).context("cannot write scorecard.json")?;
    write_atomic(&dir.join("scorecard.md"), markdown(c).as_bytes())
        .context("cannot write scorecard.md")?;
    Ok(())
}
