//! The parameter editor: the few values a user explores (impact velocity, ply stack, damping χ,
//! constitutive model, damage threshold, run length) and the preset they start from.
//!
//! Edits are kept as text and turned into `--set`-style overrides on top of the preset and the command
//! line's own overrides, then validated by [`config::load`] on every change, so that every error message
//! comes from `config` (with the field, the value and the allowed range) and is shown next to the field
//! it concerns. The ply stack is also parsed with [`Layup::parse`] so that its error shows the text with
//! a caret under the problem. Nothing here panics on bad input.

use crate::config::layup::{Layup, LayupError};
use crate::config::{self, presets, ConfigError, Constitutive, MaterialSpec, Scenario};

/// The line editor of a value being typed (text and a cursor counted in chars), from `tui-input`:
/// cursor moves, deletions and word and line kills as in a shell. Re-exported so that callers need no
/// direct dependency on it.
pub use tui_input::{Input, InputRequest};

/// The editable parameters, in display order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FieldId {
    /// Preset name or file.
    Preset,
    /// `projectile.velocity_m_s`.
    Velocity,
    /// `material.layup` (laminates only).
    Layup,
    /// `model.damping_s` (χ of the rate-dependent bonds).
    Damping,
    /// `model.constitutive`.
    Model,
    /// `output.damage_threshold` (φ_c).
    Threshold,
    /// `run.end_time_s`, shown in µs.
    EndTime,
}

impl FieldId {
    /// All fields in display order.
    pub const ALL: [FieldId; 7] = [
        FieldId::Preset,
        FieldId::Velocity,
        FieldId::Layup,
        FieldId::Damping,
        FieldId::Model,
        FieldId::Threshold,
        FieldId::EndTime,
    ];

    /// Position in [`FieldId::ALL`].
    pub fn index(self) -> usize {
        FieldId::ALL.iter().position(|&f| f == self).unwrap_or(0)
    }

    /// Short label for the parameters panel.
    pub fn label(self) -> &'static str {
        match self {
            FieldId::Preset => "preset",
            FieldId::Velocity => "v₀",
            FieldId::Layup => "plies",
            FieldId::Damping => "χ",
            FieldId::Model => "model",
            FieldId::Threshold => "φ_c",
            FieldId::EndTime => "end",
        }
    }

    /// What the field is, for the help line under the panel.
    pub fn description(self) -> &'static str {
        match self {
            FieldId::Preset => "preset (Enter: list)",
            FieldId::Velocity => "impact velocity",
            FieldId::Layup => "ply stack, bottom to top",
            FieldId::Damping => "bond damping χ (rate model)",
            FieldId::Model => "bond law: pmb or rate",
            FieldId::Threshold => "damage threshold φ_c",
            FieldId::EndTime => "simulated time",
        }
    }

    /// Unit shown after the value.
    pub fn unit(self) -> &'static str {
        match self {
            FieldId::Velocity => "m/s",
            FieldId::Damping => "s",
            FieldId::EndTime => "µs",
            _ => "",
        }
    }

    /// The preset key an edit of this field overrides.
    pub fn key(self) -> &'static str {
        match self {
            FieldId::Preset => "",
            FieldId::Velocity => "projectile.velocity_m_s",
            FieldId::Layup => "material.layup",
            FieldId::Damping => "model.damping_s",
            FieldId::Model => "model.constitutive",
            FieldId::Threshold => "output.damage_threshold",
            FieldId::EndTime => "run.end_time_s",
        }
    }

    /// The field a dotted preset key belongs to.
    pub fn for_key(key: &str) -> Option<FieldId> {
        FieldId::ALL
            .into_iter()
            .find(|f| !f.key().is_empty() && f.key() == key)
    }

    /// Display units per preset unit (µs per s for the end time).
    fn display_scale(self) -> f64 {
        match self {
            FieldId::EndTime => 1e6,
            _ => 1.0,
        }
    }

    fn is_number(self) -> bool {
        matches!(
            self,
            FieldId::Velocity | FieldId::Damping | FieldId::Threshold | FieldId::EndTime
        )
    }
}

