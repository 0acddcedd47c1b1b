//! `pdimpact view DIR`: open what a pdimpact command wrote, read-only.
//!
//! [`folder::recognise`] tells the kinds of folder apart by the file each command writes last: a run
//! (`manifest.json`, opened in the run view), a sweep (`sweep.json`), a compare (`compare.csv`), a
//! ballistic limit (`limit.json`) and a paper scorecard (`scorecard.json`). The others are turned into a
//! [`Listing`] (one module each) for the browser ([`crate::tui::browse`]). A folder pdimpact did not
//! write, a file, a missing folder or one still being written gets one message naming what is missing
//! (exit status 2). An interrupted sweep or run opens with the interruption shown. Nothing is written
//! into the viewed folder: everything here only reads.

mod compare;
pub mod folder;
mod limit;
mod scorecard;
mod sweep;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use super::CliError;
use crate::export::frames::{Frames, FRAMES_FILE};
use crate::tui::browse::{self, Browser, Listing};
use crate::tui::event_loop::drive;
use crate::tui::theme::{unusable_terminal, ColorChoice, GlyphChoice, Theme};
use crate::tui::{self, history, replay};
pub use folder::Kind;

/// Arguments of `pdimpact view`.
#[derive(Debug, Clone, clap::Args)]
pub struct ViewArgs {
    /// A folder a pdimpact command wrote: a run (`run --out`, a sweep point, an explorer export), a
    /// sweep, a compare, a ballistic limit or a paper scorecard. A run opens in the explorer's
    /// layout at its last sample (← → scrub); its parameters can be edited (Enter), and `r` runs
    /// the edited case live (the recorded run is then no longer shown).
    pub dir: PathBuf,
    /// Where a scorecard's runs are (`paper --runs DIR`) [default: the paths it recorded, then
    /// DIR/runs].
    #[arg(long, value_name = "DIR")]
    pub runs: Option<PathBuf>,
    /// Colour depth: auto detects from NO_COLOR, COLORTERM and the terminfo entry of TERM.
    #[arg(long, value_enum, default_value_t = ColorChoice::Auto)]
    pub color: ColorChoice,
    /// Characters for maps, bars and charts: auto is ascii on the Linux console (TERM=linux) and VT
    /// terminals, unicode elsewhere.
    #[arg(long, value_enum, default_value_t = GlyphChoice::Auto)]
    pub glyphs: GlyphChoice,
    /// Where the `e` key of a run writes its export folders ([`super::tui::EXPORTS_HELP`]).
    #[arg(long, value_name = "DIR", help = super::tui::EXPORTS_HELP)]
    pub exports: Option<PathBuf>,
}

/// What `view` opens.
#[derive(Debug, Clone, PartialEq)]
pub enum Opened {
    /// A run folder, for the run view.
    Run(PathBuf),
    /// A table for the browser.
    Browse(Box<Listing>),
}

/// Reads and parses `dir/name`; a missing or bad file is an input error naming it and what it should
/// have been (`what`, e.g. "a pdimpact scorecard").
fn read_json<T: serde::de::DeserializeOwned>(
    dir: &Path,
    name: &str,
    what: &str,
) -> Result<T, CliError> {
    let path = dir.join(name);
    let text = crate::input_file::read_text(&path, crate::input_file::DOCUMENT_CAP)
        .map_err(|e| CliError::Input(format!("{}: cannot read: {e}", path.display())))?;
    serde_json::from_str(&text)
        .map_err(|e| CliError::Input(format!("{} is not {what}: {e}", path.display())))
}

/// " with K=V …" after a preset name when it was run with overrides, else nothing.
fn with_overrides(overrides: &[impl std::fmt::Display]) -> String {
    if overrides.is_empty() {
        String::new()
    } else {
        let texts: Vec<String> = overrides.iter().map(|o| o.to_string()).collect();
        format!(" with {}", texts.join(" "))
    }
}

/// Recognise `dir` and read what the browser shows of it (no terminal needed: tests call this).
/// `runs` is `--runs`.
pub fn open(dir: &Path, runs: Option<&Path>) -> Result<Opened, CliError> {
    Ok(match folder::recognise(dir)? {
        Kind::Run => Opened::Run(dir.to_path_buf()),
        Kind::Sweep => Opened::Browse(Box::new(sweep::listing(dir)?)),
        Kind::Compare => Opened::Browse(Box::new(compare::listing(dir)?)),
        Kind::Limit => Opened::Browse(Box::new(limit::listing(dir, runs)?)),
        Kind::Scorecard => Opened::Browse(Box::new(scorecard::listing(dir, runs)?)),
    })
}

/// Run `pdimpact view`.
pub fn view(args: &ViewArgs) -> Result<(), CliError> {
    let opened = open(&args.dir, args.runs.as_deref())?;
    let env = |key: &str| std::env::var(key).ok();
    let theme = Theme::new(args.color.resolve(&env)).with_glyphs(args.glyphs.resolve(&env));
    // A run folder is read whole now, so that a missing or damaged file is reported (exit 2)
    // before the terminal is taken over.
    let run_app = match &opened {
        Opened::Run(dir) => {
            Some(replay::open_run(dir, theme).map_err(|e| CliError::Input(e.to_string()))?)
        }
        Opened::Browse(_) => None,
    };
    if let Some(why) = unusable_terminal(&env) {
        return Err(CliError::Input(why));
    }
    if !std::io::stdout().is_terminal() || !std::io::stdin().is_terminal() {
        return Err(CliError::Input(format!(
            "pdimpact view needs an interactive terminal (stdin and stdout are not both a TTY); \
             {} is readable as it is: its tables are CSV and JSON",
            args.dir.display()
        )));
    }
    let options = run_options(&theme, super::tui::exports_dir(args.exports.as_deref())?);
    match (opened, run_app) {
        (_, Some(app)) => drive(&options, app).map_err(CliError::Runtime),
        (Opened::Browse(listing), None) => {
            let mut hooks = browse::Hooks {
                open_run: &mut |dir| drive(&options, replay::open_run(dir, theme)?),
                last_frame: &last_frame,
            };
            browse::run(Browser::new(theme, *listing), &mut hooks).map_err(CliError::Runtime)
        }
        (Opened::Run(_), None) => unreachable!("a run folder is opened above"),
    }
}

/// How the explorer's loop runs a recorded run: no case of its own (the run folder has it), the
/// theme's colours and glyphs, exports into `exports`.
fn run_options(theme: &Theme, exports: PathBuf) -> tui::Options {
    tui::Options {
        preset: String::new(),
        overrides: Vec::new(),
        threads: None,
        depth: theme.depth,
        glyphs: theme.glyphs,
        fps: 15,
        history_mb: history::DEFAULT_CAP_MB,
        exports,
    }
}

/// The last frame of a run folder (its `frames.bin`), for the side-by-side view.
pub fn last_frame(dir: &Path) -> Result<crate::snapshot::Snapshot, String> {
    let file = dir.join(FRAMES_FILE);
    if !file.exists() {
        return Err(format!(
            "{}: no {FRAMES_FILE} (the run was written with --no-frames or by an older pdimpact): \
             run it again to see its maps",
            dir.display()
        ));
    }
    let frames = Frames::open(dir).map_err(|e| e.to_string())?;
    match frames.len() {
        0 => Err(format!("{}: holds no frames", file.display())),
        n => frames.snapshot(n - 1).map_err(|e| e.to_string()),
    }
}
