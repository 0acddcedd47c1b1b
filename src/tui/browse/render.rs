//! Drawing the browser: a table screen (title, notes, the table, its chart) and the side-by-side view
//! of two runs (the explorer's compare maps, [`maps::render_pair`], and a table of their numbers).
//! Colours and glyphs follow the theme as in the explorer: without colour or with ASCII glyphs the
//! chart's series get their own markers and the marked rows a `*`.

use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{
    Axis, Cell, Chart, Clear, Dataset, GraphType, Paragraph, Row, Table as TableWidget, TableState,
    Wrap,
};
use ratatui::Frame;

use super::keys::{self, BINDINGS};
use super::listing::{Chart as ChartSpec, Column, SeriesKind};
use super::state::{Browser, PairView, Screen, Table};
use crate::snapshot::Snapshot;
use crate::tui::app::Hitboxes;
use crate::tui::maps::{self, Pair};
use crate::tui::panels::{line_series, wrap};
use crate::tui::style::block;
use crate::tui::theme::{ColorDepth, Glyphs, Theme};
use crate::tui::ui::{MIN_HEIGHT, MIN_WIDTH};

/// Widest a text column of the table gets before it is cut.
const MAX_COLUMN: u16 = 60;

/// Draw the whole screen.
pub fn draw(frame: &mut Frame, browser: &Browser) {
    let area = frame.area();
    let theme = &browser.theme;
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        let text = format!(
            "needs at least {MIN_WIDTH}×{MIN_HEIGHT}; this terminal is {}×{}. q quits.",
            area.width, area.height
        );
        frame.render_widget(Paragraph::new(text).wrap(Wrap { trim: true }), area);
        return;
    }
    let [status, body, hints] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Fill(1),
        Constraint::Length(1),
    ])
    .areas(area);
    // The folder that was opened, on every screen (the runs and tables below it are inside it).
    let folder = match browser.stack.first() {
        Some(Screen::Table(t)) => t.listing.folder.clone(),
        Some(Screen::Pair(p)) => p.dirs[0].clone(),
        None => Default::default(),
    };
    match browser.screen() {
        Screen::Table(t) => {
            render_status(frame, status, theme, &t.listing.title, &folder);
            render_table_screen(frame, body, theme, t);
        }
        Screen::Pair(p) => {
            let title = format!(
                "{} | {} | {} − {}",
                p.names[0], p.names[1], p.names[1], p.names[0]
            );
            render_status(frame, status, theme, &title, &folder);
            render_pair(frame, body, theme, p);
        }
    }
    render_hints(frame, hints, browser);
    if browser.help {
        render_help(frame, area, theme);
    }
}

/// The top line: what is shown, and the folder it comes from.
fn render_status(
    frame: &mut Frame,
    area: Rect,
    theme: &Theme,
    title: &str,
    folder: &std::path::Path,
) {
    let line = Line::from(vec![
        Span::styled(
            " VIEW ",
            theme
                .accent
                .add_modifier(Modifier::REVERSED | Modifier::BOLD),
        ),
        Span::styled(format!(" {title} "), theme.title),
        Span::styled(format!(" {}", folder.display()), theme.dim),
    ]);
    frame.render_widget(Paragraph::new(line), area);
}

/// The bottom line: the notice, or the keys of the screen that fit.
fn render_hints(frame: &mut Frame, area: Rect, browser: &Browser) {
    let theme = &browser.theme;
    if let Some(n) = &browser.notice {
        let style = if n.error { theme.warn } else { theme.accent };
        frame.render_widget(Paragraph::new(Span::styled(n.text.clone(), style)), area);
        return;
    }
    let table = matches!(browser.screen(), Screen::Table(_));
    let mut spans = Vec::new();
    let mut width = 0;
    for (key, word) in keys::hints(table) {
        let w = key.chars().count() + word.chars().count() + 3;
        if width + w > usize::from(area.width) {
            break;
        }
        width += w;
        spans.push(Span::styled(key, theme.accent.add_modifier(Modifier::BOLD)));
        spans.push(Span::styled(format!(" {word}  "), theme.dim));
    }
    frame.render_widget(Paragraph::new(Line::from(spans)), area);
}

