//! `pdimpact tui` (and `pdimpact` with no arguments): the terminal explorer.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use super::CliError;
use crate::config::{self, Override};
use crate::tui::theme::{unusable_terminal, ColorChoice, GlyphChoice};
use crate::tui::{self, DEFAULT_PRESET};

/// Arguments of `pdimpact tui`.
#[derive(Debug, Clone, clap::Args)]
pub struct TuiArgs {
    /// Embedded preset name (see `pdimpact presets`) or path to a TOML file [default: lam45-100,
    /// the (+45/-45/0)s laminate at 100 m/s].
    #[arg(long, short = 'p')]
    pub preset: Option<String>,
    /// Override a preset value, e.g. `--set projectile.velocity_m_s=100` (repeatable).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Worker threads per simulation, 1 to 4 × the cores (default: all cores).
    #[arg(long, value_parser = super::parse_threads)]
    pub threads: Option<usize>,
    /// Colour depth: auto detects from NO_COLOR, COLORTERM and the terminfo entry of TERM.
    #[arg(long, value_enum, default_value_t = ColorChoice::Auto)]
    pub color: ColorChoice,
    /// Characters for maps, bars and charts: auto is ascii on the Linux console (TERM=linux) and VT
    /// terminals, unicode elsewhere.
    #[arg(long, value_enum, default_value_t = GlyphChoice::Auto)]
    pub glyphs: GlyphChoice,
    /// Most frames per second (the screen is redrawn only when something changed).
    #[arg(long, default_value_t = 15, value_parser = clap::value_parser!(u32).range(1..=120))]
    pub fps: u32,
    /// Memory for the live run's past frames (MB), scrubbed with ← → Home End; the oldest go first.
    /// Each run's time series may take an eighth of it more (thinned evenly when full).
    #[arg(long, value_name = "MB", default_value_t = crate::tui::history::DEFAULT_CAP_MB,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1_048_576))]
    pub history_mb: usize,
    /// Where the `e` key writes its export folders ([`EXPORTS_HELP`]).
    #[arg(long, value_name = "DIR", help = EXPORTS_HELP)]
    pub exports: Option<PathBuf>,
}

impl Default for TuiArgs {
    fn default() -> Self {
        TuiArgs {
            preset: None,
            overrides: Vec::new(),
            threads: None,
            color: ColorChoice::Auto,
            glyphs: GlyphChoice::Auto,
            fps: 15,
            history_mb: crate::tui::history::DEFAULT_CAP_MB,
            exports: None,
        }
    }
}

/// The help of `--exports` (of `tui` and `view`).
pub const EXPORTS_HELP: &str = "Folder the `e` key writes its export folders into, created when \
    needed [default: $XDG_DATA_HOME/pdimpact/exports, else ~/.local/share/pdimpact/exports: a \
    per-user data folder, so that exports never land in the working folder, which is the \
    repository when pdimpact is run from a clone]. The notice after an export names the folder.";

/// The folder the `e` key exports into: `--exports DIR`, else [`tui::export::default_root`]; made
/// absolute, so that the explorer's notice names it whole. Without `--exports`, `HOME` or
/// `XDG_DATA_HOME` it is an input error (there is no place to default to).
pub fn exports_dir(given: Option<&Path>) -> Result<PathBuf, CliError> {
    let env = |key: &str| std::env::var(key).ok();
    let dir = match given {
        Some(d) => d.to_path_buf(),
        None => tui::export::default_root(&env).ok_or_else(|| {
            CliError::Input(
                "--exports DIR is needed: neither HOME nor XDG_DATA_HOME is set to an absolute \
                 path, so there is no default folder for the explorer's exports"
                    .to_string(),
            )
        })?,
    };
    std::path::absolute(&dir)
        .map_err(|e| CliError::Input(format!("--exports {}: {e}", dir.display())))
}

/// Open the explorer. The preset is checked before the terminal is taken over, so bad input is
/// reported as usual (exit status 2).
pub fn tui(args: &TuiArgs) -> Result<(), CliError> {
    let preset = args
        .preset
        .clone()
        .unwrap_or_else(|| DEFAULT_PRESET.to_string());
    let scenario = config::load(&preset, &args.overrides)?;
    let env = |key: &str| std::env::var(key).ok();
    if let Some(why) = unusable_terminal(&env) {
        return Err(CliError::Input(why));
    }
    if !std::io::stdout().is_terminal() || !std::io::stdin().is_terminal() {
        return Err(CliError::Input(
            "the explorer needs an interactive terminal (stdin and stdout are not both a TTY); \
             use `pdimpact run --preset NAME` for a headless run"
                .to_string(),
        ));
    }
    if args.threads == Some(0) {
        return Err(CliError::Input("--threads must be at least 1".to_string()));
    }
    let options = tui::Options {
        preset,
        overrides: args.overrides.iter().map(Override::to_string).collect(),
        threads: args.threads,
        depth: args.color.resolve(&env),
        glyphs: args.glyphs.resolve(&env),
        fps: args.fps,
        history_mb: args.history_mb,
        exports: exports_dir(args.exports.as_deref())?,
    };
    tui::run(options, scenario).map_err(CliError::Runtime)
}
