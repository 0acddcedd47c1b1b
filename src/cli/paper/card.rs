//! `evidence.json` and the scorecard made from it (issue 20, item 1).
//!
//! A scored hypothesis writes `evidence.json`: what the runs measured (every number a rule reads), the
//! ballistic-limit searches, and which runs made it (by their labels in the store, the steps, the
//! cost and the commit of the binary that ran them). `scorecard.json` and `scorecard.md` are a pure
//! function of it and of the rules ([`card`]), so `pdimpact paper --rescore DIR` rewrites them from the
//! evidence alone and the CI test can check every committed card against its evidence. A card names
//! the rules version that decided it; it holds no path of the machine that ran it and no wall time of
//! the invocation, so the same evidence always gives the same bytes.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use anyhow::Context;
use serde::{Deserialize, Serialize};

use crate::cli::CliError;
use crate::export::write_atomic;
use crate::study::fit::LambertJonas;
use crate::study::outcome::End;
use crate::study::rules::{self, Case, Evidence, Statement};

/// `format` of `evidence.json`.
pub const EVIDENCE_FORMAT: &str = "pdimpact-paper-evidence/1";
/// File names.
pub const EVIDENCE: &str = "evidence.json";
/// The scorecard, JSON.
pub const CARD_JSON: &str = "scorecard.json";
/// The scorecard, Markdown.
pub const CARD_MD: &str = "scorecard.md";

/// Overrides of a scorecard, by group.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Overrides {
    /// Every case.
    pub all: Vec<String>,
    /// The isotropic plate.
    pub iso: Vec<String>,
    /// The laminates.
    pub laminate: Vec<String>,
}

/// The hypothesis a card scores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HypothesisInfo {
    /// Name (embedded name, file stem, or grid combination).
    pub name: String,
    /// `presets/hypotheses/NAME.toml`, or a file's name.
    pub source: String,
    /// One line.
    pub description: String,
    /// What supports it.
    pub basis: String,
    /// Overrides applied (hypothesis, `--set` and grid values).
    pub overrides: Overrides,
}

/// One plate's ballistic-limit search as the card reports it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitInfo {
    /// Range searched (m/s).
    pub range_m_s: [f64; 2],
    /// Half-width asked for (m/s).
    pub tol_m_s: f64,
    /// Highest stopped and lowest perforated velocity (m/s), when bracketed.
    pub bracket_m_s: Option<[f64; 2]>,
    /// Why it is not bracketed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_error: Option<String>,
    /// Lambert–Jonas fit.
    pub lambert_jonas: Option<LambertJonas>,
    /// Bounds of its search the fit sits on.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fit_at_bounds: Vec<String>,
    /// Probes that were run again for longer because the ball was still moving.
    #[serde(default)]
    pub extended: usize,
}

/// One run a card used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// Its folder in the store (`LABEL-DIGEST`): store-relative, the same on every machine.
    pub run: String,
    /// What it was for: a case label (`lam45-60`) or a limit probe (`lam45-v075`).
    pub role: String,
    /// Steps it ran.
    pub steps: u64,
    /// Its time step (s).
    pub dt_s: f64,
    /// Its run length (s).
    pub end_time_s: f64,
    /// The time it was read at (s).
    pub read_at_s: f64,
    /// Wall time of its time loop when it ran (s).
    pub wall_time_s: f64,
    /// Commit of the binary that ran it.
    pub commit: String,
}

