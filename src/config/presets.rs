//! The presets shipped in `presets/`, embedded in the binary so that it works from any directory.

/// (name, TOML text) of every embedded preset, in display order.
pub const PRESETS: &[(&str, &str)] = &[
    ("iso-60", include_str!("../../presets/iso-60.toml")),
    ("iso-60-pmb", include_str!("../../presets/iso-60-pmb.toml")),
    (
        "iso-60-pmb-fine",
        include_str!("../../presets/iso-60-pmb-fine.toml"),
    ),
    ("iso-100", include_str!("../../presets/iso-100.toml")),
    ("iso-200", include_str!("../../presets/iso-200.toml")),
    ("lam0-60", include_str!("../../presets/lam0-60.toml")),
    ("lam0-100", include_str!("../../presets/lam0-100.toml")),
    ("lam0-200", include_str!("../../presets/lam0-200.toml")),
    ("lam45-60", include_str!("../../presets/lam45-60.toml")),
    ("lam45-100", include_str!("../../presets/lam45-100.toml")),
    ("lam45-200", include_str!("../../presets/lam45-200.toml")),
    (
        "lam45-pmb-60",
        include_str!("../../presets/lam45-pmb-60.toml"),
    ),
    (
        "lam45-pmb-100",
        include_str!("../../presets/lam45-pmb-100.toml"),
    ),
    (
        "lam45-pmb-140",
        include_str!("../../presets/lam45-pmb-140.toml"),
    ),
    (
        "lam45-rate-140",
        include_str!("../../presets/lam45-rate-140.toml"),
    ),
    (
        "small-plate",
        include_str!("../../presets/small-plate.toml"),
    ),
];

/// The TOML text of an embedded preset.
pub fn embedded(name: &str) -> Option<&'static str> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Names of all embedded presets.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

/// The `description` line of a preset text (empty when absent or unparsable).
pub fn description(text: &str) -> String {
    toml::from_str::<toml::Table>(text)
        .ok()
        .and_then(|t| t.get("description")?.as_str().map(str::to_string))
        .unwrap_or_default()
}
