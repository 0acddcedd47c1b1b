//! `pdimpact tui` (and `pdimpact` with no arguments): the terminal explorer.

use std::io::IsTerminal;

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
        }
    }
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
    };
    tui::run(options, scenario).map_err(CliError::Runtime)
}
