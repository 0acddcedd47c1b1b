//! Hypotheses of `pdimpact paper`: small TOML files of preset overrides for what the paper left
//! unstated, in `presets/hypotheses/` (embedded) or anywhere on disk.
//!
//! ```toml
//! description = "one line for `pdimpact paper --list`"
//! basis = "why: the sentence of the paper, or the user's habit, that supports it"
//! set = ["projectile.penalty_n_m2=2.5e8"]      # every case
//! [iso]
//! set = ["run.end_time_s=2e-4"]                # the isotropic plate only
//! [laminate]
//! set = ["material.alpha=0.25"]                # the two laminates only
//! [score]
//! damage_threshold = 0.1                       # presentation only: rescoring, no new runs
//! run_length_us = 50                           # a reading: score every run at 50 µs (or
//! # run_length_steps = 1000                    #   after 1,000 steps), from longer runs' frames
//! ```
//!
//! A reading costs no runs when a longer run of the case is in the store: a run's frames and time
//! series up to t are the same bits as those of a run that ends at t (issue 20, item 3).

use serde::Deserialize;

use crate::cli::CliError;

/// (name, TOML text) of every embedded hypothesis, in display order.
pub const HYPOTHESES: &[(&str, &str)] = &[
    (
        "defaults",
        include_str!("../../../presets/hypotheses/defaults.toml"),
    ),
    (
        "phi-0.1",
        include_str!("../../../presets/hypotheses/phi-0.1.toml"),
    ),
    (
        "phi-0.5",
        include_str!("../../../presets/hypotheses/phi-0.5.toml"),
    ),
    (
        "penalty-x0.01",
        include_str!("../../../presets/hypotheses/penalty-x0.01.toml"),
    ),
    (
        "penalty-x0.1",
        include_str!("../../../presets/hypotheses/penalty-x0.1.toml"),
    ),
    (
        "penalty-x10",
        include_str!("../../../presets/hypotheses/penalty-x10.toml"),
    ),
    (
        "kinematic",
        include_str!("../../../presets/hypotheses/kinematic.toml"),
    ),
    (
        "lammps-indent-1000",
        include_str!("../../../presets/hypotheses/lammps-indent-1000.toml"),
    ),
    (
        "lammps-indent-2000",
        include_str!("../../../presets/hypotheses/lammps-indent-2000.toml"),
    ),
    (
        "lammps-indent-kp-1000",
        include_str!("../../../presets/hypotheses/lammps-indent-kp-1000.toml"),
    ),
    (
        "alpha-0.25",
        include_str!("../../../presets/hypotheses/alpha-0.25.toml"),
    ),
    (
        "run-50us",
        include_str!("../../../presets/hypotheses/run-50us.toml"),
    ),
    (
        "run-100us",
        include_str!("../../../presets/hypotheses/run-100us.toml"),
    ),
    (
        "run-150us",
        include_str!("../../../presets/hypotheses/run-150us.toml"),
    ),
    (
        "clamp-a",
        include_str!("../../../presets/hypotheses/clamp-a.toml"),
    ),
    (
        "clamp-2delta",
        include_str!("../../../presets/hypotheses/clamp-2delta.toml"),
    ),
    (
        "clamp-a-run-100us",
        include_str!("../../../presets/hypotheses/clamp-a-run-100us.toml"),
    ),
    (
        "clamp-a-alpha-0.25",
        include_str!("../../../presets/hypotheses/clamp-a-alpha-0.25.toml"),
    ),
    (
        "clamp-outside",
        include_str!("../../../presets/hypotheses/clamp-outside.toml"),
    ),
    (
        "partial-volume",
        include_str!("../../../presets/hypotheses/partial-volume.toml"),
    ),
    (
        "angular-blend",
        include_str!("../../../presets/hypotheses/angular-blend.toml"),
    ),
    (
        "ball-light-8",
        include_str!("../../../presets/hypotheses/ball-light-8.toml"),
    ),
    (
        "run-1000steps",
        include_str!("../../../presets/hypotheses/run-1000steps.toml"),
    ),
    (
        "run-200us",
        include_str!("../../../presets/hypotheses/run-200us.toml"),
    ),
    (
        "chi-x2",
        include_str!("../../../presets/hypotheses/chi-x2.toml"),
    ),
    (
        "chi-x4",
        include_str!("../../../presets/hypotheses/chi-x4.toml"),
    ),
    (
        "chi-x10",
        include_str!("../../../presets/hypotheses/chi-x10.toml"),
    ),
    (
        "chi-x30",
        include_str!("../../../presets/hypotheses/chi-x30.toml"),
    ),
    (
        "ball-r2.5",
        include_str!("../../../presets/hypotheses/ball-r2.5.toml"),
    ),
    (
        "tough-x1.5",
        include_str!("../../../presets/hypotheses/tough-x1.5.toml"),
    ),
    (
        "tough-x2",
        include_str!("../../../presets/hypotheses/tough-x2.toml"),
    ),
    (
        "tough-x2-ball-r2.5",
        include_str!("../../../presets/hypotheses/tough-x2-ball-r2.5.toml"),
    ),
];

