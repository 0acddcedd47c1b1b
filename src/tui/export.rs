//! Writing an export folder from the explorer: heat maps as PNG with colour bars, `summary.json`,
//! `timeseries.csv` and a `preset.toml` that reproduces the run (`pdimpact run --preset …/preset.toml`).
//!
//! Export folders go under `--exports DIR`, by default [`default_root`] (the XDG data folder, never
//! the working folder, which is the repository when the explorer is run from a clone). Each is named
//! after the case actually run ([`folder_name`]: the preset and the values that differ from it) and a
//! timestamp, and its `preset.toml` describes that case ([`describe`]), not the preset it came from.
//!
//! The folder is assembled under a hidden temporary name next to its final place and renamed when
//! complete, so `<name>-<timestamp>/` appears whole or not at all; each file inside is also written
//! atomically. In compare mode the two runs go to `pmb/` and `rate/` with a `difference.png`.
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
use crate::config::{self, Constitutive, MaterialSpec, Scenario};
use crate::export::labels;
use crate::export::maps::{
    cell_scale, delamination_figure, difference, edge_panel, face_panels, thin_stretch,
    time_caption,
};
use crate::export::{write_atomic, Axes, ColorMap, Figure, MapPanel};
use crate::report;
use crate::runner::Report;
use crate::snapshot::Snapshot;

/// The folder export folders go in when `--exports` is not given: `$XDG_DATA_HOME/pdimpact/exports`,
/// or `$HOME/.local/share/pdimpact/exports` (the XDG default). Not the working folder: run from a
/// clone, that is the repository. `None` when neither variable is set to an absolute path. `env`
/// reads a variable (tests pass their own).
pub fn default_root(env: &dyn Fn(&str) -> Option<String>) -> Option<PathBuf> {
    let absolute = |key: &str| env(key).map(PathBuf::from).filter(|p| p.is_absolute());
    absolute("XDG_DATA_HOME")
        .or_else(|| absolute("HOME").map(|h| h.join(".local").join("share")))
        .map(|d| d.join("pdimpact").join("exports"))
}

/// Overrides as `KEY=VALUE KEY=VALUE …`, as a user would type them.
fn joined(overrides: &[crate::config::Override]) -> String {
    overrides
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(" ")
}

/// The `--set` overrides of a scenario as `(key, value)`, the last of each key only (a later one
/// replaces an earlier), in the order they were given.
fn overridden(scenario: &Scenario) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for o in &scenario.source.overrides {
        let text = o.to_string();
        let (key, value) = text.split_once('=').unwrap_or((text.as_str(), ""));
        let (key, value) = (key.trim().to_string(), value.trim().to_string());
        out.retain(|(k, _)| *k != key);
        out.push((key, value));
    }
    out
}

