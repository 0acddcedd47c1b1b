//! A failed run explained for its window ([`super::overlay::render_failure`]) and for the panel shown
//! where the maps would be: the message whole, the values that differ from the preset (a message
//! about `run.dt_s` points at the preset's line, but it is an edit such as a larger χ that made that
//! value too large), and the fix the explorer can apply (`a`: `run.dt_s = "auto"`).

use super::app::{App, RunView, Target};
use super::form::FieldId;
use crate::config::TimeStep;

/// A fix the explorer can apply to a failed run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fix {
    /// Set `run.dt_s = "auto"` (0.8 × Δt_crit of the case) and run again.
    AutoTimeStep,
}

/// What the failure window says about one failed run.
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    /// Which run failed, e.g. `The rate run of compare mode failed`.
    pub title: String,
    /// The run's message, whole.
    pub message: String,
    /// The values that differ from the preset, one line each, saying where each came from.
    pub edits: Vec<String>,
    /// What to do about it.
    pub advice: String,
    /// The fix the `a` key applies, if there is one.
    pub fix: Option<Fix>,
}

/// The failed run to explain: the main run (outside compare mode), else the first failed compare
/// run.
pub fn failed_target(app: &App) -> Option<Target> {
    match &app.compare {
        None => app.main.failure().map(|_| Target::Main),
        Some(c) => [(Target::Pmb, &c.pmb), (Target::Rate, &c.rate)]
            .into_iter()
            .find(|(_, r)| r.failure().is_some())
            .map(|(t, _)| t),
    }
}

/// The explanation of `target`'s failure, if it failed.
pub fn explain(app: &App, target: Target) -> Option<Explanation> {
    let run = app.run(target)?;
    let failure = run.failure()?;
    let title = match target {
        Target::Main if run.snapshot.is_none() => "The run could not start",
        Target::Main => "The run failed",
        Target::Pmb => "The PMB run of compare mode failed",
        Target::Rate => "The rate run of compare mode failed",
    };
    let edits = edits(app, target, run);
    let auto = run.scenario.spec.run.dt_s == TimeStep::Auto;
    let (advice, fix) = match failure.field.as_deref() {
        Some("run.dt_s") if !auto => {
            let why = if edits.is_empty() {
                "The time step run.dt_s is above the stable step of this case."
            } else {
                "The time step run.dt_s (set where the message says) is above the stable step of \
                 the case with the values above: a larger damping χ or a finer spacing needs a \
                 smaller step."
            };
            (
                format!(
                    "{why} \"auto\" takes 0.8 × Δt_crit of each case, found when the run starts \
                     (the status line shows the Δt chosen)."
                ),
                Some(Fix::AutoTimeStep),
            )
        }
        Some(key) => match FieldId::for_key(key) {
            Some(field) => (
                format!(
                    "Edit {} ({key}) in the Parameters panel (Enter types a value) and press r.",
                    field.label()
                ),
                None,
            ),
            None => (
                format!(
                    "{key} is not in the Parameters panel: set it in a preset file (p, or \
                     --preset FILE) or with --set {key}=VALUE, and start again."
                ),
                None,
            ),
        },
        None => (
            "Change the parameters (or pick a preset with p) and press r.".to_string(),
            None,
        ),
    };
    Some(Explanation {
        title: title.to_string(),
        message: failure.message.clone(),
        edits,
        advice,
        fix,
    })
}

/// The values of the failed run that differ from its preset (its `--set` overrides, in order), each
/// with where it came from and, for a form field, the preset's value.
fn edits(app: &App, target: Target, run: &RunView) -> Vec<String> {
    let overrides = &run.scenario.source.overrides;
    let same_preset = app.form.preset() == run.scenario.name;
    let key_of = |o: &crate::config::Override| o.key().to_string();
    overrides
        .iter()
        .enumerate()
        // A later value of a key replaces an earlier one (compare mode's model after the form's).
        .filter(|(i, o)| !overrides[i + 1..].iter().any(|l| key_of(l) == key_of(o)))
        .filter_map(|(i, o)| {
            let text = o.to_string();
            let (key, value) = text.split_once('=').unwrap_or((text.as_str(), ""));
            let (key, value) = (key.trim(), value.trim());
            let compare_model =
                target != Target::Main && key == "model.constitutive" && i + 1 == overrides.len();
            let origin = if compare_model {
                "compare mode"
            } else if app.form.cli_overrides().contains(&text) {
                "--set on the command line"
            } else {
                "edited in the explorer"
            };
            let from_cli = origin.starts_with("--set");
            // The form's preset values include the command line's overrides: none for those.
            let preset_value = FieldId::for_key(key)
                .filter(|_| same_preset && !from_cli)
                .and_then(|f| app.form.preset_value(f).map(|v| (f, v)));
            // Compare mode's model when it is the preset's own is no difference.
            if compare_model && preset_value.as_ref().is_some_and(|(_, v)| v == value) {
                return None;
            }
            let preset = preset_value.map_or(String::new(), |(f, v)| {
                let unit = if f.unit().is_empty() {
                    String::new()
                } else {
                    format!(" {}", f.unit())
                };
                format!("; the preset has {} = {v}{unit}", f.label())
            });
            Some(format!("{key} = {value} ({origin}{preset})"))
        })
        .collect()
}