/// What is wrong with the edited values.
#[derive(Debug, Clone, PartialEq)]
pub enum Problem {
    /// A value `config` (or the form's number check) refused; `field` is `None` when the fault is
    /// elsewhere (e.g. a command-line override).
    Config {
        /// The form field at fault, if it is one.
        field: Option<FieldId>,
        /// The message, naming the value and the allowed range.
        message: String,
    },
    /// The ply stack does not parse or does not fit the plate: shown with its caret.
    Layup(LayupError),
}

impl Problem {
    /// The form field the problem is about.
    pub fn field(&self) -> Option<FieldId> {
        match self {
            Problem::Config { field, .. } => *field,
            Problem::Layup(_) => Some(FieldId::Layup),
        }
    }

    /// The problem as display lines (the layup error takes three: message, text, caret).
    pub fn lines(&self) -> Vec<String> {
        match self {
            Problem::Config { message, .. } => vec![message.clone()],
            Problem::Layup(e) => e.to_string().lines().map(str::to_string).collect(),
        }
    }

    fn from_config(e: ConfigError) -> Problem {
        let field = FieldId::for_key(&e.field);
        let message = if field.is_some() {
            e.message.clone()
        } else {
            e.to_string()
        };
        Problem::Config { field, message }
    }
}

/// The parameter form.
#[derive(Debug, Clone)]
pub struct Form {
    /// The preset (name or file) the edited values start from.
    preset: String,
    /// `--set` overrides from the command line, applied before the form's own.
    cli_overrides: Vec<String>,
    /// The preset with the command-line overrides, or why it does not load.
    base: Result<Scenario, Problem>,
    /// Edited values as shown, indexed like [`FieldId::ALL`].
    values: [String; 7],
    /// Values of the scenario running now.
    applied: [String; 7],
    /// The focused field.
    pub focus: FieldId,
    /// The value being typed into the focused field.
    pub editing: Option<Input>,
    /// The scenario the edited values give, or what is wrong with them.
    candidate: Result<Scenario, Problem>,
    /// Overrides of keys the form has no field for, set by a fix the explorer offers (e.g.
    /// `run.dt_s=auto`), applied after the fields'; a new preset drops them.
    extra: Vec<String>,
}

/// `v` formatted compactly with up to 6 significant digits: `100`, `0.3`, `1e-7`, `2.5e-8`.
pub fn format_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_finite() {
            "0".to_string()
        } else {
            v.to_string()
        };
    }
    let magnitude = v.abs();
    if (1e-3..1e6).contains(&magnitude) {
        let decimals = (5 - magnitude.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.5e}");
        match s.split_once('e') {
            Some((mantissa, exp)) => {
                let mantissa = if mantissa.contains('.') {
                    mantissa.trim_end_matches('0').trim_end_matches('.')
                } else {
                    mantissa
                };
                format!("{mantissa}e{exp}")
            }
            None => s,
        }
    }
}

/// The form's values of a scenario, as shown.
fn values_of(s: &Scenario) -> [String; 7] {
    let spec = &s.spec;
    FieldId::ALL.map(|f| match f {
        FieldId::Preset => s.name.clone(),
        FieldId::Velocity => format_number(spec.projectile.velocity_m_s),
        FieldId::Layup => match &spec.material {
            MaterialSpec::Laminate(m) => m.layup.clone(),
            MaterialSpec::Isotropic(_) => String::new(),
        },
        FieldId::Damping => format_number(spec.model.damping_s),
        FieldId::Model => constitutive_name(spec.model.constitutive).to_string(),
        FieldId::Threshold => format_number(spec.output.damage_threshold),
        FieldId::EndTime => format_number(spec.run.end_time_s * FieldId::EndTime.display_scale()),
    })
}

/// `pmb` or `rate`.
pub fn constitutive_name(c: Constitutive) -> &'static str {
    match c {
        Constitutive::Pmb => "pmb",
        Constitutive::Rate => "rate",
    }
}

