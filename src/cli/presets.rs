//! `pdimpact presets`: list the embedded presets or print one.

use nalgebra::Matrix6;

use super::{sim_error, CliError};
use crate::config::{self, presets, Scenario};
use crate::model::stiffness::EffectiveStiffness;
use crate::sim::SimError;

/// Arguments of `pdimpact presets`.
#[derive(Debug, clap::Args)]
pub struct PresetsArgs {
    // What to do; none lists the presets. No doc comment: clap would turn it into help text.
    #[allow(missing_docs)]
    #[command(subcommand)]
    pub action: Option<PresetsAction>,
}

/// `presets show NAME`.
#[derive(Debug, clap::Subcommand)]
pub enum PresetsAction {
    /// Print a preset's TOML text.
    Show {
        /// Preset name or file.
        name: String,
        /// Also print the derived constants, stable time step, bond counts and effective stiffness.
        #[arg(long)]
        derived: bool,
        /// Print the whole resolved case instead of the preset's text: every value a run uses,
        /// defaults included, as a preset that `pdimpact run --preset FILE` runs unchanged.
        #[arg(long)]
        resolved: bool,
    },
}

/// List or show presets.
pub fn presets(args: &PresetsArgs) -> Result<(), CliError> {
    match &args.action {
        None => {
            for (name, text) in presets::PRESETS {
                println!("{name:<16} {}", presets::description(text));
            }
            Ok(())
        }
        Some(PresetsAction::Show {
            name,
            derived,
            resolved,
        }) => {
            let scenario = config::load(name, &[])?;
            if *resolved {
                print!("{}", resolved_text(&scenario)?);
            } else {
                print!("{}", scenario.source.text);
            }
            if *derived {
                print!("{}", super::bench::derived_text(&scenario)?);
                print!("{}", stiffness_text(&scenario)?);
            }
            Ok(())
        }
    }
}

/// The resolved case as preset TOML, with a header saying what it is.
fn resolved_text(scenario: &Scenario) -> Result<String, CliError> {
    let toml = toml::to_string(&scenario.spec)
        .map_err(|e| CliError::Runtime(anyhow::anyhow!("cannot write the resolved case: {e}")))?;
    Ok(format!(
        "# {}, resolved: every value a run uses, defaults included (docs/MODEL.md §8 for the run lengths).\n\
         # Save it and run it with: pdimpact run --preset FILE\n\n{toml}",
        scenario.source.label
    ))
}

/// The effective Voigt stiffness of the scenario's lattice (docs/MODEL.md §10 V2, V9), in GPa: the
/// bulk of an isotropic material, the plate's thickness mean, and the main constants of every layer.
pub fn stiffness_text(scenario: &Scenario) -> Result<String, CliError> {
    let e =
        EffectiveStiffness::of(scenario).map_err(|m| sim_error(scenario, SimError::Model(m)))?;
    let mut s = String::from(
        "\n# effective stiffness (Voigt: xx yy zz yz xz xy; GPa; from the stencil, docs/MODEL.md §10)\n",
    );
    if let Some(bulk) = &e.bulk {
        s += "interior node, every bond (V2: C11 4.8071, C12 = C44 1.8467 for the paper's epoxy)\n";
        s += &matrix_text(bulk);
    } else {
        s += "(V9: one [0] ply, in-ply bonds only: C11 21.759, C22 8.3285, C12 = C66 2.6505)\n";
    }
    s += &format!("plate, mean over its {} layers\n", e.layers.len());
    s += &matrix_text(&e.plate);
    s += "layer (bottom first)   C11      C22      C33      C12      C13      C44      C66      C16\n";
    for (k, c) in e.layers.iter().enumerate() {
        s += &format!("{k:<20}");
        for (i, j) in [
            (0, 0),
            (1, 1),
            (2, 2),
            (0, 1),
            (0, 2),
            (3, 3),
            (5, 5),
            (0, 5),
        ] {
            s += &gpa(c[(i, j)]);
        }
        s += "\n";
    }
    Ok(s)
}

/// Six rows of a Voigt matrix in GPa.
fn matrix_text(m: &Matrix6<f64>) -> String {
    let mut s = String::new();
    for i in 0..6 {
        s += " ";
        for j in 0..6 {
            s += &gpa(m[(i, j)]);
        }
        s += "\n";
    }
    s
}

/// A stiffness in GPa, 4 decimals; round-off residues print as 0 rather than -0.0000.
fn gpa(pa: f64) -> String {
    let v = pa / 1e9;
    format!(" {:>8.4}", if v.abs() < 5e-5 { 0.0 } else { v })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_stiffness_shows_the_v2_constants() {
        let s = config::load("iso-60", &[]).unwrap();
        let text = stiffness_text(&s).unwrap();
        // docs/MODEL.md §10 V2: C11 = 4.8071, C12 = 1.8467 GPa; the first row of the bulk matrix.
        let row = text
            .lines()
            .find(|l| l.trim_start().starts_with("4.8071"))
            .unwrap_or_else(|| panic!("{text}"));
        let cols: Vec<&str> = row.split_whitespace().collect();
        assert_eq!(
            cols,
            ["4.8071", "1.8467", "1.8467", "0.0000", "0.0000", "0.0000"]
        );
        assert!(text.contains("mean over its 6 layers"), "{text}");
    }

    /// `presets show --resolved` (issue 23 item 9): the resolved case, loaded again as a preset file,
    /// resolves to the same case, and the material defaults a preset leaves out are written.
    #[test]
    fn the_resolved_case_is_a_preset_that_resolves_to_itself() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["small-plate", "lam45-100"] {
            let s = config::load(name, &[]).unwrap();
            let text = resolved_text(&s).unwrap();
            let file = dir.path().join(format!("{name}.toml"));
            std::fs::write(&file, &text).unwrap();
            let again = config::load(file.to_str().unwrap(), &[]).unwrap();
            assert_eq!(
                toml::to_string(&again.spec).unwrap(),
                toml::to_string(&s.spec).unwrap(),
                "{name}"
            );
            assert!(
                text.contains("sample_every_steps"),
                "{name}: run defaults\n{text}"
            );
        }
        // small-plate's [material] says only `kind = "isotropic"`: the resolved case has the epoxy's
        // constants (docs/MODEL.md: ρ 1300 kg/m³, G0 2370 J/m²) and α.
        let small = config::load("small-plate", &[]).unwrap();
        assert!(!small.source.text.contains("density_kg_m3 = 1300"));
        let text = resolved_text(&small).unwrap();
        for line in [
            "density_kg_m3 = 1300.0",
            "fracture_energy_j_m2 = 2370.0",
            "alpha = 0.25",
        ] {
            assert!(text.contains(line), "{line}:\n{text}");
        }
    }
}