/// Notes, then the table and (when there is room) the chart beside or under it.
fn render_table_screen(frame: &mut Frame, area: Rect, theme: &Theme, t: &Table) {
    // The notes wrapped to the width, at most a quarter of the height.
    let lines: Vec<Line> = t
        .listing
        .notes
        .iter()
        .flat_map(|(text, warn)| {
            let style = if *warn { theme.warn } else { theme.dim };
            wrap(text, usize::from(area.width.saturating_sub(2)))
                .into_iter()
                .map(move |l| Line::styled(format!(" {l}"), style))
        })
        .take(usize::from(area.height / 4))
        .collect();
    let [notes_area, rest] =
        Layout::vertical([Constraint::Length(lines.len() as u16), Constraint::Fill(1)]).areas(area);
    frame.render_widget(Paragraph::new(lines), notes_area);
    let Some(chart) = &t.listing.chart else {
        render_table(frame, rest, theme, t);
        return;
    };
    if rest.width >= 120 {
        let [table, chart_area] =
            Layout::horizontal([Constraint::Fill(1), Constraint::Percentage(45)]).areas(rest);
        render_table(frame, table, theme, t);
        render_chart(frame, chart_area, theme, chart, t.selected);
    } else if rest.height >= 14 {
        // The table as tall as its rows (header and borders included) up to half the room; the
        // chart takes the rest.
        let table_rows = (t.listing.entries.len() as u16 + 3).clamp(5, rest.height / 2);
        let [table, chart_area] =
            Layout::vertical([Constraint::Length(table_rows), Constraint::Fill(1)]).areas(rest);
        render_table(frame, table, theme, t);
        render_chart(frame, chart_area, theme, chart, t.selected);
    } else {
        render_table(frame, rest, theme, t);
    }
}

/// Whether series and marks are told apart by their characters (without colour or with ASCII
/// glyphs), as [`line_series`] decides.
fn own_markers(theme: &Theme) -> bool {
    theme.glyphs == Glyphs::Ascii || theme.depth == ColorDepth::NoColor
}

/// The marker of a marked row: a bullet, or `*` without colour or with ASCII glyphs.
fn mark_glyph(theme: &Theme) -> &'static str {
    if own_markers(theme) {
        "*"
    } else {
        "●"
    }
}

/// How a table's columns fit a width: the headings on one row (`name unit`) or two (`name` over
/// `unit`), and the columns shown with their widths.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fitted {
    /// Headings on two rows: names over units.
    pub two_rows: bool,
    /// The columns shown: index into the listing's columns, width, and heading rows.
    pub shown: Vec<(usize, u16, Vec<String>)>,
}

/// Columns between two table columns.
const COLUMN_SPACING: u16 = 2;

/// Fit `columns` (with `content` widths: the widest cell of each) into `room` columns of table,
/// `spacing` between columns. The steps, each tried only when the one before does not fit: headings
/// `name unit` on one row; name over unit on two rows; short names over units; then the columns
/// with the lowest [`Column::keep`] hidden one at a time (the rightmost first among equals; the first
/// column never). A text column last in the table counts at most [`LAST_TEXT_MIN`] wide: it takes
/// what is left and its long texts are cut.
pub fn fit_columns(columns: &[Column], content: &[u16], room: u16, spacing: u16) -> Fitted {
    let heading = |c: &Column, two_rows: bool, short: bool| -> Vec<String> {
        let name = if short { &c.short } else { &c.name };
        match (two_rows, c.unit.is_empty()) {
            (_, true) => vec![name.clone()],
            (false, false) => vec![format!("{name} {}", c.unit)],
            (true, false) => vec![name.clone(), c.unit.clone()],
        }
    };
    let width = |k: usize, rows: &[String]| {
        let head = rows.iter().map(|r| r.chars().count()).max().unwrap_or(0) as u16;
        head.max(content.get(k).copied().unwrap_or(0))
            .min(MAX_COLUMN)
    };
    let build = |shown: &[usize], two_rows: bool, short: bool| -> (Fitted, u16) {
        let cols: Vec<(usize, u16, Vec<String>)> = shown
            .iter()
            .map(|&k| {
                let rows = heading(&columns[k], two_rows, short);
                (k, width(k, &rows), rows)
            })
            .collect();
        let last_text = cols.last().is_some_and(|(k, _, _)| !columns[*k].numeric);
        let needed: u16 = cols
            .iter()
            .enumerate()
            .map(|(i, (_, w, _))| {
                if last_text && i + 1 == cols.len() {
                    (*w).min(LAST_TEXT_MIN)
                } else {
                    *w
                }
            })
            .sum::<u16>()
            + spacing * cols.len().saturating_sub(1) as u16;
        (
            Fitted {
                two_rows,
                shown: cols,
            },
            needed,
        )
    };
    let mut shown: Vec<usize> = (0..columns.len()).collect();
    let mut best = None;
    loop {
        for (two_rows, short) in [(false, false), (true, false), (true, true)] {
            let (fitted, needed) = build(&shown, two_rows, short);
            if needed <= room {
                return fitted;
            }
            best = Some(fitted);
        }
        // Hide the least useful column (the first stays).
        let Some(pos) = shown
            .iter()
            .enumerate()
            .skip(1)
            .min_by_key(|&(i, &k)| (columns[k].keep, usize::MAX - i))
            .map(|(i, _)| i)
        else {
            return best.unwrap_or(Fitted {
                two_rows: false,
                shown: Vec::new(),
            });
        };
        shown.remove(pos);
    }
}

