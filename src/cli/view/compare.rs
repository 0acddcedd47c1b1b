//! A compare folder: its runs (A and B, per velocity) as a table, opened side by side — the first pair
//! at once. `compare.csv` names the runs (case, preset folder, velocity); each run's numbers come from
//! its own `summary.json`, as for a sweep.

use std::path::{Path, PathBuf};

use super::folder::is_run;
use super::sweep::{point_state, result_cells, result_columns, PointState};
use crate::cli::sweep::velocity_label;
use crate::cli::CliError;
use crate::export::tables::{open_csv, CsvError};
use crate::tui::browse::{Chart, Column, Entry, Listing, Open, Series, SeriesKind};
use crate::tui::style::palette;

/// One run of `compare.csv`.
struct Row {
    case: String,
    name: String,
    velocity_m_s: f64,
}

/// The rows of `dir/compare.csv` (a malformed file is an input error naming it).
fn read_rows(dir: &Path) -> Result<Vec<Row>, CliError> {
    let path = dir.join("compare.csv");
    let bad = |why: String| CliError::Input(format!("{}: {why}", path.display()));
    let (mut reader, [cc, cp, cv]) =
        open_csv(&path, ["case", "preset", "velocity_m_s"]).map_err(|e| match e {
            CsvError::MissingColumn(_) => bad(format!("{e}: not a pdimpact compare table")),
            CsvError::Read(_) => bad(e.to_string()),
        })?;
    let mut rows = Vec::new();
    for (k, r) in reader.records().enumerate() {
        let r = r.map_err(|e| bad(e.to_string()))?;
        let v = r
            .get(cv)
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| bad(format!("row {}: velocity_m_s is not a number", k + 1)))?;
        rows.push(Row {
            case: r.get(cc).unwrap_or_default().to_string(),
            name: r.get(cp).unwrap_or_default().to_string(),
            velocity_m_s: v,
        });
    }
    if rows.is_empty() {
        return Err(bad("no runs in it".into()));
    }
    Ok(rows)
}

/// Where a run of the table is: `DIR/vXXX/NAME` (with `--velocities`) or `DIR/NAME`.
fn run_dir(dir: &Path, row: &Row) -> PathBuf {
    let by_velocity = dir.join(velocity_label(row.velocity_m_s)).join(&row.name);
    if is_run(&by_velocity) {
        by_velocity
    } else {
        dir.join(&row.name)
    }
}

/// The table of a compare folder; it opens on its first A | B pair.
pub fn listing(dir: &Path) -> Result<Listing, CliError> {
    let rows = read_rows(dir)?;
    let velocities: Vec<f64> = {
        let mut v: Vec<f64> = rows.iter().map(|r| r.velocity_m_s).collect();
        v.dedup();
        v
    };
    let several = velocities.len() > 1;
    let mut columns = vec![
        Column::text("run"),
        Column::text("case").keep(9),
        Column::number("v0", "m/s").keep(9),
    ];
    columns.extend(result_columns());
    let mut entries = Vec::new();
    let mut totals: Vec<(String, f64, Option<f64>)> = Vec::new();
    for row in &rows {
        let d = run_dir(dir, row);
        // Short names for the side-by-side titles: `A`, `B`, or `A v060` with several velocities.
        let name = if several {
            format!("{} {}", row.case, velocity_label(row.velocity_m_s))
        } else {
            row.case.clone()
        };
        let mut cells = vec![
            row.name.clone(),
            row.case.clone(),
            format!("{}", row.velocity_m_s),
        ];
        let (open, warn) = match point_state(&d) {
            PointState::Done(s) => {
                let (more, warn) = result_cells(&s);
                cells.extend(more);
                totals.push((
                    row.case.clone(),
                    row.velocity_m_s,
                    Some(s.damage.top_area_mm2 + s.damage.bottom_area_mm2),
                ));
                (Open::Run(d), warn)
            }
            PointState::Missing | PointState::Unreadable(_) => {
                cells.extend(["–", "–", "–", "–", "–", "missing"].map(String::from));
                totals.push((row.case.clone(), row.velocity_m_s, None));
                (
                    Open::Unavailable(format!(
                        "{}: no run in {}: run the same compare command again",
                        row.name,
                        d.display()
                    )),
                    true,
                )
            }
        };
        entries.push(Entry {
            name,
            cells,
            warn,
            open,
        });
    }
    let names = |case: &str| {
        rows.iter()
            .find(|r| r.case == case)
            .map_or(String::new(), |r| r.name.clone())
    };
    let notes = vec![(
        format!(
            "A = {}, B = {}; the difference maps are B − A{}",
            names("A"),
            names("B"),
            if several {
                format!(", at {} velocities", velocities.len())
            } else {
                String::new()
            }
        ),
        false,
    )];
    let chart = several.then(|| Chart {
        title: "Top + bottom".into(),
        x_label: "v0 m/s".into(),
        y_label: "mm²".into(),
        series: [("A", palette::PROJECTILE), ("B", palette::BROKEN)]
            .into_iter()
            .map(|(case, rgb)| Series {
                name: format!("{case} {}", names(case)),
                points: totals
                    .iter()
                    .filter(|t| t.0 == case)
                    .filter_map(|t| t.2.map(|a| (t.1, a)))
                    .collect(),
                kind: SeriesKind::Line,
                rgb,
            })
            .collect(),
        entry_x: rows.iter().map(|r| Some(r.velocity_m_s)).collect(),
    });
    let start_pair =
        (entries.len() >= 2 && entries[0].run_dir().is_some() && entries[1].run_dir().is_some())
            .then_some((0, 1));
    Ok(Listing {
        title: format!("compare {} vs {}", names("A"), names("B")),
        folder: dir.to_path_buf(),
        notes,
        columns,
        entries,
        chart,
        start_pair,
    })
}
