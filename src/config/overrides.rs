//! `--set SECTION.KEY=VALUE`: one change to a preset, split into its key and value once, where it
//! is read (clap's value parser for the command line, [`Override::parse_all`] for lists from files
//! and forms), and applied by `config::parse`.

use std::fmt;
use std::str::FromStr;

/// One preset override: a dotted key such as `projectile.velocity_m_s` and its value, either as
/// written (read as TOML when applied, a bare word becoming a string) or as a number that needs no
/// reading (sweep points and ballistic probes, [`Override::number`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(into = "String", try_from = "String")]
pub struct Override {
    key: String,
    value: Value,
}

/// What an override sets.
#[derive(Debug, Clone, PartialEq)]
enum Value {
    /// The text after `=`, trimmed.
    Text(String),
    /// A number given as a number.
    Number(f64),
}

/// The message of an override without `=` or without a key.
pub(super) const EXPECTED: &str = "expected SECTION.KEY=VALUE";

impl Override {
    /// `key = value`, the value as written (read as TOML when applied).
    pub fn text(key: impl Into<String>, value: impl Into<String>) -> Override {
        Override {
            key: key.into(),
            value: Value::Text(value.into()),
        }
    }

    /// `key = v`, the number itself (written as Rust's shortest round-trip text where shown).
    pub fn number(key: impl Into<String>, v: f64) -> Override {
        Override {
            key: key.into(),
            value: Value::Number(v),
        }
    }

    /// The dotted key, trimmed.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The value as TOML: a number as given, text read as a TOML value (a number TOML cannot hold as
    /// an integer, such as 99999999999999999999999, still a number; anything else a string).
    pub(super) fn toml_value(&self) -> toml::Value {
        match &self.value {
            Value::Number(v) => toml::Value::Float(*v),
            Value::Text(raw) => toml::from_str::<toml::Table>(&format!("v = {raw}"))
                .ok()
                .and_then(|mut t| t.remove("v"))
                .or_else(|| raw.parse::<f64>().ok().map(toml::Value::Float))
                .unwrap_or_else(|| toml::Value::String(raw.clone())),
        }
    }

    /// Each of `items` parsed ([`FromStr`]); the first that is not `KEY=VALUE` is a
    /// [`super::ConfigError`] naming it.
    pub fn parse_all<S: AsRef<str>>(items: &[S]) -> Result<Vec<Override>, super::ConfigError> {
        items
            .iter()
            .map(|s| {
                s.as_ref().parse().map_err(|message| super::ConfigError {
                    origin: format!("--set {}", super::clip(s.as_ref())),
                    position: None,
                    field: String::new(),
                    message,
                })
            })
            .collect()
    }
}

impl FromStr for Override {
    type Err = String;

    /// `KEY=VALUE`, split at the first `=`, both sides trimmed; the key must not be empty.
    fn from_str(s: &str) -> Result<Override, String> {
        match s.split_once('=') {
            Some((key, value)) if !key.trim().is_empty() => Ok(Override {
                key: key.trim().to_string(),
                value: Value::Text(value.trim().to_string()),
            }),
            _ => Err(EXPECTED.to_string()),
        }
    }
}

impl fmt::Display for Override {
    /// `KEY=VALUE` as it reads back.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.value {
            Value::Text(t) => write!(f, "{}={t}", self.key),
            Value::Number(v) => write!(f, "{}={v}", self.key),
        }
    }
}

impl From<Override> for String {
    fn from(o: Override) -> String {
        o.to_string()
    }
}

impl TryFrom<String> for Override {
    type Error = String;

    fn try_from(s: String) -> Result<Override, String> {
        s.parse()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_once_at_the_first_equals_sign_and_trims() {
        let o: Override = " run.end_time_s = 2e-4 ".parse().unwrap();
        assert_eq!(o.key(), "run.end_time_s");
        assert_eq!(o.to_string(), "run.end_time_s=2e-4");
        assert_eq!(o.toml_value(), toml::Value::Float(2e-4));
        let o: Override = "description=a=b".parse().unwrap();
        assert_eq!(o.toml_value(), toml::Value::String("a=b".into()));
        assert_eq!("novalue".parse::<Override>(), Err(EXPECTED.to_string()));
        assert_eq!("=3".parse::<Override>(), Err(EXPECTED.to_string()));
    }

    #[test]
    fn a_number_is_used_as_given() {
        let o = Override::number("projectile.velocity_m_s", 152.5);
        assert_eq!(o.to_string(), "projectile.velocity_m_s=152.5");
        assert_eq!(o.toml_value(), toml::Value::Float(152.5));
        assert_eq!(
            Override::number("projectile.velocity_m_s", 60.0).to_string(),
            "projectile.velocity_m_s=60"
        );
    }
}