/// Width a last text column counts with when the columns are fitted (it is cut beyond).
const LAST_TEXT_MIN: u16 = 12;

/// The table, the selected row highlighted and kept in view, marked rows flagged. Its columns are
/// fitted to the width ([`fit_columns`]); the bottom border says how many are hidden.
fn render_table(frame: &mut Frame, area: Rect, theme: &Theme, t: &Table) {
    let l = &t.listing;
    let content: Vec<u16> = (0..l.columns.len())
        .map(|k| {
            l.entries
                .iter()
                .filter_map(|e| e.cells.get(k))
                .map(|c| c.chars().count() as u16)
                .max()
                .unwrap_or(0)
        })
        .collect();
    // Inside the borders: the highlight symbol, the mark column and the spacing after it.
    let room = area.width.saturating_sub(2 + 1 + 1 + COLUMN_SPACING);
    let fitted = fit_columns(&l.columns, &content, room, COLUMN_SPACING);
    let hidden: Vec<&str> = l
        .columns
        .iter()
        .enumerate()
        .filter(|(k, _)| !fitted.shown.iter().any(|(s, _, _)| s == k))
        .map(|(_, c)| c.name.as_str())
        .collect();
    let mut count = format!(
        " {} of {} ",
        (t.selected + 1).min(l.entries.len()),
        l.entries.len()
    );
    if !hidden.is_empty() {
        count = format!(" hidden (too narrow): {} ·{count}", hidden.join(", "));
    }
    let panel =
        block(theme, " Entries ").title_bottom(Line::styled(count, theme.dim).right_aligned());
    // The last column takes what is left (it is the long text of a scorecard or a state).
    let last = fitted.shown.len().saturating_sub(1);
    let constraints: Vec<Constraint> = std::iter::once(Constraint::Length(1))
        .chain(fitted.shown.iter().enumerate().map(|(i, &(_, w, _))| {
            if i == last {
                Constraint::Fill(1)
            } else {
                Constraint::Length(w)
            }
        }))
        .collect();
    let align = |k: usize, text: ratatui::text::Text<'static>| {
        if l.columns.get(k).is_some_and(|c| c.numeric) {
            text.right_aligned()
        } else {
            text
        }
    };
    let header_rows = if fitted.two_rows { 2 } else { 1 };
    let header = Row::new(
        std::iter::once(Cell::from("")).chain(fitted.shown.iter().map(|(k, _, rows)| {
            let lines: Vec<Line> = rows.iter().map(|r| Line::from(r.clone())).collect();
            Cell::from(align(*k, ratatui::text::Text::from(lines)))
        })),
    )
    .height(header_rows)
    .style(theme.title);
    let rows = l.entries.iter().enumerate().map(|(i, e)| {
        let mark = if t.marked.contains(&i) {
            mark_glyph(theme)
        } else {
            ""
        };
        let style = if e.warn { theme.warn } else { Style::new() };
        Row::new(
            std::iter::once(Cell::from(Span::styled(mark, theme.accent))).chain(
                fitted.shown.iter().map(|(k, _, _)| {
                    let text = e.cells.get(*k).cloned().unwrap_or_default();
                    Cell::from(align(*k, ratatui::text::Text::from(text)))
                }),
            ),
        )
        .style(style)
    });
    let table = TableWidget::new(rows, constraints)
        .header(header)
        .column_spacing(COLUMN_SPACING)
        .block(panel)
        .row_highlight_style(theme.accent.add_modifier(Modifier::REVERSED))
        .highlight_symbol(if theme.glyphs == Glyphs::Ascii {
            ">"
        } else {
            "▸"
        })
        .highlight_spacing(ratatui::widgets::HighlightSpacing::Always);
    let mut state = TableState::default().with_selected(Some(t.selected));
    frame.render_stateful_widget(table, area, &mut state);
}

