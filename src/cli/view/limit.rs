//! A ballistic-limit folder: its probes (`limit.json`) as a table, and residual against impact velocity
//! as a chart with the Lambert–Jonas fit; Enter opens a probe's run.

use std::path::Path;

use super::folder::{find_run, not_found};
use super::{read_json, with_overrides};
use crate::cli::ballistic::Limit;
use crate::cli::CliError;
use crate::tui::browse::{Chart, Column, Entry, Listing, Open, Series, SeriesKind};
use crate::tui::style::palette;

/// Points of the drawn fit curve.
const FIT_POINTS: u32 = 120;

/// Reads `dir/limit.json` (bad JSON is an input error naming the file).
pub fn read_limit(dir: &Path) -> Result<Limit, CliError> {
    read_json(dir, "limit.json", "a pdimpact ballistic limit")
}

/// The table of a ballistic-limit folder; `runs` is `--runs`.
pub fn listing(dir: &Path, runs: Option<&Path>) -> Result<Listing, CliError> {
    let limit = read_limit(dir)?;
    let mut notes = vec![(
        format!(
            "preset {}{}, searched {}–{} m/s to ±{} m/s",
            limit.preset,
            with_overrides(&limit.overrides),
            limit.range_m_s[0],
            limit.range_m_s[1],
            limit.tol_m_s
        ),
        false,
    )];
    match (limit.bracket_m_s, &limit.lambert_jonas) {
        (Some([lo, hi]), fit) => notes.push((
            format!(
                "limit between {lo} and {hi} m/s{}",
                fit.map_or(String::new(), |f| format!(
                    "; Lambert–Jonas v_bl {:.1} m/s (a {:.3}, p {:.2}, rms {:.2} m/s)",
                    f.v_bl_m_s, f.a, f.p, f.rms_m_s
                ))
            ),
            false,
        )),
        (None, _) => notes.push((
            limit
                .range_error
                .clone()
                .unwrap_or_else(|| "the range does not bracket the limit".into()),
            true,
        )),
    }
    if !limit.non_monotone_m_s.is_empty() {
        notes.push((
            format!(
                "not perforated above the bracket at {:?} m/s (a non-monotone response)",
                limit.non_monotone_m_s
            ),
            true,
        ));
    }
    let mut entries = Vec::new();
    for p in &limit.probes {
        let label = p.dir.file_name().map_or_else(
            || format!("{}", p.velocity_m_s),
            |n| n.to_string_lossy().into_owned(),
        );
        let (open, warn) = match find_run(&p.dir, dir, runs) {
            Some(d) => (Open::Run(d), false),
            None => (Open::Unavailable(not_found(&label, &p.dir, runs)), true),
        };
        entries.push(Entry {
            name: label.clone(),
            cells: vec![
                label,
                format!("{}", p.velocity_m_s),
                if p.perforated { "yes" } else { "no" }.into(),
                format!("{:.1}", p.residual_velocity_m_s),
                limit
                    .lambert_jonas
                    .filter(|_| p.perforated)
                    .map_or("–".into(), |f| {
                        format!("{:.1}", f.residual(p.velocity_m_s))
                    }),
                if warn { "run not found" } else { "" }.into(),
            ],
            warn,
            open,
        });
    }
    let scatter = |name: &str, perforated: bool, rgb| Series {
        name: name.into(),
        points: limit
            .probes
            .iter()
            .filter(|p| p.perforated == perforated)
            .map(|p| (p.velocity_m_s, p.residual_velocity_m_s))
            .collect(),
        kind: SeriesKind::Scatter,
        rgb,
    };
    let mut series = vec![
        scatter("perforated", true, palette::BROKEN),
        scatter("held", false, palette::PROJECTILE),
    ];
    if let Some(f) = limit.lambert_jonas {
        let (lo, hi) = (limit.range_m_s[0], limit.range_m_s[1]);
        series.push(Series {
            name: "fit".into(),
            points: (0..=FIT_POINTS)
                .map(|k| {
                    let v = lo + (hi - lo) * f64::from(k) / f64::from(FIT_POINTS);
                    (v, f.residual(v))
                })
                .collect(),
            kind: SeriesKind::Line,
            rgb: palette::EDGE,
        });
    }
    Ok(Listing {
        title: format!(
            "ballistic limit of {} ({} probes)",
            limit.preset,
            limit.probes.len()
        ),
        folder: dir.to_path_buf(),
        notes,
        columns: vec![
            Column::text("probe"),
            Column::number("v0", "m/s").keep(9),
            Column::text("perforated").short("perf.").keep(8),
            Column::number("v_res", "m/s").keep(7),
            Column::number("fit", "m/s").keep(4),
            Column::text("").keep(3),
        ],
        chart: Some(Chart {
            title: "Residual velocity".into(),
            x_label: "v0 m/s".into(),
            y_label: "v_res m/s".into(),
            series,
            entry_x: limit.probes.iter().map(|p| Some(p.velocity_m_s)).collect(),
        }),
        entries,
        start_pair: None,
    })
}
