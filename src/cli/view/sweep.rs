//! A sweep folder as a table: one row per point of `sweep.json` (its varied values, areas, residual
//! velocity, perforation) read from the point's own `summary.json`, so an interrupted sweep shows the
//! points it finished and names the others; the chart is the damaged area against the first varied key
//! (the paper's Fig. 9 for a velocity sweep).

use std::path::Path;

use super::{read_json, with_overrides};
use crate::cli::sweep::{SweepInfo, SWEEP_INFO};
use crate::cli::CliError;
use crate::export::tables::SummaryRecord;
use crate::tui::browse::{Chart, Column, Entry, Listing, Open, Series, SeriesKind};
use crate::tui::style::palette;

/// The key of the impact velocity (its column is written `v0 m/s`).
const VELOCITY_KEY: &str = "projectile.velocity_m_s";

/// Most lines of a two-key sweep's chart (one per value of the second key).
const MAX_LINES: usize = 6;

/// Reads `dir/sweep.json` (bad JSON is an input error naming the file).
pub fn read_info(dir: &Path) -> Result<SweepInfo, CliError> {
    read_json(dir, SWEEP_INFO, "a pdimpact sweep description")
}

/// The heading of a varied key (`v0 m/s`, `damping_s`), for the chart.
fn key_heading(key: &str) -> String {
    let c = key_column(key);
    if c.unit.is_empty() {
        c.name
    } else {
        format!("{} {}", c.name, c.unit)
    }
}

/// The column of a varied key: `v0 m/s` for the velocity, else the key's last part
/// (`damping_s`), kept long (they are what the sweep varies).
fn key_column(key: &str) -> Column {
    let column = if key == VELOCITY_KEY {
        Column::number("v0", "m/s")
    } else {
        Column::number(key.rsplit('.').next().unwrap_or(key), "")
    };
    column.keep(9)
}

/// How a point stands: its summary, or why there is none.
pub enum PointState {
    /// Finished (or interrupted / failed: the record says which).
    Done(Box<SummaryRecord>),
    /// No `summary.json`: not run, or stopped before it wrote anything.
    Missing,
    /// A `summary.json` that cannot be read.
    Unreadable(String),
}

