//! What the browser shows of a folder: a table of entries (sweep points, limit probes, compare runs,
//! scorecard statements), each opening a run or a further table, with an optional chart. Plain data:
//! `cli::view` builds it from the files a pdimpact command wrote; nothing here reads files.

use std::path::PathBuf;

use crate::tui::theme::Rgb;

/// What Enter on an entry opens.
#[derive(Debug, Clone, PartialEq)]
pub enum Open {
    /// A run folder (the run view).
    Run(PathBuf),
    /// A further table (a scorecard statement's cases, a plate's ballistic-limit probes).
    Listing(Box<Listing>),
    /// Nothing can be opened: why (shown when Enter is pressed).
    Unavailable(String),
}

/// One row of a table.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Short name of the entry, e.g. `v060`, used in the pair view's titles.
    pub name: String,
    /// The cells, one per column.
    pub cells: Vec<String>,
    /// Drawn in the warning style (an interrupted or missing point, a statement not reproduced).
    pub warn: bool,
    /// What Enter opens.
    pub open: Open,
}

impl Entry {
    /// The run folder of the entry, if it is a run.
    pub fn run_dir(&self) -> Option<&PathBuf> {
        match &self.open {
            Open::Run(dir) => Some(dir),
            _ => None,
        }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesKind {
    /// Points joined by lines.
    Line,
    /// Points only.
    Scatter,
}

/// One series of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend name.
    pub name: String,
    /// `(x, y)` points in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Lines or points.
    pub kind: SeriesKind,
    /// Colour (without colour each series gets its own marker instead).
    pub rgb: Rgb,
}

/// A chart of a table's numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title of the panel.
    pub title: String,
    /// What x is, with its unit.
    pub x_label: String,
    /// What y is, with its unit.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// The x of each entry (same order as the entries), to mark the selected one; `None` where an
    /// entry has no point on the chart.
    pub entry_x: Vec<Option<f64>>,
}

/// A table with its heading, notes and chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Listing {
    /// What the folder is, e.g. `sweep small-plate (4 points)`.
    pub title: String,
    /// The folder, as given.
    pub folder: PathBuf,
    /// Lines under the title: the case, the interruption, what is missing. `(text, warn)`.
    pub notes: Vec<(String, bool)>,
    /// Column headings.
    pub columns: Vec<String>,
    /// Which columns are numbers (right-aligned).
    pub numeric: Vec<bool>,
    /// The rows.
    pub entries: Vec<Entry>,
    /// The chart, if the table has one.
    pub chart: Option<Chart>,
    /// Entries (indices) to show side by side when the listing opens (a compare folder).
    pub start_pair: Option<(usize, usize)>,
}
