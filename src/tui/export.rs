//! Writing an export folder from the explorer: heat maps as PNG with colour bars, `summary.json`,
//! `timeseries.csv` and a `preset.toml` that reproduces the run (`pdimpact run --preset …/preset.toml`).
//!
//! The folder is assembled under a hidden temporary name next to its final place and renamed when
//! complete, so `exports/<preset>-<timestamp>/` appears whole or not at all; each file inside is also
//! written atomically. In compare mode the two runs go to `pmb/` and `rate/` with a `difference.png`.
//!
//! At the live run's present the folder also holds `state.vtu`, the full node state (the runner's
//! capture, [`crate::runner::Command::ReportState`]). A past frame (scrubbed back, or a recorded run)
//! has only its maps and time series: the full state of a past instant is not kept, and its summary
//! would be the present's.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use super::app::{ExportJob, PastFrame};
use crate::config::Scenario;
use crate::export::labels;
use crate::export::maps::{
    cell_scale, delamination_figure, difference, edge_panel, face_panels, thin_stretch,
};
use crate::export::{write_atomic, Axes, ColorMap, Figure, MapPanel};
use crate::report;
use crate::runner::Report;
use crate::snapshot::Snapshot;

/// Default folder that export folders are created in (relative to the working directory).
pub const EXPORT_ROOT: &str = "exports";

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

/// Write one run's files into `dir` (which exists): maps, summary, time series, preset, and
/// `state.vtu` when the report carries the node state.
/// `go_on` is asked before each of the larger files (an abandoned export stops there).
fn write_part(
    dir: &Path,
    report: &Report,
    go_on: &dyn Fn() -> io::Result<()>,
) -> io::Result<Vec<String>> {
    let mut files = write_maps(dir, &report.snapshot, &report.scenario)?;
    go_on()?;
    report::write_summary(&dir.join("summary.json"), &report.summary)?;
    files.push("summary.json".to_string());
    files.extend(write_series_and_preset(
        dir,
        &report.snapshot,
        &report.scenario,
    )?);
    if let Some(state) = &report.state {
        go_on()?;
        let bytes = state.encode()?;
        write_atomic(&dir.join("state.vtu"), &bytes)?;
        files.push("state.vtu".to_string());
    }
    Ok(files)
}

/// Write a past frame's files into `dir`: maps, time series up to it, preset.
fn write_past(dir: &Path, past: &PastFrame) -> io::Result<Vec<String>> {
    let mut files = write_maps(dir, &past.snapshot, &past.scenario)?;
    files.extend(write_series_and_preset(
        dir,
        &past.snapshot,
        &past.scenario,
    )?);
    Ok(files)
}

/// The map PNGs of a snapshot.
fn write_maps(dir: &Path, s: &Snapshot, scenario: &Scenario) -> io::Result<Vec<String>> {
    let plies = labels::plies(&scenario.spec.material);
    let laminate = !plies.is_empty();
    let mut files = Vec::new();
    let scale = cell_scale(s.top.width.max(s.bottom.width));
    Figure::new()
        .row(face_panels(s, laminate, true), scale)
        .render()
        .write_png(&dir.join("faces.png"))?;
    files.push("faces.png".to_string());
    if let Some(panel) = edge_panel(s, scale, true) {
        Figure::new()
            .row(vec![panel], scale)
            .render()
            .write_png(&dir.join("edge.png"))?;
        files.push("edge.png".to_string());
    }
    if s.cross_section.width > 0 {
        let cross = &s.cross_section;
        let panel = MapPanel::damage("Cross-section y = 0", cross)
            .with_axes(Axes::section(cross))
            .stretched(thin_stretch(cross.height, scale));
        Figure::new()
            .row(vec![panel], scale)
            .render()
            .write_png(&dir.join("cross-section.png"))?;
        files.push("cross-section.png".to_string());
    }
    if let Some(figure) = delamination_figure(s, &scenario.source.label, &plies) {
        figure.write_png(&dir.join("delamination.png"))?;
        files.push("delamination.png".to_string());
    }
    Ok(files)
}