/// A short number for axis labels.
fn short(v: f64) -> String {
    if v.abs() >= 100.0 || v == v.round() {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}

/// The chart: every series, and a vertical line at the selected entry's x.
fn render_chart(frame: &mut Frame, area: Rect, theme: &Theme, c: &ChartSpec, selected: usize) {
    let all = || c.series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1) = all().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let y_max = all().map(|p| p.1).fold(0.0, f64::max);
    let y_min = all().map(|p| p.1).fold(0.0, f64::min);
    if !x0.is_finite() {
        (x0, x1) = (0.0, 1.0);
    }
    if x1 - x0 < 1e-12 {
        (x0, x1) = (x0 - 1.0, x1 + 1.0);
    }
    let (y0, y1) = (y_min * 1.05, if y_max > 0.0 { y_max * 1.05 } else { 1.0 });
    let mut title = vec![Span::styled(format!(" {} ", c.title), theme.title)];
    let mut datasets: Vec<Dataset> = line_series(
        theme,
        &mut title,
        c.series
            .iter()
            .map(|s| (s.name.as_str(), &s.points[..], s.rgb)),
    )
    .into_iter()
    .zip(&c.series)
    .map(|(d, s)| match (s.kind, own_markers(theme)) {
        (SeriesKind::Line, _) => d,
        (SeriesKind::Scatter, true) => d.graph_type(GraphType::Scatter),
        // A braille dot is too small to see as a point of its own.
        (SeriesKind::Scatter, false) => d.graph_type(GraphType::Scatter).marker(Marker::Dot),
    })
    .collect();
    let cursor: Vec<(f64, f64)> = match c.entry_x.get(selected).copied().flatten() {
        Some(x) => vec![(x, y0), (x, y1)],
        None => Vec::new(),
    };
    if !cursor.is_empty() {
        datasets.push(
            Dataset::default()
                .graph_type(GraphType::Line)
                .marker(if theme.glyphs == Glyphs::Ascii {
                    Marker::Custom('|')
                } else {
                    Marker::Braille
                })
                .style(theme.dim)
                .data(&cursor),
        );
    }
    let axes = area.height >= 9;
    let bottom = format!(" x: {} · y: {} ", c.x_label, c.y_label);
    let panel = block(theme, Line::from(title))
        .title_bottom(Line::styled(bottom, theme.dim).right_aligned());
    let (x_labels, y_labels) = if axes {
        (
            vec![
                Span::raw(short(x0)),
                Span::raw(short((x0 + x1) / 2.0)),
                Span::raw(short(x1)),
            ],
            vec![Span::raw(short(y0)), Span::raw(short(y1))],
        )
    } else {
        (Vec::new(), Vec::new())
    };
    let chart = Chart::new(datasets)
        .block(panel)
        .x_axis(
            Axis::default()
                .bounds([x0, x1])
                .style(theme.dim)
                .labels(x_labels),
        )
        .y_axis(
            Axis::default()
                .bounds([y0, y1])
                .style(theme.dim)
                .labels(y_labels),
        )
        .legend_position(None);
    frame.render_widget(chart, area);
}

/// The two runs' maps (the explorer's compare rendering) and a table of their numbers.
fn render_pair(frame: &mut Frame, area: Rect, theme: &Theme, p: &PairView) {
    let side_width = if area.width >= 160 { 44 } else { 34 };
    let [left, right] =
        Layout::horizontal([Constraint::Fill(1), Constraint::Length(side_width)]).areas(area);
    let errors: Vec<String> = p
        .snapshots
        .iter()
        .zip(&p.names)
        .filter_map(|(s, n)| s.as_ref().err().map(|e| format!("{n}: {e}")))
        .collect();
    let snaps = [0, 1].map(|k| p.snapshots[k].as_ref().ok().map(|s| &**s));
    if errors.is_empty() {
        let pair = Pair {
            names: [p.names[0].as_str(), p.names[1].as_str()],
            snapshots: snaps,
        };
        let mut hits = Hitboxes::default();
        maps::render_pair(frame, left, (theme, None), &pair, &mut hits);
    } else {
        let panel = block(theme, " The maps cannot be shown ");
        let inner = panel.inner(left);
        frame.render_widget(panel, left);
        let lines: Vec<Line> = errors
            .into_iter()
            .map(|e| Line::styled(e, theme.warn))
            .collect();
        frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), inner);
    }
    render_pair_numbers(frame, right, theme, p, snaps);
}

