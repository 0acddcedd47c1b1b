//! Presets: reading TOML, applying `--set` overrides, validating, and resolving defaults into a
//! [`Scenario`] — the only input the model builder accepts.

mod diagnose;
pub mod layup;
mod overrides;
pub mod presets;
pub mod schema;
pub mod text;
mod validate;

#[cfg(test)]
pub(crate) use validate::resolve_geometry;

use std::fmt;
use std::path::Path;

pub use overrides::Override;
pub use schema::*;
pub use text::{clip, clip_to, num};

/// A validated simulation case, with every default resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Preset name (or file path) it came from, for messages and manifests.
    pub name: String,
    /// Where the text came from, for error locations.
    pub source: Source,
    /// The case itself, every default decided (`config::validate`).
    pub spec: PresetFile,
}

/// The origin of a preset text: used to point errors at a line and column.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// File path or `preset NAME` for an embedded preset.
    pub label: String,
    /// The TOML text as read.
    pub text: String,
    /// The `--set` overrides applied on top, in order.
    pub overrides: Vec<Override>,
}

/// A bad preset: names the file, the position (when known), the field, the value and the allowed range.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// File path, `preset NAME` or `--set KEY=VALUE`.
    pub origin: String,
    /// 1-based line and column in `origin`, where known.
    pub position: Option<(usize, usize)>,
    /// Dotted field name such as `projectile.velocity_m_s`, or empty for syntax errors.
    pub field: String,
    /// What is wrong, including the value and the allowed range.
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let Some((line, col)) = self.position {
            write!(f, ":{line}:{col}")?;
        }
        if !self.field.is_empty() {
            write!(f, ": {}", self.field)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ConfigError {}

impl Source {
    /// Build an error about `field` (dotted), located in the override that set it or else in the text.
    pub fn error(&self, field: &str, message: impl Into<String>) -> ConfigError {
        let message = message.into();
        if let Some(set) = self.overrides.iter().rev().find(|o| o.key() == field) {
            return ConfigError {
                origin: format!("--set {set}"),
                position: None,
                field: field.to_string(),
                message,
            };
        }
        ConfigError {
            origin: self.label.clone(),
            position: locate_key(&self.text, field),
            field: field.to_string(),
            message,
        }
    }
}

/// Where the dotted `field` (`section.key`, however the text spells it: a `[section]` header, a
/// dotted key `section.key = …`, an inline table) is set in a TOML text: the 1-based line and column
/// of its key, from the parser's spans.
fn locate_key(text: &str, field: &str) -> Option<(usize, usize)> {
    let (doc, _) = toml::de::DeTable::parse_recoverable(text);
    let mut table = doc.get_ref();
    let mut parts = field.split('.').peekable();
    while let Some(part) = parts.next() {
        let (key, value) = table.iter().find(|(k, _)| k.get_ref() == part)?;
        if parts.peek().is_none() {
            return Some(line_col(text, key.span().start));
        }
        table = value.get_ref().as_table()?;
    }
    None
}

/// The dotted field whose key is set on `line` (1-based), if that line sets one: from the parser's
/// spans (the deepest key starting there, so `[run]` then `dt_s = 1` on line 2 gives `run.dt_s`),
/// else from the text of the line ([`key_written_at`]).
fn key_at(text: &str, line: usize) -> Option<String> {
    fn walk(
        text: &str,
        table: &toml::de::DeTable,
        prefix: &str,
        line: usize,
        found: &mut Option<String>,
    ) {
        for (key, value) in table {
            let name = match prefix {
                "" => key.get_ref().to_string(),
                _ => format!("{prefix}.{}", key.get_ref()),
            };
            if line_col(text, key.span().start).0 == line {
                *found = Some(name.clone());
            }
            if let Some(inner) = value.get_ref().as_table() {
                walk(text, inner, &name, line, found);
            }
        }
    }
    let (doc, _) = toml::de::DeTable::parse_recoverable(text);
    let mut found = None;
    walk(text, doc.get_ref(), "", line, &mut found);
    found.or_else(|| key_written_at(text, line))
}

/// The dotted field of the `key =` text on `line` under the `[section]` header above it: for a
/// line the parser kept out of its tree (a duplicate key, a syntax error), where no span points.
fn key_written_at(text: &str, line: usize) -> Option<String> {
    let mut section = String::new();
    for (n, l) in text.lines().enumerate() {
        let trimmed = l.trim_start();
        if let Some(rest) = trimmed.strip_prefix('[') {
            let header = rest.trim_start_matches('[').split(']').next().unwrap_or("");
            section = header.trim().to_string();
        } else if n + 1 == line {
            let (key, _) = trimmed.split_once('=')?;
            let key = key.trim().trim_matches('"');
            return Some(match section.as_str() {
                "" => key.to_string(),
                _ => format!("{section}.{key}"),
            });
        }
    }
    None
}

/// Longest message text taken from a parser (it may quote a long value).
const MESSAGE_CHARS: usize = 240;

/// Convert a byte offset into a 1-based (line, column).
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Load a preset by embedded name or by file path, apply `--set` overrides, validate.
pub fn load(name_or_path: &str, overrides: &[Override]) -> Result<Scenario, ConfigError> {
    let (label, name, text) = if let Some(text) = presets::embedded(name_or_path) {
        (
            format!("preset {name_or_path}"),
            name_or_path.to_string(),
            text.to_string(),
        )
    } else if Path::new(name_or_path).exists() && !Path::new(name_or_path).is_file() {
        let what = if Path::new(name_or_path).is_dir() {
            "is a folder"
        } else {
            "is not a regular file"
        };
        return Err(ConfigError {
            origin: clip(name_or_path),
            position: None,
            field: String::new(),
            message: format!("{what}: give an embedded preset name or a TOML preset file"),
        });
    } else if Path::new(name_or_path).is_file() {
        let text =
            crate::input_file::read_text(Path::new(name_or_path), crate::input_file::DOCUMENT_CAP)
                .map_err(|e| ConfigError {
                    origin: name_or_path.to_string(),
                    position: None,
                    field: String::new(),
                    message: format!("cannot read: {e}"),
                })?;
        (name_or_path.to_string(), name_or_path.to_string(), text)
    } else {
        return Err(ConfigError {
            origin: clip(name_or_path),
            position: None,
            field: String::new(),
            message: format!(
                "no such preset or file (embedded presets: {})",
                presets::names().join(", ")
            ),
        });
    };
    parse(&label, &name, &text, overrides)
}

/// [`load`] with overrides given as `KEY=VALUE` texts (a form's fields, a hypothesis file's list,
/// tests), each parsed once ([`Override::parse_all`]); the command line's come typed from clap.
pub fn load_sets<S: AsRef<str>>(name_or_path: &str, sets: &[S]) -> Result<Scenario, ConfigError> {
    load(name_or_path, &Override::parse_all(sets)?)
}

/// Parse a preset text (as [`load`] does after reading it).
pub fn parse(
    label: &str,
    name: &str,
    text: &str,
    overrides: &[Override],
) -> Result<Scenario, ConfigError> {
    let source = Source {
        label: label.to_string(),
        text: text.to_string(),
        overrides: overrides.to_vec(),
    };
    let mut spec: PresetInput = toml::from_str(text).map_err(|e| {
        // The tagged `[material]` section hides where its errors are: read it again on its own.
        if let Some(precise) = diagnose::material_error(label, text) {
            return precise;
        }
        let position = e.span().map(|s| line_col(text, s.start));
        ConfigError {
            origin: label.to_string(),
            position,
            field: position
                .and_then(|(line, _)| key_at(text, line))
                .unwrap_or_default(),
            message: text::clip_message(e.message().trim(), MESSAGE_CHARS),
        }
    })?;
    for set in overrides {
        spec = apply_override(spec, set)?;
    }
    let spec = validate::validate(spec, &source)?;
    Ok(Scenario {
        name: name.to_string(),
        source,
        spec,
    })
}

/// Apply one override; a text value is read as TOML (a bare word becomes a string).
fn apply_override(spec: PresetInput, set: &Override) -> Result<PresetInput, ConfigError> {
    let key = set.key();
    let err = |message: String| ConfigError {
        origin: format!("--set {}", clip(&set.to_string())),
        position: None,
        field: clip(key),
        message: text::clip_message(&message, MESSAGE_CHARS),
    };
    let value = set.toml_value();
    let mut root = toml::Table::try_from(&spec).map_err(|e| err(e.to_string()))?;
    let Some((section, field)) = key.split_once('.') else {
        // A top-level value such as `description`.
        root.insert(key.to_string(), value);
        return toml::Value::Table(root)
            .try_into::<PresetInput>()
            .map_err(|e| err(e.message().trim().to_string()));
    };
    let table = root
        .entry(section.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let Some(table) = table.as_table_mut() else {
        return Err(err(format!("`{section}` is not a section")));
    };
    if section == "material" && field == "kind" {
        table.clear();
    }
    table.insert(field.to_string(), value);
    toml::Value::Table(root)
        .try_into::<PresetInput>()
        .map_err(|e| err(e.message().trim().to_string()))
}

/// `KEY=VALUE` texts as overrides, for tests.
#[cfg(test)]
pub(crate) fn sets(items: &[&str]) -> Vec<Override> {
    Override::parse_all(items).expect("KEY=VALUE")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_keys_in_sections() {
        let text = "description = \"x\"\n[projectile]\n  velocity_m_s = 60\n[run]\ndt_s = 1\n";
        assert_eq!(locate_key(text, "projectile.velocity_m_s"), Some((3, 3)));
        assert_eq!(locate_key(text, "run.dt_s"), Some((5, 1)));
        assert_eq!(locate_key(text, "run.velocity_m_s"), None);
        // Dotted keys and inline tables name the field too.
        let dotted = "description = \"x\"\nprojectile.velocity_m_s = 60\nrun = { dt_s = 1 }\n";
        assert_eq!(locate_key(dotted, "projectile.velocity_m_s"), Some((2, 12)));
        assert_eq!(locate_key(dotted, "run.dt_s"), Some((3, 9)));
        assert_eq!(
            key_at(dotted, 2).as_deref(),
            Some("projectile.velocity_m_s")
        );
        assert_eq!(key_at(text, 5).as_deref(), Some("run.dt_s"));
        assert_eq!(key_at(text, 4), Some("run".to_string()));
        // A duplicate key is not in the parsed tree: the line's own text names it.
        let dup = "[projectile]\nvelocity_m_s = 60\nvelocity_m_s = 70\n";
        assert_eq!(key_at(dup, 3).as_deref(), Some("projectile.velocity_m_s"));
    }

    #[test]
    fn override_sets_a_number_and_a_word() {
        let s = parse(
            "t",
            "t",
            "",
            &sets(&["projectile.velocity_m_s=100", "model.constitutive=pmb"]),
        )
        .unwrap();
        assert_eq!(s.spec.projectile.velocity_m_s, 100.0);
        assert_eq!(s.spec.model.constitutive, Constitutive::Pmb);
    }

    #[test]
    fn defaults_that_depend_on_other_fields_are_decided_by_validation() {
        // docs/MODEL.md §8: laminates run 200 µs from 100 m/s and 300 µs below; [D9]: the clamped ring
        // of a plate is δ wide unless given. The lam45 presets leave both unset.
        let lam = |v: &str| {
            load(
                "lam45-100",
                &sets(&[&format!("projectile.velocity_m_s={v}")]),
            )
            .unwrap()
        };
        assert_eq!(lam("100").spec.run.end_time_s, 200e-6);
        assert_eq!(lam("99").spec.run.end_time_s, 300e-6);
        let s = lam("100");
        assert_eq!(s.spec.geometry.clamp_width_m, s.spec.geometry.horizon_m);
        // Written back out, the resolved values are there to read again.
        let text = toml::to_string(&s.spec).unwrap();
        let again = parse("t", "t", &text, &[]).unwrap();
        assert_eq!(again.spec, s.spec);
    }

    #[test]
    fn unknown_key_names_line_and_column() {
        let e = parse("f.toml", "f", "[projectile]\nvelocity = 3\n", &[]).unwrap_err();
        assert_eq!(e.origin, "f.toml");
        assert_eq!(e.position, Some((2, 1)));
        assert!(e.message.contains("unknown field `velocity`"), "{e}");
    }
}