/// `timeseries.csv` up to the snapshot and the `preset.toml` that reproduces the run.
fn write_series_and_preset(
    dir: &Path,
    s: &Snapshot,
    scenario: &Scenario,
) -> io::Result<Vec<String>> {
    let mut files = Vec::new();
    report::write_timeseries(&dir.join("timeseries.csv"), &s.history)?;
    files.push("timeseries.csv".to_string());
    let toml = toml::to_string(&scenario.spec).map_err(io::Error::other)?;
    let header = format!(
        "# Exported by the pdimpact explorer from {} at t = {:.2} µs (step {}).\n\
         # Reproduce with: pdimpact run --preset preset.toml\n\n",
        scenario.source.label,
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
    let panel = |title: &str, grid| {
        MapPanel::damage(title, grid).with_map(ColorMap::Difference, (-1.0, 1.0), "rate − PMB")
    };
    Figure::new()
        .row(
            vec![
                panel("Top: rate − PMB damage", &top),
                panel("Bottom: rate − PMB damage", &bottom),
            ],
            cell_scale(top.width),
        )
        .render()
        .write_png(&dir.join("difference.png"))
}

/// Suffix of a folder being assembled: `.{name}.partial-{pid}`.
const PARTIAL: &str = ".partial-";

/// The process id in the name of a partial export folder (`.{name}.partial-{pid}`), if `name` is one.
fn partial_owner(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?;
    let (_, pid) = rest.rsplit_once(PARTIAL)?;
    pid.parse().ok()
}

/// Remove the partial export folders that processes which no longer exist left in `root` (a SIGKILL
/// or power loss during an export). Those of running explorers stay. Best effort.
fn remove_orphan_partials(root: &Path) {
    let Ok(entries) = fs::read_dir(root) else {
        return;
    };
    for entry in entries.flatten() {
        let Some(pid) = partial_owner(&entry.file_name().to_string_lossy()) else {
            continue;
        };
        if pid != std::process::id() && crate::atomic::process_is_gone(pid) {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

/// Write `job` into a new folder under `root` named `<name>-<timestamp>` (with `-2`, `-3`… if taken);
/// returns the folder. The folder is assembled as `.<name>-<timestamp>.partial-<pid>` and renamed
/// when complete; nothing is left behind on failure, or when `abandon` is set (checked between
/// files: the error is then [`io::ErrorKind::Interrupted`]). Partial folders of dead processes are
/// removed first.
pub fn write_export(
    root: &Path,
    job: &ExportJob,
    now: SystemTime,
    abandon: &AtomicBool,
) -> io::Result<PathBuf> {
    fs::create_dir_all(root)?;
    remove_orphan_partials(root);
    let stem = format!("{}-{}", job.name, timestamp(now));
    let mut name = stem.clone();
    let mut n = 2;
    while root.join(&name).exists() {
        name = format!("{stem}-{n}");
        n += 1;
    }
    let partial = root.join(format!(".{name}{PARTIAL}{}", std::process::id()));
    if partial.exists() {
        fs::remove_dir_all(&partial)?;
    }
    let go_on = || {
        if abandon.load(Ordering::SeqCst) {
            Err(io::Error::new(
                io::ErrorKind::Interrupted,
                "export abandoned",
            ))
        } else {
            Ok(())
        }
    };
    let result = (|| {
        fs::create_dir_all(&partial)?;
        for (label, report) in &job.parts {
            go_on()?;
            let dir = if label.is_empty() {
                partial.clone()
            } else {
                partial.join(label)
            };
            fs::create_dir_all(&dir)?;
            write_part(&dir, report, &go_on)?;
        }
        if let Some(past) = &job.past {
            go_on()?;
            write_past(&partial, past)?;
        }
        if let [(_, pmb), (_, rate)] = job.parts.as_slice() {
            go_on()?;
            write_difference(&partial, pmb, rate)?;
        }
        go_on()?;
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
}