/// The fields of a hypothesis file, for messages that cannot point at a line.
const FIELDS: &str = " (fields: description, basis, set, [iso] set, [laminate] set, [score] damage_threshold, run_length_us, run_length_steps)";

/// Overrides of one material group.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Group {
    #[serde(default)]
    set: Vec<String>,
}

/// The `[score]` table.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Score {
    damage_threshold: Option<f64>,
    run_length_us: Option<f64>,
    run_length_steps: Option<u64>,
}

/// When the runs of a scorecard are read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reading {
    /// At the end of each run (its preset's run length).
    End,
    /// At this time (s) of every run.
    Time(f64),
    /// After this many steps of every run (1,000 is LAMMPS's `examples/peri/in.peri`).
    Steps(u64),
}

impl Reading {
    /// Parses `--run-length`: `50us` (µs) or `1000steps`.
    pub fn parse(text: &str) -> Result<Reading, String> {
        let bad = || {
            format!("--run-length {text:?}: expected a time in µs such as 50us, or a step count such as 1000steps (> 0)")
        };
        if let Some(n) = text.strip_suffix("steps") {
            return n
                .trim()
                .parse::<u64>()
                .ok()
                .filter(|&n| n > 0)
                .map(Reading::Steps)
                .ok_or_else(bad);
        }
        let us = text.strip_suffix("us").ok_or_else(bad)?;
        us.trim()
            .parse::<f64>()
            .ok()
            .filter(|t| t.is_finite() && *t > 0.0)
            .map(|t| Reading::Time(t / 1e6))
            .ok_or_else(bad)
    }

    /// Its name in card folders and tables: `end of each run`, `50us`, `1000steps`.
    pub fn name(self) -> String {
        match self {
            Reading::End => "end of each run".into(),
            Reading::Time(t) => format!("{}us", crate::config::num(t * 1e6)),
            Reading::Steps(n) => format!("{n}steps"),
        }
    }

    /// The step a run with time step `dt_s` is read at (`None`: its last).
    pub fn step(self, dt_s: f64) -> Option<u64> {
        match self {
            Reading::End => None,
            Reading::Time(t) => Some(crate::sim::total_steps(t, dt_s)),
            Reading::Steps(n) => Some(n),
        }
    }
}

/// A hypothesis file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    description: String,
    #[serde(default)]
    basis: String,
    #[serde(default)]
    set: Vec<String>,
    #[serde(default)]
    iso: Group,
    #[serde(default)]
    laminate: Group,
    #[serde(default)]
    score: Score,
}

/// A loaded hypothesis.
#[derive(Debug, Clone, PartialEq)]
pub struct Hypothesis {
    /// Embedded name, or the file's stem.
    pub name: String,
    /// Where it came from: `hypothesis NAME` or the path.
    pub origin: String,
    /// One line.
    pub description: String,
    /// What supports it.
    pub basis: String,
    /// Overrides of every case.
    pub set: Vec<String>,
    /// Overrides of the isotropic plate.
    pub iso: Vec<String>,
    /// Overrides of the laminates.
    pub laminate: Vec<String>,
    /// Scoring threshold φ_c (`None`: the runs' own).
    pub damage_threshold: Option<f64>,
    /// When the runs are read.
    pub reading: Reading,
    /// Where it came from, as a card records it: `presets/hypotheses/NAME.toml` for an embedded one, the
    /// file's name for another (never a path of this machine).
    pub source: String,
}

/// Loads an embedded hypothesis by name, or a file by path.
pub fn load(name_or_path: &str) -> Result<Hypothesis, CliError> {
    let (name, origin, text) = match HYPOTHESES.iter().find(|(n, _)| *n == name_or_path) {
        Some((n, t)) => (n.to_string(), format!("hypothesis {n}"), t.to_string()),
        None => {
            let path = std::path::Path::new(name_or_path);
            let text = crate::input_file::read_text(path, crate::input_file::DOCUMENT_CAP).map_err(|e| {
                CliError::Input(format!(
                    "--hypothesis {name_or_path}: not an embedded hypothesis ({}) and not a readable file ({e})",
                    names().join(", ")
                ))
            })?;
            let stem = path
                .file_stem()
                .map_or("hypothesis".into(), |s| s.to_string_lossy().into_owned());
            (stem, path.display().to_string(), text)
        }
    };
    parse(&name, &origin, &text)
}

