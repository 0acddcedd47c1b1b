//! Writing an export folder from the explorer: heat maps as PNG with colour bars, `summary.json`,
//! `timeseries.csv` and a `preset.toml` that reproduces the run (`pdimpact run --preset …/preset.toml`).
//!
//! The folder is assembled under a hidden temporary name next to its final place and renamed when
//! complete, so `exports/<preset>-<timestamp>/` appears whole or not at all; each file inside is also
//! written atomically. In compare mode the two runs go to `pmb/` and `rate/` with a `difference.png`.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use super::app::{difference, ExportJob};
use crate::export::png::{render_heatmaps, write_png, HeatmapPng};
use crate::export::{write_atomic, ColorMap};
use crate::report;
use crate::runner::Report;
use crate::snapshot::Grid;

/// Default folder that export folders are created in (relative to the working directory).
pub const EXPORT_ROOT: &str = "exports";

/// Pixels per grid cell in the PNGs.
const SCALE_PX: u32 = 4;
/// Vertical stretch of the thin edge slice and cross-section images.
const THIN_STRETCH: usize = 4;

/// `YYYYMMDD-HHMMSS` (UTC) of a time, for folder names.
pub fn timestamp(now: SystemTime) -> String {
    let secs = now.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// A copy of `grid` with every row repeated `k` times (for thin grids in images).
fn stretch_rows(grid: &Grid, k: usize) -> Grid {
    let mut out = grid.clone();
    out.height = grid.height * k;
    out.cell_height_m = grid.cell_height_m / k as f64;
    out.values = (0..out.height)
        .flat_map(|r| {
            let row = r / k;
            grid.values[row * grid.width..(row + 1) * grid.width]
                .iter()
                .copied()
        })
        .collect();
    out
}

/// Damage panel of a grid.
fn damage_panel<'a>(title: &'a str, grid: &'a Grid) -> HeatmapPng<'a> {
    HeatmapPng {
        title,
        grid,
        map: ColorMap::Damage,
        range: (0.0, 1.0),
        unit_label: "damage φ",
    }
}

/// Write one run's files into `dir` (which exists).
fn write_part(dir: &Path, report: &Report) -> io::Result<Vec<String>> {
    let s = &report.snapshot;
    let d = &s.current.damage;
    let mut files = Vec::new();
    let top_title = format!("Top face {:.1} mm²", d.top_area_mm2);
    let bottom_title = format!("Bottom face {:.1} mm²", d.bottom_area_mm2);
    let faces = render_heatmaps(
        &[
            damage_panel(&top_title, &s.top),
            damage_panel(&bottom_title, &s.bottom),
        ],
        SCALE_PX,
    );
    write_png(&dir.join("faces.png"), &faces)?;
    files.push("faces.png".to_string());
    if s.edge.width > 0 {
        let edge = stretch_rows(&s.edge, THIN_STRETCH);
        let title = format!(
            "Edge slice 0-360° {:.1} mm² (z ×{THIN_STRETCH})",
            d.edge_area_mm2
        );
        write_png(
            &dir.join("edge.png"),
            &render_heatmaps(&[damage_panel(&title, &edge)], SCALE_PX),
        )?;
        files.push("edge.png".to_string());
    }
    if s.cross_section.width > 0 {
        let cross = stretch_rows(&s.cross_section, THIN_STRETCH);
        let title = format!("Cross-section y = 0 (z ×{THIN_STRETCH})");
        write_png(
            &dir.join("cross-section.png"),
            &render_heatmaps(&[damage_panel(&title, &cross)], SCALE_PX),
        )?;
        files.push("cross-section.png".to_string());
    }
    if !s.delamination.is_empty() {
        let titles: Vec<String> = s
            .delamination_mm2
            .iter()
            .enumerate()
            .map(|(k, a)| format!("{}|{} {a:.1} mm²", k + 1, k + 2))
            .collect();
        let panels: Vec<HeatmapPng> = s
            .delamination
            .iter()
            .zip(&titles)
            .map(|(g, t)| HeatmapPng {
                title: t,
                grid: g,
                map: ColorMap::Damage,
                range: (0.0, 1.0),
                unit_label: "broken",
            })
            .collect();
        write_png(
            &dir.join("delamination.png"),
            &render_heatmaps(&panels, SCALE_PX),
        )?;
        files.push("delamination.png".to_string());
    }
    report::write_summary(&dir.join("summary.json"), &report.summary)?;
    files.push("summary.json".to_string());
    report::write_timeseries(&dir.join("timeseries.csv"), &s.history)?;
    files.push("timeseries.csv".to_string());
    let toml = toml::to_string(&report.scenario.spec).map_err(io::Error::other)?;
    let header = format!(
        "# Exported by the pdimpact explorer from {} at t = {:.2} µs (step {}).\n\
         # Reproduce with: pdimpact run --preset preset.toml\n\n",
        report.scenario.source.label,
        s.time_s * 1e6,
        s.step
    );
    write_atomic(
        &dir.join("preset.toml"),
        format!("{header}{toml}").as_bytes(),
    )?;
    files.push("preset.toml".to_string());
    Ok(files)
}

/// The rate − PMB difference maps of two reports.
fn write_difference(dir: &Path, pmb: &Report, rate: &Report) -> io::Result<()> {
    let (a, b) = (&pmb.snapshot, &rate.snapshot);
    let (Some(top), Some(bottom)) = (difference(&a.top, &b.top), difference(&a.bottom, &b.bottom))
    else {
        return Ok(());
    };
    let panel = |title, grid| HeatmapPng {
        title,
        grid,
        map: ColorMap::Difference,
        range: (-1.0, 1.0),
        unit_label: "rate − PMB",
    };
    let img = render_heatmaps(
        &[
            panel("Top: rate − PMB damage", &top),
            panel("Bottom: rate − PMB damage", &bottom),
        ],
        SCALE_PX,
    );
    write_png(&dir.join("difference.png"), &img)
}

/// Write `job` into a new folder under `root` named `<name>-<timestamp>` (with `-2`, `-3`… if taken);
/// returns the folder. Nothing is left behind on failure.
pub fn write_export(root: &Path, job: &ExportJob, now: SystemTime) -> io::Result<PathBuf> {
    fs::create_dir_all(root)?;
    let stem = format!("{}-{}", job.name, timestamp(now));
    let mut name = stem.clone();
    let mut n = 2;
    while root.join(&name).exists() {
        name = format!("{stem}-{n}");
        n += 1;
    }
    let partial = root.join(format!(".{name}.partial"));
    if partial.exists() {
        fs::remove_dir_all(&partial)?;
    }
    let result = (|| {
        fs::create_dir_all(&partial)?;
        for (label, report) in &job.parts {
            let dir = if label.is_empty() {
                partial.clone()
            } else {
                partial.join(label)
            };
            fs::create_dir_all(&dir)?;
            write_part(&dir, report)?;
        }
        if let [(_, pmb), (_, rate)] = job.parts.as_slice() {
            write_difference(&partial, pmb, rate)?;
        }
        let target = root.join(&name);
        fs::rename(&partial, &target)?;
        Ok(target)
    })();
    if result.is_err() {
        let _ = fs::remove_dir_all(&partial);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn timestamps_are_utc_civil_dates() {
        assert_eq!(timestamp(UNIX_EPOCH), "19700101-000000");
        let t = UNIX_EPOCH + Duration::from_secs(1_709_251_199); // 2024-02-29 23:59:59
        assert_eq!(timestamp(t), "20240229-235959");
    }

    #[test]
    fn stretching_repeats_rows() {
        let mut g = Grid::empty(2, 2, 1.0, 1.0);
        g.values = vec![1.0, 2.0, 3.0, 4.0];
        let s = stretch_rows(&g, 2);
        assert_eq!(s.height, 4);
        assert_eq!(s.values, vec![1.0, 2.0, 1.0, 2.0, 3.0, 4.0, 3.0, 4.0]);
    }
}