/// `evidence.json`: everything a scorecard is made of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvidenceFile {
    /// [`EVIDENCE_FORMAT`].
    pub format: String,
    /// What was scored.
    pub hypothesis: HypothesisInfo,
    /// `full`, `quick` or `screen`.
    pub depth: String,
    /// When the runs were read: `end of each run`, `50us`, `1000steps`.
    pub reading: String,
    /// Threshold φ_c of every area.
    pub damage_threshold: f64,
    /// The numbers the rules read.
    pub evidence: Evidence,
    /// The limit searches, by plate.
    pub limits: BTreeMap<String, LimitInfo>,
    /// Every run used.
    pub runs: Vec<RunInfo>,
    /// Remarks on how the runs were made (e.g. a time step chosen as 0.8 Δt_crit).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// `scorecard.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scorecard {
    /// The rules that decided it ([`rules::version`]).
    pub rules_version: String,
    /// Commits of the binaries that made its runs.
    pub run_commits: Vec<String>,
    /// What was scored.
    pub hypothesis: HypothesisInfo,
    /// `full`, `quick` or `screen`.
    pub depth: String,
    /// When the runs were read.
    pub reading: String,
    /// Threshold φ_c.
    pub damage_threshold: f64,
    /// Fig. 9 velocities used (m/s).
    pub fig9_velocities_m_s: Vec<u32>,
    /// Statements reproduced.
    pub score: usize,
    /// Statements decided (15, or 4 in a screen).
    pub of: usize,
    /// The statements.
    pub statements: Vec<Statement>,
    /// How each case's ball ended: perforated, stopped or still moving, by case label.
    pub outcomes: BTreeMap<String, End>,
    /// The limit searches.
    pub limits: BTreeMap<String, LimitInfo>,
    /// Runs used and their cost.
    pub runs: Vec<RunInfo>,
    /// Sum of the runs' time loops (s).
    pub run_time_s: f64,
    /// Remarks.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// The scorecard of an evidence file under the current rules.
pub fn card(e: &EvidenceFile) -> Scorecard {
    let mut statements = rules::score(&e.evidence, e.damage_threshold);
    if e.depth == "screen" {
        statements.retain(|s| super::SCREEN_STATEMENTS.contains(&s.id));
    }
    let commits: BTreeSet<String> = e.runs.iter().map(|r| r.commit.clone()).collect();
    Scorecard {
        rules_version: rules::version(),
        run_commits: commits.into_iter().collect(),
        hypothesis: e.hypothesis.clone(),
        depth: e.depth.clone(),
        reading: e.reading.clone(),
        damage_threshold: e.damage_threshold,
        fig9_velocities_m_s: e.evidence.fig9_velocities.clone(),
        score: statements.iter().filter(|s| s.reproduced).count(),
        of: statements.len(),
        statements,
        outcomes: e
            .evidence
            .cases
            .iter()
            .map(|(k, o)| (k.clone(), o.end))
            .collect(),
        limits: e.limits.clone(),
        runs: e.runs.clone(),
        run_time_s: e.runs.iter().map(|r| r.wall_time_s).sum(),
        notes: e.notes.clone(),
    }
}