/// Rows of the side table: name, unit, value of a snapshot.
type Quantity = (&'static str, &'static str, fn(&Snapshot) -> f64);

const QUANTITIES: [Quantity; 7] = [
    ("time", "µs", |s| s.time_s * 1e6),
    ("top", "mm²", |s| s.current.damage.top_area_mm2),
    ("bottom", "mm²", |s| s.current.damage.bottom_area_mm2),
    ("edge", "mm²", |s| s.current.damage.edge_area_mm2),
    ("delam.", "mm²", |s| {
        s.delamination_mm2.iter().fold(0.0, |a, b| a + b)
    }),
    ("v", "m/s", |s| s.current.projectile.velocity_down_m_s()),
    ("broken", "%", |s| {
        s.current.damage.broken_bond_fraction * 100.0
    }),
];

/// The numbers of the two runs and their difference.
fn render_pair_numbers(
    frame: &mut Frame,
    area: Rect,
    theme: &Theme,
    p: &PairView,
    snaps: [Option<&Snapshot>; 2],
) {
    let panel = block(theme, " Numbers ");
    let inner = panel.inner(area);
    frame.render_widget(panel, area);
    // Names that do not fit a column are written above the table and the columns called A and B.
    let column = usize::from(inner.width.saturating_sub(14) / 3);
    let long = p.names.iter().any(|n| n.chars().count() > column);
    let [legend, area] = Layout::vertical([
        Constraint::Length(if long { 2 } else { 0 }),
        Constraint::Fill(1),
    ])
    .areas(inner);
    let heads = if long {
        let lines: Vec<Line> = ["A", "B"]
            .iter()
            .zip(&p.names)
            .map(|(k, n)| Line::styled(format!("{k} = {n}"), theme.dim))
            .collect();
        frame.render_widget(Paragraph::new(lines), legend);
        ["A".to_string(), "B".to_string()]
    } else {
        p.names.clone()
    };
    let header = Row::new([
        Cell::from(""),
        Cell::from(Line::from(heads[0].clone()).right_aligned()),
        Cell::from(Line::from(heads[1].clone()).right_aligned()),
        Cell::from(Line::from("Δ").right_aligned()),
    ])
    .style(theme.title);
    let cell = |v: Option<f64>| {
        Cell::from(Line::from(v.map_or("–".into(), |v| format!("{v:.1}"))).right_aligned())
    };
    // Delamination only for laminates.
    let laminate = snaps
        .iter()
        .flatten()
        .any(|s| !s.delamination_mm2.is_empty());
    let mut rows: Vec<Row> = QUANTITIES
        .iter()
        .filter(|(name, _, _)| laminate || *name != "delam.")
        .map(|(name, unit, f)| {
            let [a, b] = snaps.map(|s| s.map(f));
            let d = a.zip(b).map(|(a, b)| b - a);
            Row::new([
                Cell::from(Span::styled(format!("{name} {unit}"), theme.dim)),
                cell(a),
                cell(b),
                cell(d),
            ])
        })
        .collect();
    let fate = |s: Option<&Snapshot>| {
        s.map_or("–", |s| {
            let p = &s.current.projectile;
            if p.perforated {
                "perf."
            } else if p.rebounded {
                "rebound"
            } else {
                "–"
            }
        })
    };
    rows.push(Row::new([
        Cell::from(Span::styled("ball", theme.dim)),
        Cell::from(Line::from(fate(snaps[0])).right_aligned()),
        Cell::from(Line::from(fate(snaps[1])).right_aligned()),
        Cell::from(""),
    ]));
    let widths = [
        Constraint::Length(11),
        Constraint::Fill(1),
        Constraint::Fill(1),
        Constraint::Fill(1),
    ];
    let table = TableWidget::new(rows, widths)
        .header(header)
        .column_spacing(1);
    frame.render_widget(table, area);
}

