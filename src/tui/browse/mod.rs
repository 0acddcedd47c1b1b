//! `pdimpact view`'s browser of finished results: the table of a sweep's points, a ballistic limit's
//! probes, a compare folder's runs or a scorecard's statements, with the chart of its curve; Enter
//! opens a run (the run view), Space marks two runs and `c` shows them side by side with the
//! difference map, as the explorer's compare mode does (the same rendering, [`crate::tui::maps::render_pair`]).
//!
//! - [`listing`] is the plain data of a table (built by `cli::view` from the files on disk);
//! - [`state`] the screens and how keys change them — pure, tested directly;
//! - [`keys`] the one table of its key bindings;
//! - [`render`] the drawing;
//! - [`event_loop`] the terminal, the keys, and the effects (open a run, read two runs' last frames).
//!
//! Nothing is ever written into the folder being viewed.

pub mod event_loop;
pub mod keys;
pub mod listing;
pub mod render;
pub mod state;

pub use event_loop::{load_pair, run, Hooks};
pub use listing::{Chart, Column, Entry, Listing, Open, Series, SeriesKind};
pub use state::{Browser, Effect, PairView, Screen};
