//! `manifest.json`: everything needed to know what a result folder contains and to re-run it bit for
//! bit (`pdimpact run --from DIR`).
//!
//! It records the resolved preset (every parameter after defaults, both as a JSON object to read and as
//! the TOML text that `--from` parses back), the derived material constants, the time step and its
//! stability limits, the program version and git commit, the thread count and the wall time. The TOML
//! copy is what is parsed on re-run: TOML floats are written in Rust's shortest round-trip form and read
//! back exactly, and parsing it goes through the same validation as any preset.

use std::io;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::atomic::write_atomic;
use crate::config::{self, ConfigError, Override, PresetFile, Scenario};
use crate::input_file::{read_text, DOCUMENT_CAP};
pub use crate::model::lattice::NODE_ORDER;
use crate::model::Constants;

/// File name of the manifest in a result folder.
pub const MANIFEST: &str = "manifest.json";
/// Identifies the manifest layout; bumped when fields change meaning.
pub const FORMAT: &str = "pdimpact-manifest/1";

/// The program that wrote a result.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Program {
    /// Always "pdimpact".
    pub name: String,
    /// `CARGO_PKG_VERSION` at build time.
    pub version: String,
    /// `git rev-parse --short HEAD` at build time, or "unknown" (see `build.rs`).
    pub git_commit: String,
}

impl Program {
    /// This binary.
    pub fn current() -> Program {
        Program {
            name: env!("CARGO_PKG_NAME").to_string(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit: git_commit().to_string(),
        }
    }

    /// "pdimpact 0.1.0 (1fd9fd9)".
    pub fn describe(&self) -> String {
        format!("{} {} ({})", self.name, self.version, self.git_commit)
    }
}

/// The commit this binary was built from, or "unknown".
pub fn git_commit() -> &'static str {
    match option_env!("PDIMPACT_GIT_COMMIT") {
        Some(c) => c,
        None => "unknown",
    }
}

/// Which case a result is, as the user named it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CaseInfo {
    /// Preset name or file path given to `--preset`.
    pub name: String,
    /// Where the preset text came from (`preset NAME` or the path).
    pub source: String,
    /// The `--set` overrides applied on top, in order (already folded into the preset below).
    pub overrides: Vec<String>,
}

/// Time step and stability figures (docs/MODEL.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeStep {
    /// Δt used (s).
    pub dt_s: f64,
    /// Damped critical step (s).
    pub dt_crit_s: f64,
    /// Eq. 14 estimate (s).
    pub dt_eq14_s: f64,
    /// Largest angular frequency of the bond set (rad/s).
    pub omega_max_rad_s: f64,
}

/// How the run went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// Nodes of the lattice.
    pub nodes: usize,
    /// Bonds, each counted once.
    pub bonds: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time reached (s).
    pub time_s: f64,
    /// Planned end time (s).
    pub end_time_s: f64,
    /// Worker threads (results do not depend on it).
    pub threads: usize,
    /// Wall time of the time loop (s).
    pub wall_time_s: f64,
    /// Wall time from loading the case to the last file written (s).
    pub total_wall_time_s: f64,
    /// Seconds since 1970-01-01 UTC when the run started.
    pub started_unix_s: u64,
    /// Stopped by the user before the end.
    pub interrupted: bool,
    /// Why the run failed, if it did.
    pub failure: Option<String>,
}

/// The whole `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Manifest<'a> {
    /// [`FORMAT`].
    pub format: &'static str,
    /// The program that wrote the result.
    pub program: Program,
    /// Order of the node rows in `damage.csv` and `final.vtu` ([`NODE_ORDER`]).
    pub node_order: &'static str,
    /// The case as the user named it.
    pub case: CaseInfo,
    /// Every parameter after defaults.
    pub preset: &'a PresetFile,
    /// The same preset as TOML text: `run --from` parses this.
    pub preset_toml: String,
    /// Derived material constants (micromoduli, critical stretches, …).
    pub constants: &'a Constants,
    /// Time step and stability limits.
    pub time_step: TimeStep,
    /// How the run went.
    pub run: RunInfo,
    /// Files of the result folder, relative to it.
    pub files: Vec<String>,
}