/// Characters kept in folder names; the others become `_` (runs of them one `_`).
fn clean(text: &str) -> String {
    let mut out = String::new();
    for c in text.chars() {
        let keep = c.is_ascii_alphanumeric() || matches!(c, '-' | '+' | '.');
        if keep {
            out.push(c);
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_string()
}

/// A file-name-safe stem of a preset name or path: `lam45-100`, `my_case` for `cases/my case.toml`.
pub fn name_stem(preset: &str) -> String {
    Path::new(preset)
        .file_stem()
        .and_then(|s| s.to_str())
        .map(clean)
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "run".to_string())
}

/// Longest folder name stem (the timestamp comes on top), in characters.
const NAME_CHARS: usize = 96;

/// The name stem of an export folder: the preset's name, then one tag per value that differs from
/// the preset (`--set` overrides and the explorer's edits), e.g. `lam45-100-layup_0_90_3-v60-pmb` for
/// `[0/90]3` at 60 m/s with PMB bonds. Long names are cut ([`NAME_CHARS`]); `preset.toml` has it all.
pub fn folder_name(scenario: &Scenario) -> String {
    let mut name = name_stem(&scenario.name);
    for (key, value) in overridden(scenario) {
        let v = value.trim_matches('"');
        let tag = match key.as_str() {
            "projectile.velocity_m_s" => format!("v{v}"),
            "model.constitutive" => v.to_string(),
            "model.damping_s" => format!("chi{v}"),
            "material.layup" => format!("layup{v}"),
            "output.damage_threshold" => format!("phi{v}"),
            "run.end_time_s" => format!("end{v}s"),
            "run.dt_s" => format!("dt{v}"),
            other => format!("{}{v}", other.rsplit('.').next().unwrap_or(other)),
        };
        let tag = clean(&tag);
        if !tag.is_empty() {
            name.push('-');
            name.push_str(&tag);
        }
    }
    if name.chars().count() > NAME_CHARS {
        name = name.chars().take(NAME_CHARS).collect();
        name = name.trim_end_matches(['_', '-', '.']).to_string();
    }
    name
}

/// One line that says what was run: plate, material, ball, bonds, and where it came from, e.g.
/// `laminate [0/90]3 plate, radius 20 mm, 3 mm thick; ball 5 mm at 60 m/s; PMB bonds (preset
/// lam45-100 with material.layup="[0/90]3" …)`.
pub fn describe(scenario: &Scenario) -> String {
    let overrides = &scenario.source.overrides;
    let origin = if overrides.is_empty() {
        format!("{} as it is", scenario.source.label)
    } else {
        format!("{} with {}", scenario.source.label, joined(overrides))
    };
    format!("{} ({origin})", case_line(scenario))
}

/// The plate, material, ball and bonds of a case, e.g. `laminate [0/90]3 plate, radius 20 mm, 3 mm
/// thick; ball 5 mm at 60 m/s; PMB bonds`.
fn case_line(scenario: &Scenario) -> String {
    let spec = &scenario.spec;
    let g = &spec.geometry;
    let material = match &spec.material {
        MaterialSpec::Laminate(m) => format!("laminate {}", m.layup),
        MaterialSpec::Isotropic(_) => "isotropic".to_string(),
    };
    let ball = &spec.projectile;
    let bonds = match spec.model.constitutive {
        Constitutive::Pmb => "PMB bonds".to_string(),
        Constitutive::Rate => format!(
            "rate-dependent bonds, χ = {} s",
            config::num(spec.model.damping_s)
        ),
    };
    format!(
        "{material} plate, radius {} mm, {} mm thick; ball {} mm at {} m/s; {bonds}",
        config::num(g.radius_m * 1e3),
        config::num(g.thickness_m * 1e3),
        config::num(ball.radius_m * 1e3),
        config::num(ball.velocity_m_s),
    )
}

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
    let d = &s.current.damage;
    let mut faces = Figure::new()
        .caption(time_caption(&scenario.source.label, s))
        .caption(case_line(scenario));
    if !scenario.source.overrides.is_empty() {
        faces = faces.caption(format!(
            "values that differ from the preset: {}",
            joined(&scenario.source.overrides)
        ));
    }
    faces = faces.caption(format!(
        "damaged area (φ ≥ {}), both faces seen from above",
        d.threshold
    ));
    if laminate {
        faces = faces.caption(format!(
            "plies bottom (1) to top ({}): {}; fibre angles from +x towards +y",
            plies.len(),
            labels::stack(&plies)
        ));
    }
    faces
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
    // The description is of the case run, not of the preset it was edited from.
    let mut spec = scenario.spec.clone();
    spec.description = describe(scenario);
    let toml = toml::to_string(&spec).map_err(io::Error::other)?;
    let edits = if scenario.source.overrides.is_empty() {
        String::new()
    } else {
        format!(
            "# with the values that differ from it: {}\n",
            joined(&scenario.source.overrides)
        )
    };
    let header = format!(
        "# Exported by the pdimpact explorer from {} at t = {:.2} µs (step {}),\n\
         {edits}# every value below as run. Reproduce with: pdimpact run --preset preset.toml\n\n",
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

    /// The case: lam45-100 edited to `[0/90]3`, 60 m/s, PMB bonds.
    fn edited_lam45() -> Scenario {
        config::load_sets(
            "lam45-100",
            &[
                "material.layup=\"[0/90]3\"".to_string(),
                "projectile.velocity_m_s=60".to_string(),
                "model.constitutive=pmb".to_string(),
            ],
        )
        .expect("the edited case loads")
    }

    #[test]
    fn folders_are_named_after_the_case_run() {
        assert_eq!(
            folder_name(&edited_lam45()),
            "lam45-100-layup_0_90_3-v60-pmb"
        );
        let plain = config::load("lam45-100", &[]).unwrap();
        assert_eq!(folder_name(&plain), "lam45-100");
        // A later value of a key replaces the earlier (the form's edit after a --set).
        let twice = config::load_sets(
            "small-plate",
            &[
                "projectile.velocity_m_s=60".to_string(),
                "model.damping_s=2e-7".to_string(),
                "projectile.velocity_m_s=80".to_string(),
            ],
        )
        .unwrap();
        assert_eq!(folder_name(&twice), "small-plate-chi2e-7-v80");
    }

    #[test]
    fn the_description_is_of_the_case_run_not_of_its_preset() {
        let d = describe(&edited_lam45());
        assert!(
            d.starts_with("laminate [0/90]3 plate, radius 20 mm, 3 mm thick"),
            "{d}"
        );
        assert!(d.contains("ball 5 mm at 60 m/s; PMB bonds"), "{d}");
        assert!(d.contains("preset lam45-100 with material.layup"), "{d}");
        assert!(
            !d.contains("100 m/s") && !d.contains("rate-dependent"),
            "{d}"
        );
        let rate = describe(&config::load("small-plate", &[]).unwrap());
        assert!(rate.contains("rate-dependent bonds, χ = 1e-7 s"), "{rate}");
    }

    #[test]
    fn the_exported_preset_describes_and_reruns_the_edited_case() {
        let scenario = edited_lam45();
        let small = config::load("small-plate", &[]).unwrap();
        let snapshot = crate::runner::snapshot_after(&small, Some(1), 2, 1).unwrap();
        let dir = tempfile::tempdir().unwrap();
        write_series_and_preset(dir.path(), &snapshot, &scenario).unwrap();
        let path = dir.path().join("preset.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains("# with the values that differ from it: material.layup"),
            "{text}"
        );
        let back = config::load(&path.to_string_lossy(), &[]).unwrap();
        assert_eq!(back.spec.description, describe(&scenario));
        let mut expected = scenario.spec.clone();
        expected.description = describe(&scenario);
        assert_eq!(back.spec, expected, "the preset runs the case exported");
    }

    #[test]
    fn the_default_root_is_the_xdg_data_folder_never_the_working_folder() {
        let env = |vars: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                vars.iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        assert_eq!(
            default_root(&env(&[("HOME", "/home/ada")])),
            Some(PathBuf::from("/home/ada/.local/share/pdimpact/exports"))
        );
        assert_eq!(
            default_root(&env(&[("HOME", "/home/ada"), ("XDG_DATA_HOME", "/data")])),
            Some(PathBuf::from("/data/pdimpact/exports"))
        );
        // A relative XDG_DATA_HOME is ignored, as the XDG specification says.
        assert_eq!(
            default_root(&env(&[("HOME", "/home/ada"), ("XDG_DATA_HOME", "rel")])),
            Some(PathBuf::from("/home/ada/.local/share/pdimpact/exports"))
        );
        assert_eq!(default_root(&env(&[])), None);
    }

    #[test]
    fn timestamps_are_utc_civil_dates() {
        assert_eq!(timestamp(UNIX_EPOCH), "19700101-000000");
        let t = UNIX_EPOCH + Duration::from_secs(1_709_251_199); // 2024-02-29 23:59:59
        assert_eq!(timestamp(t), "20240229-235959");
    }
}
