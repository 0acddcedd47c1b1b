//! A paper scorecard folder: the statements of `scorecard.json` as a table (reproduced or not, the
//! paper's text); Enter opens a statement's cases — one row per case its numbers name, e.g.
//! `iso-60 edge` names the run `iso-60` — each opening its run, or the plate's ballistic-limit probes
//! for `iso limit …`. Two cases of a statement (PMB and rate, 60 and 100 m/s) can be put side by side.
//! The card names its runs by their folder in the store; they are looked for in `--runs DIR`, in
//! `DIR/runs` or in `runs/` of one of its two parents.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::folder::{find_run, not_found};
use super::limit;
use super::read_json;
use crate::cli::CliError;
use crate::tui::browse::{Column, Entry, Listing, Open};

/// A run of the scorecard: its store folder and what it was for (a case label or a limit probe).
#[derive(Debug, Deserialize)]
struct RunRef {
    run: PathBuf,
    role: String,
}

/// The hypothesis of a scorecard.
#[derive(Debug, Deserialize)]
struct Hypothesis {
    name: String,
    description: String,
}

/// A statement as `scorecard.json` records it (`study::rules::Statement`, whose numbers are written
/// as `null` when they are not finite, e.g. a ratio over an empty region).
#[derive(Debug, Deserialize)]
struct Statement {
    id: u32,
    text: String,
    reproduced: bool,
    rule: String,
    numbers: BTreeMap<String, Option<f64>>,
    #[serde(default)]
    missing: Option<String>,
}

/// The parts of `scorecard.json` the view shows.
#[derive(Debug, Deserialize)]
struct Card {
    hypothesis: Hypothesis,
    depth: String,
    score: usize,
    statements: Vec<Statement>,
    runs: Vec<RunRef>,
}

/// Reads `dir/scorecard.json` (bad JSON is an input error naming the file).
fn read_card(dir: &Path) -> Result<Card, CliError> {
    read_json(dir, "scorecard.json", "a pdimpact scorecard")
}

/// The numbers of a statement by the case they name (the first word of each number's name).
fn by_case(s: &Statement) -> BTreeMap<String, Vec<(String, Option<f64>)>> {
    let mut cases: BTreeMap<String, Vec<(String, Option<f64>)>> = BTreeMap::new();
    for (name, value) in &s.numbers {
        let (case, what) = name.split_once(' ').unwrap_or((name, ""));
        cases
            .entry(case.to_string())
            .or_default()
            .push((what.to_string(), *value));
    }
    cases
}

/// A number as the scorecard shows it: up to two decimals; `–` for none.
fn number(v: Option<f64>) -> String {
    let Some(v) = v else {
        return "–".into();
    };
    let t = format!("{v:.2}");
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The table of one statement's cases.
fn statement_listing(
    dir: &Path,
    card: &Card,
    s: &Statement,
    runs: Option<&Path>,
) -> Result<Listing, CliError> {
    let mut entries = Vec::new();
    for (case, numbers) in by_case(s) {
        let text: Vec<String> = numbers
            .iter()
            .map(|(what, v)| format!("{what} {}", number(*v)))
            .collect();
        let limit_dir = dir.join("limits").join(&case);
        let run = card.runs.iter().find(|r| r.role == case);
        let open = if let Some(r) = run {
            match find_run(&r.run, dir, runs) {
                Some(d) => Open::Run(d),
                None => Open::Unavailable(not_found(&case, &r.run, runs)),
            }
        } else if numbers.iter().any(|(w, _)| w.starts_with("limit"))
            && limit_dir.join("limit.json").is_file()
        {
            Open::Listing(Box::new(limit::listing(&limit_dir, runs)?))
        } else {
            Open::Unavailable(format!("{case}: no run of that name in the scorecard"))
        };
        let kind = match &open {
            Open::Run(_) => "run",
            Open::Listing(_) => "limit probes",
            Open::Unavailable(_) => "not found",
        };
        entries.push(Entry {
            name: case.clone(),
            warn: matches!(open, Open::Unavailable(_)),
            cells: vec![case, kind.into(), text.join(", ")],
            open,
        });
    }
    let mut notes = vec![
        (s.text.clone(), false),
        (format!("rule: {}", s.rule), false),
        (
            if s.reproduced {
                "reproduced".to_string()
            } else {
                "not reproduced".to_string()
            },
            !s.reproduced,
        ),
    ];
    if let Some(m) = &s.missing {
        notes.push((format!("undecided: {m}"), true));
    }
    Ok(Listing {
        title: format!("statement {} of {}", s.id, card.hypothesis.name),
        folder: dir.to_path_buf(),
        notes,
        columns: vec![
            Column::text("case"),
            Column::text("opens").keep(3),
            Column::text("numbers").keep(8),
        ],
        entries,
        chart: None,
        start_pair: None,
    })
}

/// The table of a scorecard folder; `runs` is `--runs`.
pub fn listing(dir: &Path, runs: Option<&Path>) -> Result<Listing, CliError> {
    let card = read_card(dir)?;
    let mut entries = Vec::new();
    for s in &card.statements {
        let sub = statement_listing(dir, &card, s, runs)?;
        let cases = sub.entries.len();
        entries.push(Entry {
            name: format!("statement {}", s.id),
            cells: vec![
                format!("{}", s.id),
                match (s.reproduced, &s.missing) {
                    (_, Some(_)) => "undecided",
                    (true, None) => "yes",
                    (false, None) => "no",
                }
                .into(),
                format!("{cases}"),
                s.text.clone(),
            ],
            warn: s.missing.is_some(),
            open: Open::Listing(Box::new(sub)),
        });
    }
    let missing_runs = card
        .runs
        .iter()
        .filter(|r| find_run(&r.run, dir, runs).is_none())
        .count();
    let mut notes = vec![(
        format!(
            "{}: {}{}",
            card.hypothesis.name,
            card.hypothesis.description,
            match card.depth.as_str() {
                "quick" => " (quick)",
                "screen" => " (screen)",
                _ => "",
            }
        ),
        false,
    )];
    if missing_runs > 0 {
        notes.push((
            format!(
                "{missing_runs} of its {} runs are not where it recorded them: give --runs DIR",
                card.runs.len()
            ),
            true,
        ));
    }
    Ok(Listing {
        title: format!(
            "scorecard {}: {} of {} reproduced",
            card.hypothesis.name,
            card.score,
            card.statements.len()
        ),
        folder: dir.to_path_buf(),
        notes,
        columns: vec![
            Column::number("#", ""),
            Column::text("reproduced").short("ok").keep(8),
            Column::number("cases", "").keep(3),
            Column::text("statement").keep(9),
        ],
        entries,
        chart: None,
        start_pair: None,
    })
}
