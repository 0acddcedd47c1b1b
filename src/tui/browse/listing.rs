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

/// A column of a table: its heading (a name and a unit), a shorter name for narrow tables, and how
/// long it stays when the table is too narrow for all its columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// Its name, e.g. `bottom`.
    pub name: String,
    /// Its unit, e.g. `mm²`, or empty: the heading is `bottom mm²`, or `bottom` over `mm²`.
    pub unit: String,
    /// The name in a narrow table, e.g. `bot`.
    pub short: String,
    /// A column of numbers (right-aligned).
    pub numeric: bool,
    /// When the table is too narrow, the columns with the lowest `keep` are hidden first (the first
    /// column never is).
    pub keep: u8,
}

impl Column {
    /// A text column `name` with no unit, kept as long as most ([`Column::keep`] 5).
    pub fn text(name: &str) -> Column {
        Column {
            name: name.to_string(),
            unit: String::new(),
            short: name.to_string(),
            numeric: false,
            keep: 5,
        }
    }

    /// A column of numbers `name` in `unit`.
    pub fn number(name: &str, unit: &str) -> Column {
        Column {
            unit: unit.to_string(),
            numeric: true,
            ..Column::text(name)
        }
    }

    /// The same column with a shorter name for narrow tables.
    pub fn short(mut self, short: &str) -> Column {
        self.short = short.to_string();
        self
    }

    /// The same column with another [`Column::keep`].
    pub fn keep(mut self, keep: u8) -> Column {
        self.keep = keep;
        self
    }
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
    /// The columns, one per cell of an entry.
    pub columns: Vec<Column>,
    /// The rows.
    pub entries: Vec<Entry>,
    /// The chart, if the table has one.
    pub chart: Option<Chart>,
    /// Entries (indices) to show side by side when the listing opens (a compare folder).
    pub start_pair: Option<(usize, usize)>,
}