/// A number for the Markdown table: 4 significant digits, "–" for NaN, "∞" for infinity.
pub fn num(v: f64) -> String {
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
    let h = &c.hypothesis;
    let depth = match c.depth.as_str() {
        "screen" => {
            "SCREEN: the Table 1 cases (60 m/s) and statements 1–4 only, no ballistic limits"
                .to_string()
        }
        "quick" => format!(
            "QUICK scorecard: Fig. 9 at {:?} m/s only, ballistic limits to ±{} m/s",
            c.fig9_velocities_m_s,
            super::LIMIT_TOL.1
        ),
        _ => format!(
            "full scorecard: Fig. 9 at {:?} m/s, ballistic limits to ±{} m/s",
            c.fig9_velocities_m_s,
            super::LIMIT_TOL.0
        ),
    };
    let mut md = format!(
        "# Scorecard: {}\n\n{}\n\n- source: {}\n- basis: {}\n- overrides: all {:?}, isotropic {:?}, laminates {:?}\n- read at: {}\n- damage threshold φ_c = {}\n- {depth}\n- **{} of {} statements reproduced**\n- rules version {}; runs made by {}\n- {} runs, {:.0} s of time loops in all (the sum of the runs' own; a run shared with other cards is counted in each)\n\n",
        h.name,
        h.description,
        h.source,
        if h.basis.is_empty() { "–" } else { &h.basis },
        h.overrides.all,
        h.overrides.iso,
        h.overrides.laminate,
        c.reading,
        c.damage_threshold,
        c.score,
        c.of,
        c.rules_version,
        c.run_commits.join(", "),
        c.runs.len(),
        c.run_time_s,
    );
    for n in &c.notes {
        md.push_str(&format!("Note: {n}\n\n"));
    }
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
    md.push_str("\n## How each ball ended\n\n| case | outcome |\n|---|---|\n");
    let mut order: Vec<(&String, &End)> = c.outcomes.iter().collect();
    order.sort_by_key(|(k, _)| Case::parse(k));
    for (k, end) in order {
        md.push_str(&format!(
            "| {k} | {} |\n",
            match end {
                End::Perforated => "perforated",
                End::Stopped => "stopped (at rest or rebounding)",
                End::Moving => "not yet through: still moving into the plate when the run ended",
            }
        ));
    }
    if !c.limits.is_empty() {
        md.push_str("\n## Ballistic limits\n\nBrackets of decided outcomes: [highest velocity that stopped the ball, lowest that perforated].\n\n| plate | bracket (m/s) | Lambert–Jonas v_bl (m/s) | a | p | extended probes |\n|---|---|---|---|---|---|\n");
        for (name, l) in &c.limits {
            let f = l.lambert_jonas;
            md.push_str(&format!(
                "| {name} | {}{} | {} | {} | {}{} | {} |\n",
                l.bracket_m_s.map_or("–".into(), |[lo, hi]| format!(
                    "{} – {}",
                    num(lo),
                    num(hi)
                )),
                l.range_error
                    .as_ref()
                    .map_or(String::new(), |e| format!(" ({e})")),
                f.map_or("–".into(), |f| num(f.v_bl_m_s)),
                f.map_or("–".into(), |f| num(f.a)),
                f.map_or("–".into(), |f| num(f.p)),
                if l.fit_at_bounds.is_empty() {
                    String::new()
                } else {
                    format!(" (AT A BOUND: {})", l.fit_at_bounds.join("; "))
                },
                l.extended
            ));
        }
    }
    md.push_str("\n## Runs\n\n| run (store folder) | for | steps | Δt (s) | read at (µs) | wall time (s) | commit |\n|---|---|---|---|---|---|---|\n");
    for r in &c.runs {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.1} | {} |\n",
            r.run,
            r.role,
            r.steps,
            crate::config::num(r.dt_s),
            num(r.read_at_s * 1e6),
            r.wall_time_s,
            r.commit
        ));
    }
    md
}

/// Writes `scorecard.json` and `scorecard.md` of `e` into `dir`, atomically; returns the card.
pub fn write_card(dir: &Path, e: &EvidenceFile) -> Result<Scorecard, CliError> {
    let c = card(e);
    let mut json = serde_json::to_vec_pretty(&c).map_err(anyhow::Error::from)?;
    json.push(b'\n');
    write_atomic(&dir.join(CARD_JSON), &json).context("cannot write scorecard.json")?;
    write_atomic(&dir.join(CARD_MD), markdown(&c).as_bytes())
        .context("cannot write scorecard.md")?;
    Ok(c)
}

/// Writes `evidence.json` into `dir`, atomically.
pub fn write_evidence(dir: &Path, e: &EvidenceFile) -> Result<(), CliError> {
    let mut json = serde_json::to_vec_pretty(e).map_err(anyhow::Error::from)?;
    json.push(b'\n');
    write_atomic(&dir.join(EVIDENCE), &json).context("cannot write evidence.json")?;
    Ok(())
}

/// Reads `dir/evidence.json`; errors name the file.
pub fn read_evidence(dir: &Path) -> Result<EvidenceFile, CliError> {
    let path = dir.join(EVIDENCE);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
    let e: EvidenceFile = serde_json::from_str(&text)
        .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
    if e.format != EVIDENCE_FORMAT {
        return Err(CliError::Input(format!(
            "{}: format {:?}; this pdimpact reads {EVIDENCE_FORMAT:?}",
            path.display(),
            e.format
        )));
    }
    Ok(e)
}

