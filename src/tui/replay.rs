//! A recorded run in the explorer (`pdimpact view RUN_DIR` on a run folder): the live layout drawn from
//! the folder's files, at the run's last sample, with every sample reachable by scrubbing.
//!
//! # API (called by `pdimpact view`)
//!
//! - [`open_run`]`(dir, theme) -> Result<App, ReplayError>`: read `manifest.json` (the case),
//!   `summary.json` (how the run ended, lattice facts) and `frames.bin` (every sample's maps,
//!   [`Frames`]); the app shows the last frame. Nothing is written into `dir`. A folder that is not a
//!   run folder, or lacks one of the three files, is an error saying what is missing.
//! - [`run`]`(options, dir)`: [`open_run`], then the explorer's event loop
//!   ([`super::event_loop::drive`]) until the user quits. A command that must exit with status 2 on a
//!   bad folder calls [`open_run`] itself (before the terminal is taken over), maps the
//!   [`ReplayError`] to its input error, and then [`super::event_loop::drive`]s the app. The run keys (space, `.`, `c`) say how
//!   to run the case again, and `r` runs it live with the form's edits (the recorded run is then no
//!   longer shown); `e` exports the maps of the frame shown into the `--exports` folder.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::app::{App, Recorded};
use super::event_loop::{drive, Options};
use super::history::Timeline;
use super::theme::Theme;
use crate::export::frames::FRAMES_FILE;
use crate::export::manifest::MANIFEST;
use crate::export::tables::SUMMARY;
use crate::export::{read_manifest, Frames, FramesError};
use crate::runner::{RunFailure, RunInfo, RunState};

/// Why a folder cannot be viewed as a run.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The folder does not exist or is not a folder.
    #[error("{dir}: no such folder")]
    NoFolder {
        /// The path given.
        dir: String,
    },
    /// Files a run folder has are missing.
    #[error("{dir} is not a complete pdimpact run folder: it has no {missing}{hint}")]
    Missing {
        /// The folder.
        dir: String,
        /// The missing names, listed.
        missing: String,
        /// What to do about it.
        hint: String,
    },
    /// A file is there but cannot be used.
    #[error("{0}")]
    Unreadable(String),
    /// `frames.bin` cannot be read.
    #[error(transparent)]
    Frames(#[from] FramesError),
}

/// Open the run folder `dir` as a recorded-run app (see the module documentation).
pub fn open_run(dir: &Path, theme: Theme) -> Result<App, ReplayError> {
    let shown = dir.display().to_string();
    if !dir.is_dir() {
        return Err(ReplayError::NoFolder { dir: shown });
    }
    let missing: Vec<&str> = [MANIFEST, SUMMARY, FRAMES_FILE]
        .into_iter()
        .filter(|f| !dir.join(f).is_file())
        .collect();
    if !missing.is_empty() {
        let hint = if missing == [FRAMES_FILE] {
            format!(
                " (it was written with --no-frames or by a pdimpact before frames: `pdimpact run --from {shown} --out DIR` runs the case again with them)"
            )
        } else {
            String::new()
        };
        return Err(ReplayError::Missing {
            dir: shown,
            missing: missing.join(", "),
            hint,
        });
    }
    let stored = read_manifest(dir).map_err(|e| ReplayError::Unreadable(e.to_string()))?;
    let label = dir.join(MANIFEST).display().to_string();
    let mut scenario = stored
        .scenario(&label, &[])
        .map_err(|e| ReplayError::Unreadable(e.to_string()))?;
    // The stored preset has the run's overrides applied; they are kept as its source's, so that an
    // export of the recorded run is named and described after them (`tui::export::folder_name`).
    scenario.source.overrides = crate::config::Override::parse_all(&stored.case.overrides)
        .map_err(|e| ReplayError::Unreadable(e.to_string()))?;
    let summary_path = dir.join(SUMMARY);
    let summary: serde_json::Value =
        crate::input_file::read_text(&summary_path, crate::input_file::DOCUMENT_CAP)
            .map_err(|e| e.to_string())
            .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
            .map_err(|e| ReplayError::Unreadable(format!("{}: {e}", summary_path.display())))?;
    let frames = Frames::open(dir)?;
    if frames.is_empty() {
        return Err(ReplayError::Unreadable(format!(
            "{}: the file holds no frame",
            dir.join(FRAMES_FILE).display()
        )));
    }
    let frames_bytes = std::fs::metadata(dir.join(FRAMES_FILE)).map_or(0, |m| m.len());
    let number = |key: &str| summary.get(key).and_then(serde_json::Value::as_f64);
    let interrupted = summary
        .get("interrupted")
        .and_then(serde_json::Value::as_bool)
        .unwrap_or(false);
    let failure = summary
        .get("failure")
        .and_then(serde_json::Value::as_str)
        .map(str::to_string);
    let info = RunInfo {
        preset: scenario.name.clone(),
        nodes: number("nodes").unwrap_or(0.0) as usize,
        bonds: number("bonds").unwrap_or(0.0) as usize,
        threads: number("threads").unwrap_or(0.0) as usize,
        dt_crit_s: number("dt_crit_s").unwrap_or(f64::NAN),
        total_steps: crate::sim::total_steps(frames.end_time_s(), frames.dt_s()),
        build_time_s: 0.0,
    };
    let last = frames.len() - 1;
    let snapshot = Arc::new(frames.snapshot(last)?);
    let n = frames.len();
    let mut app = App::new(
        theme,
        &stored.case.name,
        &stored.case.overrides,
        scenario.clone(),
    );
    app.main.snapshot = Some(snapshot);
    app.main.info = Some(Arc::new(info));
    app.main.wants_running = false;
    app.main.state = match &failure {
        Some(f) => RunState::Failed(RunFailure {
            field: None,
            message: f.clone(),
        }),
        None => RunState::Finished,
    };
    app.timeline = Timeline::Recorded(Arc::new(frames));
    let how = match (&failure, interrupted) {
        (Some(_), _) => " (the run failed)",
        (None, true) => " (the run was interrupted here)",
        _ => "",
    };
    app.notice = Some(super::app::Notice {
        text: format!(
            "recorded run {shown}{how}: ← → Home End step through its {n} samples; Enter edits a \
             value, r runs the case live with the edits"
        ),
        error: false,
    });
    app.recorded = Some(Recorded {
        dir: PathBuf::from(dir),
        frames_bytes,
        interrupted,
        failure,
    });
    Ok(app)
}

/// Open the run folder `dir` in the terminal until the user quits (see the module documentation).
pub fn run(options: &Options, dir: &Path) -> anyhow::Result<()> {
    let theme = Theme::new(options.depth).with_glyphs(options.glyphs);
    let app = open_run(dir, theme)?;
    drive(options, app)
}