/// A string as a TOML basic string.
fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

impl Form {
    /// A form for the running `applied` scenario, loaded from `preset` with the command line's
    /// `cli_overrides`.
    pub fn new(preset: &str, cli_overrides: &[String], applied: &Scenario) -> Form {
        let values = values_of(applied);
        let mut form = Form {
            preset: preset.to_string(),
            cli_overrides: cli_overrides.to_vec(),
            base: config::load_sets(preset, cli_overrides).map_err(Problem::from_config),
            applied: values.clone(),
            values,
            focus: FieldId::Velocity,
            editing: None,
            candidate: Ok(applied.clone()),
            extra: Vec::new(),
        };
        form.revalidate();
        form
    }

    /// The preset the form starts from.
    pub fn preset(&self) -> &str {
        &self.preset
    }

    /// The command line's overrides.
    pub fn cli_overrides(&self) -> &[String] {
        &self.cli_overrides
    }

    /// After a restart: `scenario` runs now; its values become the applied (unmarked) ones.
    pub fn set_applied(&mut self, scenario: &Scenario) {
        self.applied = values_of(scenario);
        self.values = self.applied.clone();
        self.editing = None;
        self.revalidate();
    }

    /// The edited value of a field as shown (the typed text while typing into it).
    pub fn value(&self, field: FieldId) -> &str {
        match &self.editing {
            Some(input) if self.focus == field => input.value(),
            _ => &self.values[field.index()],
        }
    }

    /// The value of the preset (with the command line's overrides), as shown; `None` when it does
    /// not load.
    pub fn preset_value(&self, field: FieldId) -> Option<String> {
        let base = self.base.as_ref().ok()?;
        Some(values_of(base)[field.index()].clone())
    }

    /// Set a key the form has no field for (`key=value`, replacing an earlier one of the key), as the
    /// explorer's fixes do; applied after the fields' overrides.
    pub fn set_extra(&mut self, key: &str, value: &str) {
        self.extra
            .retain(|o| o.split('=').next().map(str::trim) != Some(key));
        self.extra.push(format!("{key}={value}"));
        self.revalidate();
    }

    /// The value of the running scenario.
    pub fn applied_value(&self, field: FieldId) -> &str {
        &self.applied[field.index()]
    }

    /// Whether the field's edited value differs from the running one (shown marked `*`).
    pub fn is_edited(&self, field: FieldId) -> bool {
        self.values[field.index()] != self.applied[field.index()]
    }

    /// Whether any value differs from the running one.
    pub fn is_dirty(&self) -> bool {
        FieldId::ALL.iter().any(|&f| self.is_edited(f))
    }

    /// Whether the field means something for the current material (the ply stack needs a laminate).
    pub fn applies(&self, field: FieldId) -> bool {
        match field {
            FieldId::Layup => self.is_laminate(),
            _ => true,
        }
    }

    /// Whether the preset the form edits is a laminate.
    pub fn is_laminate(&self) -> bool {
        matches!(
            self.base.as_ref().map(|s| &s.spec.material),
            Ok(MaterialSpec::Laminate(_))
        )
    }

    /// What is wrong with the edited values, if anything.
    pub fn problem(&self) -> Option<&Problem> {
        self.candidate.as_ref().err()
    }

    /// The scenario the edited values give, or what is wrong with them.
    pub fn scenario(&self) -> Result<Scenario, Problem> {
        self.candidate.clone()
    }

    /// The edited scenario with more overrides on top (e.g. `model.constitutive=pmb` for compare mode).
    pub fn scenario_with(&self, extra: &[String]) -> Result<Scenario, Problem> {
        self.build(extra)
    }