/// The scorecard files `dir/evidence.json` gives under the current rules, as (file name, bytes).
pub fn rescored(dir: &Path) -> Result<Vec<(&'static str, Vec<u8>)>, CliError> {
    let e = read_evidence(dir)?;
    let c = card(&e);
    let mut json = serde_json::to_vec_pretty(&c).map_err(anyhow::Error::from)?;
    json.push(b'\n');
    Ok(vec![
        (CARD_JSON, json),
        (CARD_MD, markdown(&c).into_bytes()),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every card directory under `dir` (one holding `evidence.json` or `scorecard.json`), recursively.
    fn card_dirs(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        let mut entries: Vec<_> = entries.filter_map(Result::ok).map(|e| e.path()).collect();
        entries.sort();
        if dir.join(EVIDENCE).exists() || dir.join(CARD_JSON).exists() {
            out.push(dir.to_path_buf());
        }
        for e in entries.into_iter().filter(|e| e.is_dir()) {
            card_dirs(&e, out);
        }
    }

    /// The CI test of issue 20 item 1: every committed scorecard is what its committed evidence gives
    /// under the current rules, byte for byte, and all of them carry one rules version.
    #[test]
    fn every_committed_card_is_its_evidence_rescored_under_one_rules_version() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/paper-study");
        let mut dirs = Vec::new();
        card_dirs(&root, &mut dirs);
        assert!(!dirs.is_empty(), "no cards under {}", root.display());
        let mut versions = BTreeSet::new();
        for dir in &dirs {
            let name = dir.strip_prefix(&root).unwrap_or(dir).display().to_string();
            assert!(
                dir.join(EVIDENCE).is_file(),
                "{name}: a scorecard without evidence.json cannot be rescored"
            );
            for (file, bytes) in rescored(dir).unwrap_or_else(|e| panic!("{name}: {e}")) {
                let committed =
                    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{name}/{file}: {e}"));
                assert!(
                    committed == bytes,
                    "{name}/{file} differs from its evidence rescored under the current rules: run `pdimpact paper --rescore docs/paper-study/{name}`"
                );
            }
            let c = card(&read_evidence(dir).expect("evidence"));
            versions.insert(c.rules_version.clone());
            // No path of a machine in a committed result.
            for file in [EVIDENCE, CARD_JSON, CARD_MD] {
                let text = std::fs::read_to_string(dir.join(file)).expect("text");
                for bad in ["/work/", "/tmp/", "/home/"] {
                    assert!(!text.contains(bad), "{name}/{file} holds a path ({bad})");
                }
            }
        }
        assert_eq!(
            versions.len(),
            1,
            "the committed cards carry different rules versions: {versions:?}"
        );
        assert!(versions.contains(&rules::version()));
    }

    #[test]
    fn a_card_is_a_function_of_its_evidence() {
        let e = EvidenceFile {
            format: EVIDENCE_FORMAT.into(),
            hypothesis: HypothesisInfo {
                name: "t".into(),
                source: "t.toml".into(),
                description: "d".into(),
                basis: String::new(),
                overrides: Overrides {
                    all: vec![],
                    iso: vec![],
                    laminate: vec![],
                },
            },
            depth: "screen".into(),
            reading: "end of each run".into(),
            damage_threshold: 0.3,
            evidence: Evidence::default(),
            limits: BTreeMap::new(),
            runs: vec![],
            notes: vec![],
        };
        let (a, b) = (card(&e), card(&e));
        assert_eq!(a, b);
        assert_eq!(markdown(&a), markdown(&b));
        // A screen decides statements 1–4 only; with no cases every one is missing, none reproduced.
        assert_eq!(a.of, 4);
        assert_eq!(a.score, 0);
        assert!(a.statements.iter().all(|s| s.missing.is_some()));
        let dir = tempfile::tempdir().expect("dir");
        write_evidence(dir.path(), &e).expect("evidence");
        write_card(dir.path(), &e).expect("card");
        for (file, bytes) in rescored(dir.path()).expect("rescore") {
            assert_eq!(std::fs::read(dir.path().join(file)).expect("read"), bytes);
        }
    }
}
