//! `pdimpact presets`: list the embedded presets or print one.

use super::CliError;
use crate::config::{self, presets};

/// Arguments of `pdimpact presets`.
#[derive(Debug, clap::Args)]
pub struct PresetsArgs {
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
        /// Also print the derived constants, stable time step and bond counts.
        #[arg(long)]
        derived: bool,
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
        Some(PresetsAction::Show { name, derived }) => {
            let scenario = config::load(name, &[])?;
            print!("{}", scenario.source.text);
            if *derived {
                print!("{}", super::bench::derived_text(&scenario)?);
            }
            Ok(())
        }
    }
}