/// The keys, over the screen.
fn render_help(frame: &mut Frame, area: Rect, theme: &Theme) {
    let width = 62.min(area.width);
    let height = (BINDINGS.len() as u16 + 4).min(area.height);
    let r = Rect::new(
        area.x + (area.width - width) / 2,
        area.y + (area.height - height) / 2,
        width,
        height,
    );
    frame.render_widget(Clear, r);
    let panel = block(theme, " Keys of pdimpact view ");
    let mut lines: Vec<Line> = BINDINGS
        .iter()
        .map(|b| {
            Line::from(vec![
                Span::styled(
                    format!(" {:<7}", b.shown),
                    theme.accent.add_modifier(Modifier::BOLD),
                ),
                Span::raw(b.help),
            ])
        })
        .collect();
    lines.push(Line::styled(" any key closes this", theme.dim));
    frame.render_widget(Paragraph::new(lines).block(panel), r);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sweep's columns, as `cli::view::sweep` makes them.
    fn sweep_columns() -> Vec<Column> {
        vec![
            Column::text("point"),
            Column::number("v0", "m/s").keep(9),
            Column::number("top", "mm²").keep(7),
            Column::number("bottom", "mm²").short("bot").keep(7),
            Column::number("edge", "mm²").keep(2),
            Column::number("v_res", "m/s").keep(4),
            Column::text("perforated").short("perf.").keep(3),
            Column::text("state").keep(8),
        ]
    }

    /// The widest cells of a sweep of four points (`v100`, `100`, `31.25`, …, `done`).
    const CONTENT: [u16; 8] = [4, 3, 5, 5, 5, 4, 3, 4];

    fn names(f: &Fitted) -> Vec<String> {
        f.shown.iter().map(|(_, _, rows)| rows.join("/")).collect()
    }

    #[test]
    fn wide_tables_have_one_row_headings_with_units() {
        // 200 columns: the table gets 55 % (110), 104 inside its borders, mark and highlight.
        let f = fit_columns(&sweep_columns(), &CONTENT, 104, COLUMN_SPACING);
        assert!(!f.two_rows);
        assert_eq!(names(&f)[3], "bottom mm²");
        assert_eq!(f.shown.len(), 8);
    }

    #[test]
    fn at_120_columns_the_units_go_under_the_names() {
        // 120 columns: the table is 66 wide beside the chart, 60 inside. One row needs
        // 5+6+7+10+8+9+10+5 = 60 plus 7 spacings of 2 = 74; two rows 44 + 14 = 58.
        let f = fit_columns(&sweep_columns(), &CONTENT, 60, COLUMN_SPACING);
        assert!(f.two_rows);
        assert_eq!(names(&f)[3], "bottom/mm²");
        assert_eq!(names(&f)[6], "perforated");
        assert_eq!(f.shown.len(), 8, "nothing hidden");
    }

    #[test]
    fn at_80_columns_the_full_width_table_keeps_one_row() {
        // 80 columns: the table is the whole width (the chart goes under it), 74 inside.
        let f = fit_columns(&sweep_columns(), &CONTENT, 74, COLUMN_SPACING);
        assert!(!f.two_rows);
        assert_eq!(f.shown.len(), 8);
    }

    #[test]
    fn narrower_tables_shorten_names_then_hide_the_least_useful_first() {
        // Short names over units: 5+3+5+5+5+5+5+5 = 38 plus 14 = 52.
        let f = fit_columns(&sweep_columns(), &CONTENT, 52, COLUMN_SPACING);
        assert_eq!(names(&f)[3], "bot/mm²");
        assert_eq!(names(&f)[6], "perf.");
        assert_eq!(f.shown.len(), 8);
        // Two columns less room: the edge area goes first, then perforation, and the state stays.
        let f = fit_columns(&sweep_columns(), &CONTENT, 50, COLUMN_SPACING);
        let shown: Vec<usize> = f.shown.iter().map(|(k, _, _)| *k).collect();
        assert_eq!(shown, [0, 1, 2, 3, 5, 6, 7]);
        let f = fit_columns(&sweep_columns(), &CONTENT, 40, COLUMN_SPACING);
        let shown: Vec<usize> = f.shown.iter().map(|(k, _, _)| *k).collect();
        assert_eq!(shown, [0, 1, 2, 3, 5, 7]);
        // However narrow, the first column stays.
        let f = fit_columns(&sweep_columns(), &CONTENT, 3, COLUMN_SPACING);
        assert_eq!(f.shown.first().map(|s| s.0), Some(0));
    }
}