/// The state of the run in `dir`.
pub fn point_state(dir: &Path) -> PointState {
    match SummaryRecord::read(dir) {
        Ok(s) => PointState::Done(Box::new(s)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => PointState::Missing,
        Err(e) => PointState::Unreadable(e.to_string()),
    }
}

/// The cells of a finished run: top, bottom, edge areas (mm²), residual velocity (m/s), perforated,
/// and its state (`done`, `interrupted at T µs`, `failed`).
pub fn result_cells(s: &SummaryRecord) -> (Vec<String>, bool) {
    let d = &s.damage;
    let state = if let Some(f) = &s.failure {
        format!("failed: {}", f.lines().next().unwrap_or_default())
    } else if s.interrupted {
        format!("interrupted at {:.1} µs", s.time_s * 1e6)
    } else {
        "done".into()
    };
    (
        vec![
            format!("{:.2}", d.top_area_mm2),
            format!("{:.2}", d.bottom_area_mm2),
            format!("{:.2}", d.edge_area_mm2),
            format!("{:.1}", s.projectile.v_final_m_s),
            if s.projectile.perforated { "yes" } else { "no" }.into(),
            state,
        ],
        !s.is_complete(),
    )
}

/// The columns of [`result_cells`]. In a narrow table the edge area goes first, then whether the
/// ball perforated (the residual velocity says as much), then the residual velocity; the state
/// (done, interrupted, failed) stays longest.
pub fn result_columns() -> Vec<Column> {
    vec![
        Column::number("top", "mm²").keep(7),
        Column::number("bottom", "mm²").short("bot").keep(7),
        Column::number("edge", "mm²").keep(2),
        Column::number("v_res", "m/s").keep(4),
        Column::text("perforated").short("perf.").keep(3),
        Column::text("state").keep(8),
    ]
}

/// The table of a sweep folder.
pub fn listing(dir: &Path) -> Result<Listing, CliError> {
    let info = read_info(dir)?;
    let keys: Vec<&str> = if info.vary.is_empty() {
        vec![VELOCITY_KEY]
    } else {
        info.vary.iter().map(|v| v.key.as_str()).collect()
    };
    let mut columns = vec![Column::text("point")];
    columns.extend(keys.iter().map(|k| key_column(k)));
    columns.extend(result_columns());
    let mut entries = Vec::new();
    let mut results = Vec::new();
    let mut missing = Vec::new();
    for p in &info.points {
        let point_dir = dir.join(&p.label);
        let values: Vec<String> = if p.values.is_empty() {
            vec![format!("{}", p.velocity_m_s)]
        } else {
            p.values.clone()
        };
        let mut cells = vec![p.label.clone()];
        cells.extend(values.iter().cloned());
        let (open, warn, summary) = match point_state(&point_dir) {
            PointState::Done(s) => {
                let (more, warn) = result_cells(&s);
                cells.extend(more);
                (Open::Run(point_dir), warn, Some(*s))
            }
            PointState::Missing => {
                missing.push(p.label.clone());
                cells.extend(["–", "–", "–", "–", "–"].map(String::from));
                cells.push("not run".into());
                let why = format!(
                    "{} has not run (no {}): run the same sweep command again to resume; finished points are skipped",
                    p.label,
                    point_dir.join("summary.json").display()
                );
                (Open::Unavailable(why), true, None)
            }
            PointState::Unreadable(e) => {
                cells.extend(["–", "–", "–", "–", "–"].map(String::from));
                cells.push("unreadable".into());
                (Open::Unavailable(e), true, None)
            }
        };
        results.push((values, summary));
        entries.push(Entry {
            name: p.label.clone(),
            cells,
            warn,
            open,
        });
    }
    let done = results.iter().filter(|(_, s)| s.is_some()).count();
    let mut notes = vec![(
        format!(
            "preset {}{}, damaged at φ ≥ {}; {} of {} points finished",
            info.preset,
            with_overrides(&info.overrides),
            info.damage_threshold,
            done,
            info.points.len()
        ),
        false,
    )];
    let interrupted: Vec<&str> = results
        .iter()
        .zip(&info.points)
        .filter(|((_, s), _)| s.as_ref().is_some_and(|s| !s.is_complete()))
        .map(|(_, p)| p.label.as_str())
        .collect();
    if !missing.is_empty() || !interrupted.is_empty() {
        let mut parts = Vec::new();
        if !missing.is_empty() {
            parts.push(format!("not run: {}", shorten(&missing)));
        }
        if !interrupted.is_empty() {
            let v: Vec<String> = interrupted.iter().map(|s| s.to_string()).collect();
            parts.push(format!("interrupted: {}", shorten(&v)));
        }
        notes.push((
            format!(
                "an unfinished sweep ({}); run the same sweep command again to resume",
                parts.join("; ")
            ),
            true,
        ));
    }
    let chart = chart(&info, &keys, &results);
    Ok(Listing {
        title: format!("sweep {} ({} points)", info.preset, info.points.len()),
        folder: dir.to_path_buf(),
        notes,
        columns,
        entries,
        chart: Some(chart),
        start_pair: None,
    })
}

/// At most six names, then how many more.
fn shorten(names: &[String]) -> String {
    if names.len() <= 6 {
        names.join(", ")
    } else {
        format!("{} and {} more", names[..6].join(", "), names.len() - 6)
    }
}

/// The damaged area against the first key (or the point number when it is not a number): top and
/// bottom for one key; top + bottom per value of the second key for two.
fn chart(
    info: &SweepInfo,
    keys: &[&str],
    results: &[(Vec<String>, Option<SummaryRecord>)],
) -> Chart {
    let numbers: Vec<Option<f64>> = results
        .iter()
        .map(|(values, _)| values.first().and_then(|v| v.parse().ok()))
        .collect();
    let by_number = numbers.iter().all(Option::is_some);
    let entry_x: Vec<Option<f64>> = numbers
        .iter()
        .enumerate()
        .map(|(i, x)| if by_number { *x } else { Some(i as f64) })
        .collect();
    let x_label = if by_number {
        key_heading(keys[0])
    } else {
        format!("point ({} in the table)", key_heading(keys[0]))
    };
    let point = |i: usize, f: &dyn Fn(&SummaryRecord) -> f64| {
        results[i]
            .1
            .as_ref()
            .map(|s| (entry_x[i].unwrap_or(0.0), f(s)))
    };
    let series = if keys.len() < 2 {
        let line = |name: &str, rgb, f: &dyn Fn(&SummaryRecord) -> f64| Series {
            name: name.into(),
            points: (0..results.len()).filter_map(|i| point(i, f)).collect(),
            kind: SeriesKind::Line,
            rgb,
        };
        vec![
            line("top", palette::BROKEN, &|s| s.damage.top_area_mm2),
            line("bottom", palette::BOTTOM, &|s| s.damage.bottom_area_mm2),
        ]
    } else {
        let colours = [
            palette::BROKEN,
            palette::BOTTOM,
            palette::EDGE,
            palette::PROJECTILE,
            palette::FORCE,
            palette::DAMPING,
        ];
        let second = &info.vary[1];
        second
            .values
            .iter()
            .take(MAX_LINES)
            .enumerate()
            .map(|(k, value)| Series {
                name: format!("{}={value}", key_heading(keys[1])),
                points: (0..results.len())
                    .filter(|&i| results[i].0.get(1) == Some(value))
                    .filter_map(|i| point(i, &|s| s.damage.top_area_mm2 + s.damage.bottom_area_mm2))
                    .collect(),
                kind: SeriesKind::Line,
                rgb: colours[k % colours.len()],
            })
            .collect()
    };
    Chart {
        title: if keys.len() < 2 {
            "Damaged area".into()
        } else {
            "Top + bottom".into()
        },
        x_label,
        y_label: "mm²".into(),
        series,
        entry_x,
    }
}