/// The resolved preset of a scenario as TOML text that [`config::parse`] reads back to the same
/// [`PresetFile`].
pub fn preset_toml(spec: &PresetFile) -> io::Result<String> {
    toml::to_string(spec).map_err(io::Error::other)
}

/// Writes `manifest.json` into `dir`, atomically.
pub fn write_manifest(dir: &Path, manifest: &Manifest) -> io::Result<()> {
    let json = serde_json::to_vec_pretty(manifest).map_err(io::Error::other)?;
    write_atomic(&dir.join(MANIFEST), &json)
}

/// What a stored manifest says about its case: enough to rebuild it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct StoredCase {
    /// The program that wrote it.
    pub program: Program,
    /// Order of its node rows; `None` in folders written before the field existed (v0.1, whose order
    /// was x, then y, then z).
    #[serde(default)]
    pub node_order: Option<String>,
    /// The case as the user named it.
    pub case: CaseInfo,
    /// The resolved preset as TOML.
    pub preset_toml: String,
}

/// Why a result folder's manifest cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// No manifest, or it cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The manifest's path.
        path: String,
        /// The I/O error.
        #[source]
        source: io::Error,
    },
    /// Not JSON, or not a pdimpact manifest.
    #[error("{path} is not a pdimpact manifest: {message}")]
    Invalid {
        /// The manifest's path.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// The stored preset does not validate (e.g. written by a version with other fields).
    #[error(transparent)]
    Preset(#[from] ConfigError),
}

/// Reads `dir/manifest.json`.
pub fn read_manifest(dir: &Path) -> Result<StoredCase, ManifestError> {
    let path = dir.join(MANIFEST);
    let label = path.display().to_string();
    let text = read_text(&path, DOCUMENT_CAP).map_err(|source| ManifestError::Read {
        path: label.clone(),
        source,
    })?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| ManifestError::Invalid {
            path: label.clone(),
            message: e.to_string(),
        })?;
    if value.get("format").and_then(|f| f.as_str()) != Some(FORMAT) {
        return Err(ManifestError::Invalid {
            path: label,
            message: format!("expected \"format\": \"{FORMAT}\""),
        });
    }
    serde_json::from_value(value).map_err(|e| ManifestError::Invalid {
        path: label,
        message: e.to_string(),
    })
}

impl StoredCase {
    /// Whether its `damage.csv` and `final.vtu` list nodes in this program's order ([`NODE_ORDER`]).
    pub fn same_node_order(&self) -> bool {
        self.node_order.as_deref() == Some(NODE_ORDER)
    }

    /// The scenario of the stored case with `overrides` applied on top (none reproduces it exactly);
    /// errors point at `label` (e.g. `DIR/manifest.json`).
    pub fn scenario(&self, label: &str, overrides: &[Override]) -> Result<Scenario, ConfigError> {
        config::parse(label, &self.case.name, &self.preset_toml, overrides)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preset_toml_parses_back_to_the_same_preset() {
        for name in config::presets::names() {
            let s = config::load_sets(name, &["projectile.velocity_m_s=123.456789"])
                .expect("embedded preset");
            let text = preset_toml(&s.spec).expect("toml");
            let back = config::parse("m", name, &text, &[]).expect("parses back");
            assert_eq!(back.spec, s.spec, "{name}");
        }
    }

    #[test]
    fn awkward_floats_survive_the_toml_copy() {
        let mut s = config::load("small-plate", &[]).expect("preset");
        s.spec.projectile.velocity_m_s = 0.1 + 0.2;
        s.spec.model.damping_s = 1.0 / 3.0 * 1e-7;
        s.spec.projectile.gap_m = 5e-5 * (1.0 + f64::EPSILON);
        let text = preset_toml(&s.spec).expect("toml");
        let back = config::parse("m", "x", &text, &[]).expect("parses back");
        assert_eq!(back.spec, s.spec);
    }

    #[test]
    fn git_commit_is_short_hex_or_unknown() {
        // A build of uncommitted changes says so (build.rs): `COMMIT-dirty`.
        let c = git_commit();
        let hex = c.strip_suffix("-dirty").unwrap_or(c);
        assert!(
            c == "unknown" || (hex.len() >= 4 && hex.chars().all(|ch| ch.is_ascii_hexdigit())),
            "{c}"
        );
    }
}