    /// The `--set` overrides the edited values amount to: the command line's, then one per field that
    /// differs from the preset, then the fixes ([`Form::set_extra`]).
    pub fn overrides(&self) -> Vec<String> {
        let mut out = self.cli_overrides.clone();
        let Ok(base) = &self.base else {
            return out;
        };
        let base_values = values_of(base);
        for field in FieldId::ALL {
            let value = &self.values[field.index()];
            if field == FieldId::Preset || *value == base_values[field.index()] {
                continue;
            }
            let raw = match field {
                FieldId::Layup => toml_string(value),
                FieldId::EndTime => match value.trim().parse::<f64>() {
                    Ok(us) => format!("{:e}", us / field.display_scale()),
                    Err(_) => value.clone(),
                },
                _ => value.trim().to_string(),
            };
            out.push(format!("{}={raw}", field.key()));
        }
        out.extend(self.extra.iter().cloned());
        out
    }

    /// Check the edited values again (after any change).
    fn revalidate(&mut self) {
        self.candidate = self.build(&[]);
    }

    fn build(&self, extra: &[String]) -> Result<Scenario, Problem> {
        let base = self.base.clone()?;
        for field in FieldId::ALL.into_iter().filter(|f| f.is_number()) {
            let value = self.values[field.index()].trim();
            if value.parse::<f64>().is_err() {
                return Err(Problem::Config {
                    field: Some(field),
                    message: format!("\"{value}\" is not a number"),
                });
            }
        }
        if self.is_laminate() {
            let layers = (base.spec.geometry.thickness_m / base.spec.geometry.spacing_m).round();
            Layup::parse(&self.values[FieldId::Layup.index()])
                .and_then(|l| l.check_layers(layers as usize))
                .map_err(Problem::Layup)?;
        }
        let mut overrides = self.overrides();
        overrides.extend(extra.iter().cloned());
        config::load_sets(&self.preset, &overrides).map_err(Problem::from_config)
    }

    /// Load another preset's values into the form (applied by a restart).
    pub fn choose_preset(&mut self, preset: &str) {
        self.preset = preset.to_string();
        self.extra.clear();
        self.base = config::load_sets(preset, &self.cli_overrides).map_err(Problem::from_config);
        if let Ok(base) = &self.base {
            self.values = values_of(base);
        } else {
            self.values[FieldId::Preset.index()] = preset.to_string();
        }
        self.editing = None;
        self.revalidate();
    }

    /// Discard the edits: back to the running scenario's values and preset.
    pub fn revert(&mut self) {
        let preset = self.applied[FieldId::Preset.index()].clone();
        if preset != self.preset {
            self.preset = preset;
            self.base =
                config::load_sets(&self.preset, &self.cli_overrides).map_err(Problem::from_config);
        }
        self.values = self.applied.clone();
        self.editing = None;
        self.revalidate();
    }

    /// Focus the next (`+1`) or previous (`-1`) field, wrapping around.
    pub fn move_focus(&mut self, delta: isize) {
        let n = FieldId::ALL.len() as isize;
        let i = (self.focus.index() as isize + delta).rem_euclid(n);
        self.focus = FieldId::ALL[i as usize];
        self.editing = None;
    }

    /// Step the focused value up (`up`) or down: numbers by a fixed or relative step, choices to the
    /// next one, presets along the embedded list.
    pub fn nudge(&mut self, up: bool) {
        let field = self.focus;
        self.editing = None;
        match field {
            FieldId::Preset => {
                let names = presets::names();
                let current = names.iter().position(|n| *n == self.preset);
                let next = match current {
                    Some(i) if up => (i + 1) % names.len(),
                    Some(i) => (i + names.len() - 1) % names.len(),
                    None => 0,
                };
                if let Some(name) = names.get(next) {
                    self.choose_preset(name);
                }
                return;
            }
            FieldId::Model => self.toggle_model(),
            FieldId::Layup => return,
            _ => {
                let current = self.values[field.index()]
                    .trim()
                    .parse::<f64>()
                    .or_else(|_| self.applied[field.index()].trim().parse::<f64>())
                    .unwrap_or(0.0);
                let next = step_number(field, current, up);
                self.values[field.index()] = format_number(next);
            }
        }
        self.revalidate();
    }

    fn toggle_model(&mut self) {
        let v = &mut self.values[FieldId::Model.index()];
        *v = if v == "pmb" { "rate" } else { "pmb" }.to_string();
    }

