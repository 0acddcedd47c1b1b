//! Where exactly a preset's `[material]` section is wrong.
//!
//! `MaterialSpec` is an internally tagged enum (`kind = "isotropic" | "laminate"`): serde buffers the
//! whole section before it knows the variant, and an error inside it comes out without a position or a
//! key (it points at the `[material]` line). So when a preset does not parse, the section is read again
//! here on its own: its `kind` first, then the rest as that kind's struct straight from the parsed
//! document, whose values keep their places in the text. The error then names `material.KEY` with its
//! line and column.

use serde::Deserialize;
use toml::de::{DeTable, DeValue, ValueDeserializer};
use toml::Spanned;

use super::{clip_to, key_at, line_col, ConfigError, IsotropicSpec, LaminateSpec, MESSAGE_CHARS};

/// The kinds of `[material]`, as written.
const KINDS: &str = "\"isotropic\" or \"laminate\"";

/// The error of the `[material]` section of `text`, precisely placed; `None` when the section reads
/// well (the preset's error is elsewhere) or the text is not TOML.
pub(super) fn material_error(label: &str, text: &str) -> Option<ConfigError> {
    let doc = DeTable::parse(text).ok()?.into_inner();
    let section = doc.get("material")?;
    let span = section.span();
    let DeValue::Table(table) = section.get_ref() else {
        return None;
    };
    let at = |start: usize, field: String, message: String| ConfigError {
        origin: label.to_string(),
        position: Some(line_col(text, start)),
        field,
        message: clip_to(&message, MESSAGE_CHARS),
    };
    // A section header's span starts at its first key; point at the header line when we can.
    let header = text[..span.start.min(text.len())]
        .rfind("[material]")
        .unwrap_or(span.start);
    let mut rest = table.clone();
    let Some(kind) = rest.remove("kind") else {
        return Some(at(
            header,
            "material.kind".into(),
            format!("missing: say which material, kind = {KINDS}"),
        ));
    };
    let kind_at = kind.span().start;
    let reading = match kind.get_ref() {
        DeValue::String(k) if k == "isotropic" => read::<IsotropicSpec>(rest, span).map(drop),
        DeValue::String(k) if k == "laminate" => read::<LaminateSpec>(rest, span).map(drop),
        DeValue::String(k) => {
            return Some(at(
                kind_at,
                "material.kind".into(),
                format!("unknown kind {:?}: allowed {KINDS}", k.as_ref()),
            ))
        }
        _ => {
            return Some(at(
                kind_at,
                "material.kind".into(),
                format!("must be a string, {KINDS}"),
            ))
        }
    };
    let e = reading.err()?;
    let start = e.span().map_or(header, |s| s.start);
    let (line, _) = line_col(text, start);
    let field = key_at(text, line)
        .filter(|k| k.starts_with("material."))
        .or_else(|| unknown_key(e.message()).map(|k| format!("material.{k}")))
        .unwrap_or_else(|| "material".into());
    Some(at(start, field, e.message().trim().to_string()))
}

/// Deserialise the section without its `kind` as the struct of that kind.
fn read<T: for<'de> Deserialize<'de>>(
    table: DeTable<'_>,
    span: std::ops::Range<usize>,
) -> Result<T, toml::de::Error> {
    T::deserialize(ValueDeserializer::from(Spanned::new(
        span,
        DeValue::Table(table),
    )))
}

/// The key named by serde's "unknown field `KEY`, expected …".
fn unknown_key(message: &str) -> Option<&str> {
    let rest = message.strip_prefix("unknown field `")?;
    rest.split('`').next()
}

#[cfg(test)]
mod tests {
    use crate::config::parse;

    /// The error of a preset whose `[material]` section (line 3 on) holds `body`.
    fn error_of(body: &str) -> crate::config::ConfigError {
        let text = format!("[geometry]\nradius_m = 0.006\n[material]\n{body}");
        parse("p.toml", "p", &text, &[]).expect_err("refused")
    }

    #[test]
    fn a_bad_value_names_its_key_line_and_column() {
        let e = error_of("kind = \"isotropic\"\ndensity_kg_m3 = \"heavy\"\n");
        assert_eq!(e.field, "material.density_kg_m3", "{e}");
        assert_eq!(e.position, Some((5, 17)), "{e}");
        assert!(e.message.contains("invalid type"), "{e}");
    }

    #[test]
    fn a_bad_word_of_a_laminate_names_its_key() {
        let e = error_of("kind = \"laminate\"\nin_ply_bonds = \"fibre-line\"\n");
        assert_eq!(e.field, "material.in_ply_bonds", "{e}");
        assert_eq!(e.position, Some((5, 16)), "{e}");
        assert!(e.message.contains("fibre-line"), "{e}");
    }

    #[test]
    fn a_layup_of_the_wrong_type_names_layup() {
        let e = error_of("kind = \"laminate\"\nlayup = 45\n");
        assert_eq!(e.field, "material.layup", "{e}");
        assert_eq!(e.position, Some((5, 9)), "{e}");
    }

    #[test]
    fn an_unknown_key_is_named_where_it_is() {
        let e = error_of("kind = \"isotropic\"\ndensity = 1200\n");
        assert_eq!(e.field, "material.density", "{e}");
        assert_eq!(e.position.map(|p| p.0), Some(5), "{e}");
        assert!(e.message.contains("unknown field `density`"), "{e}");
    }

    #[test]
    fn a_missing_or_unknown_kind_says_which_kinds_exist() {
        let e = error_of("density_kg_m3 = 1200\n");
        assert_eq!(e.field, "material.kind", "{e}");
        assert_eq!(e.position, Some((3, 1)), "{e}");
        assert!(e.message.contains("\"isotropic\" or \"laminate\""), "{e}");
        let e = error_of("kind = \"steel\"\n");
        assert_eq!(e.field, "material.kind", "{e}");
        assert_eq!(e.position, Some((4, 8)), "{e}");
        assert!(e.message.contains("steel"), "{e}");
    }

    #[test]
    fn errors_of_other_sections_keep_their_key_and_place() {
        let text = "[projectile]\nradius_m = 0.002\nvelocity_m_s = \"fast\"\n";
        let e = parse("p.toml", "p", text, &[]).expect_err("refused");
        assert_eq!(e.field, "projectile.velocity_m_s", "{e}");
        assert_eq!(e.position, Some((3, 16)), "{e}");
    }
}