/// Parses a hypothesis text; errors name the origin and the field.
pub fn parse(name: &str, origin: &str, text: &str) -> Result<Hypothesis, CliError> {
    let f: File = toml::from_str(text).map_err(|e| {
        let at = e.span().map_or(FIELDS.to_string(), |span| {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            let source = text.lines().nth(line - 1).unwrap_or("").trim();
            format!(":{line}:{col} (`{source}`)")
        });
        CliError::Input(format!("{origin}{at}: {}", e.message()))
    })?;
    if let Some(t) = f.score.damage_threshold {
        if !(t > 0.0 && t <= 1.0) {
            return Err(CliError::Input(format!(
                "{origin}: score.damage_threshold = {t} is out of range: allowed 0 < φ_c ≤ 1"
            )));
        }
    }
    let reading = match (f.score.run_length_us, f.score.run_length_steps) {
        (Some(_), Some(_)) => {
            return Err(CliError::Input(format!(
                "{origin}: score.run_length_us and score.run_length_steps: give one of them"
            )))
        }
        (Some(t), None) if t.is_finite() && t > 0.0 => Reading::Time(t / 1e6),
        (Some(t), None) => {
            return Err(CliError::Input(format!(
                "{origin}: score.run_length_us = {t} is out of range: allowed > 0"
            )))
        }
        (None, Some(0)) => {
            return Err(CliError::Input(format!(
                "{origin}: score.run_length_steps = 0 is out of range: allowed ≥ 1"
            )))
        }
        (None, Some(n)) => Reading::Steps(n),
        (None, None) => Reading::End,
    };
    for s in f.set.iter().chain(&f.iso.set).chain(&f.laminate.set) {
        let Ok(set) = s.parse::<crate::config::Override>() else {
            return Err(CliError::Input(format!(
                "{origin}: set {s:?}: expected SECTION.KEY=VALUE"
            )));
        };
        if set.key() == "projectile.velocity_m_s" {
            return Err(CliError::Input(format!(
                "{origin}: set {s:?}: the velocity of each case comes from the paper; drop it"
            )));
        }
    }
    Ok(Hypothesis {
        name: name.into(),
        origin: origin.into(),
        description: f.description,
        basis: f.basis,
        set: f.set,
        iso: f.iso.set,
        laminate: f.laminate.set,
        damage_threshold: f.score.damage_threshold,
        reading,
        source: if origin.starts_with("hypothesis ") {
            format!("presets/hypotheses/{name}.toml")
        } else {
            std::path::Path::new(origin)
                .file_name()
                .map_or_else(|| name.to_string(), |n| n.to_string_lossy().into_owned())
        },
    })
}

/// Names of the embedded hypotheses.
pub fn names() -> Vec<&'static str> {
    HYPOTHESES.iter().map(|(n, _)| *n).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_embedded_hypothesis_loads_and_its_overrides_apply() {
        for (name, _) in HYPOTHESES {
            let h = load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(!h.description.is_empty(), "{name}");
            for (preset, group) in [("iso-60", &h.iso), ("lam45-60", &h.laminate)] {
                let sets: Vec<String> = h.set.iter().chain(group).cloned().collect();
                crate::config::load_sets(preset, &sets)
                    .unwrap_or_else(|e| panic!("{name} on {preset}: {e}"));
            }
        }
    }

    #[test]
    fn bad_files_are_refused_with_the_field() {
        for (text, why) in [
            ("description = \"x\"\nfoo = 1", "unknown field `foo`"),
            (
                "description = \"x\"\n[score]\ndamage_threshold = 2.0",
                "score.damage_threshold = 2",
            ),
            (
                "description = \"x\"\nset = [\"alpha\"]",
                "expected SECTION.KEY=VALUE",
            ),
            (
                "description = \"x\"\nset = [\"projectile.velocity_m_s=5\"]",
                "comes from the paper",
            ),
            ("set = []", "missing field `description`"),
            (
                "description = \"x\"\n[score]\nrun_length_us = -5",
                "score.run_length_us = -5",
            ),
            (
                "description = \"x\"\n[score]\nrun_length_us = 5\nrun_length_steps = 9",
                "give one of them",
            ),
        ] {
            let e = parse("t", "t.toml", text).expect_err(text).to_string();
            assert!(e.starts_with("t.toml") && e.contains(why), "{e}");
        }
        assert!(load("no-such-hypothesis")
            .expect_err("missing")
            .to_string()
            .contains("defaults"));
    }

    #[test]
    fn readings_parse_and_name_their_step() {
        assert_eq!(Reading::parse("50us"), Ok(Reading::Time(5e-5)));
        assert_eq!(Reading::parse("1000steps"), Ok(Reading::Steps(1000)));
        for bad in ["50", "0us", "-3us", "0steps", "xsteps", "nanus"] {
            assert!(Reading::parse(bad).is_err(), "{bad}");
        }
        // 50 µs at the laminates' Δt = 5e-8 s is step 1,000 (in.peri's run), at the epoxy's 2e-7 s 250.
        assert_eq!(Reading::Time(5e-5).step(5e-8), Some(1000));
        assert_eq!(Reading::Time(5e-5).step(2e-7), Some(250));
        assert_eq!(Reading::End.step(5e-8), None);
        assert_eq!(Reading::Time(5e-5).name(), "50us");
        let h = load("run-50us").expect("embedded");
        assert_eq!(h.reading, Reading::Time(5e-5));
        assert_eq!(h.source, "presets/hypotheses/run-50us.toml");
    }
}