    /// Enter on the focused field: start typing (numbers, ply stack) or toggle the model. Returns
    /// `false` when the field cannot be typed into (the preset opens a list instead; the ply stack of an
    /// isotropic plate does not exist).
    pub fn activate(&mut self) -> bool {
        match self.focus {
            FieldId::Preset => false,
            FieldId::Model => {
                self.toggle_model();
                self.revalidate();
                true
            }
            FieldId::Layup if !self.is_laminate() => false,
            field => {
                // The current value, cursor at the end (as a shell recalls a line).
                self.editing = Some(Input::new(self.values[field.index()].clone()));
                true
            }
        }
    }

    /// Accept the typed value (numbers are written back in canonical form) and check the form.
    pub fn commit_edit(&mut self) {
        let Some(input) = self.editing.take() else {
            return;
        };
        let field = self.focus;
        let text = input.value().trim().to_string();
        self.values[field.index()] = if field.is_number() {
            text.parse::<f64>().map(format_number).unwrap_or(text)
        } else {
            text
        };
        self.revalidate();
    }

    /// Stop typing and keep the value as it was.
    pub fn cancel_edit(&mut self) {
        self.editing = None;
    }
}

/// The next value of a number field.
fn step_number(field: FieldId, v: f64, up: bool) -> f64 {
    let sign = if up { 1.0 } else { -1.0 };
    match field {
        FieldId::Velocity => {
            let stepped = ((v / 10.0).round() + sign) * 10.0;
            stepped.clamp(0.0, 2000.0)
        }
        FieldId::Damping => {
            if up {
                if v <= 0.0 {
                    1e-9
                } else {
                    (v * 2.0).min(1e-3)
                }
            } else if v <= 1e-9 {
                0.0
            } else {
                v / 2.0
            }
        }
        FieldId::Threshold => (((v / 0.05).round() + sign) * 0.05).clamp(0.05, 1.0),
        FieldId::EndTime => (((v / 10.0).round() + sign) * 10.0).max(10.0),
        _ => v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn form() -> Form {
        let s = config::load("small-plate", &[]).unwrap();
        Form::new("small-plate", &[], &s)
    }

    #[test]
    fn numbers_are_compact() {
        assert_eq!(format_number(100.0), "100");
        assert_eq!(format_number(0.3), "0.3");
        assert_eq!(format_number(1e-7), "1e-7");
        assert_eq!(format_number(2.5e-8), "2.5e-8");
        assert_eq!(format_number(300e-6 * 1e6), "300");
        assert_eq!(format_number(0.0), "0");
        assert_eq!(format_number(-12.5), "-12.5");
    }

    #[test]
    fn a_fresh_form_is_clean_and_valid() {
        let f = form();
        assert!(!f.is_dirty());
        assert!(f.problem().is_none());
        assert_eq!(f.value(FieldId::Velocity), "100");
        assert_eq!(f.overrides(), Vec::<String>::new());
    }

    #[test]
    fn nudging_marks_and_overrides() {
        let mut f = form();
        f.focus = FieldId::Velocity;
        f.nudge(true);
        assert_eq!(f.value(FieldId::Velocity), "110");
        assert!(f.is_edited(FieldId::Velocity));
        assert_eq!(f.overrides(), ["projectile.velocity_m_s=110"]);
        assert_eq!(f.scenario().unwrap().spec.projectile.velocity_m_s, 110.0);
        f.nudge(false);
        assert!(!f.is_dirty());
    }

    #[test]
    fn config_errors_land_on_their_field() {
        let mut f = form();
        f.focus = FieldId::Threshold;
        assert!(f.activate());
        f.editing = Some("1.5".into());
        f.commit_edit();
        let p = f.problem().unwrap();
        assert_eq!(p.field(), Some(FieldId::Threshold));
        assert!(p.lines()[0].contains("out of range"), "{p:?}");
    }

    #[test]
    fn non_numbers_are_refused_without_panicking() {
        let mut f = form();
        f.focus = FieldId::Velocity;
        f.activate();
        f.editing = Some("fast".into());
        f.commit_edit();
        assert_eq!(f.problem().unwrap().field(), Some(FieldId::Velocity));
        f.revert();
        assert!(f.problem().is_none());
    }

    #[test]
    fn end_time_is_edited_in_microseconds() {
        let mut f = form();
        f.focus = FieldId::EndTime;
        assert_eq!(f.value(FieldId::EndTime), "20");
        f.nudge(true);
        assert_eq!(f.overrides(), ["run.end_time_s=3e-5"]);
        let s = f.scenario().unwrap();
        assert!((s.spec.run.end_time_s - 30e-6).abs() < 1e-15);
    }

    #[test]
    fn the_model_toggles() {
        let mut f = form();
        f.focus = FieldId::Model;
        assert!(f.activate());
        assert_eq!(f.value(FieldId::Model), "pmb");
        assert_eq!(
            f.scenario().unwrap().spec.model.constitutive,
            Constitutive::Pmb
        );
    }

    #[test]
    fn isotropic_plates_have_no_ply_stack() {
        let mut f = form();
        f.focus = FieldId::Layup;
        assert!(!f.applies(FieldId::Layup));
        assert!(!f.activate());
    }

    /// A laminate preset file (laminates are validated by `config`; building one is the model's job).
    fn laminate_form() -> (tempfile::TempDir, Form) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("lam.toml");
        std::fs::write(
            &path,
            "[geometry]\nradius_m = 0.006\nthickness_m = 0.003\n\
             [material]\nkind = \"laminate\"\nlayup = \"[+45/-45/0]s\"\n",
        )
        .unwrap();
        let name = path.to_string_lossy().to_string();
        let s = config::load(&name, &[]).unwrap();
        let form = Form::new(&name, &[], &s);
        (dir, form)
    }

    #[test]
    fn a_laminate_ply_stack_is_edited_and_checked_with_a_caret() {
        let (_dir, mut f) = laminate_form();
        assert!(f.applies(FieldId::Layup));
        assert_eq!(f.value(FieldId::Layup), "[+45/-45/0]s");
        f.focus = FieldId::Layup;
        assert!(f.activate());
        f.editing = Some("[+45/-45/30]s".into());
        f.commit_edit();
        let Some(Problem::Layup(e)) = f.problem() else {
            panic!("{:?}", f.problem());
        };
        assert_eq!(e.column, 9, "the caret is under the 30");
        let lines = f.problem().unwrap().lines();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[2].find('^'), Some(2 + 9));
        // The right angles but the wrong number of plies for a 6-layer plate.
        f.activate();
        f.editing = Some("[0/90]".into());
        f.commit_edit();
        assert!(matches!(f.problem(), Some(Problem::Layup(_))));
        f.activate();
        f.editing = Some("[0/90/0]s".into());
        f.commit_edit();
        assert!(f.problem().is_none(), "{:?}", f.problem());
        assert_eq!(f.overrides(), ["material.layup=\"[0/90/0]s\""]);
        let s = f.scenario().unwrap();
        let MaterialSpec::Laminate(m) = &s.spec.material else {
            panic!("laminate expected");
        };
        assert_eq!(m.layup, "[0/90/0]s");
    }

    #[test]
    fn typing_starts_from_the_current_value_with_the_cursor_at_the_end() {
        let mut f = form();
        f.focus = FieldId::Velocity;
        assert!(f.activate());
        let input = f.editing.as_ref().unwrap();
        assert_eq!(input.value(), "100");
        assert_eq!(input.cursor(), 3);
    }

    #[test]
    fn damping_steps_by_factors_of_two_down_to_zero() {
        assert_eq!(step_number(FieldId::Damping, 1e-7, true), 2e-7);
        assert_eq!(step_number(FieldId::Damping, 1e-9, false), 0.0);
        assert_eq!(step_number(FieldId::Damping, 0.0, true), 1e-9);
    }
}
