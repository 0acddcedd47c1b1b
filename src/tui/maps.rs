//! The heat-map regions: faces and edge slice, cross-section, delamination per interface, and compare
//! mode's PMB / rate / difference grid. Each map is a bordered panel titled with its damaged area; the
//! cell under the mouse is highlighted and described in the panel's bottom border.

use ratatui::layout::{Constraint, Direction, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};
use ratatui::Frame;

use super::app::{layer_grid, App, Hitboxes, Hover, Layer, MapId, Source};
use super::heatmap::{y_stretch_for, ColorBar, Heatmap};
use super::style::{block, Tier};
use super::theme::{ColorMap, Theme};
use crate::config::layup::FibreDirection;
use crate::export::labels;
use crate::export::maps::difference;
use crate::snapshot::{Grid, Snapshot};

/// How one heat map is coloured.
#[derive(Debug, Clone, Copy)]
struct Scale {
    map: ColorMap,
    range: (f32, f32),
}

/// Damage φ over 0..1.
const DAMAGE: Scale = Scale {
    map: ColorMap::Damage,
    range: (0.0, 1.0),
};
/// Signed difference of damage over −1..1.
const DIFFERENCE: Scale = Scale {
    map: ColorMap::IceFire,
    range: (-1.0, 1.0),
};
/// Broken fraction of interlayer bonds over 0..1.
const DELAMINATION: Scale = Scale {
    map: ColorMap::Viridis,
    range: (0.0, 1.0),
};

fn scale_of(map: MapId) -> Scale {
    match (map.source, map.layer) {
        (Source::Difference, _) => DIFFERENCE,
        (_, Layer::Delamination(_)) => DELAMINATION,
        _ => DAMAGE,
    }
}

/// The smallest of 0.1, 0.2, 0.25, 0.5, 1 at or above `v`: a symmetric range that makes small
/// differences visible while keeping round colour-bar labels.
fn nice_range(v: f32) -> f32 {
    [0.1, 0.2, 0.25, 0.5, 1.0]
        .into_iter()
        .find(|&r| v <= r + 1e-6)
        .unwrap_or(1.0)
}

/// The largest |value| of some grids (0 if none).
fn max_abs<'a>(grids: impl IntoIterator<Item = &'a Grid>) -> f32 {
    grids
        .into_iter()
        .flat_map(|g| g.values.iter())
        .filter(|v| v.is_finite())
        .fold(0.0, |m, v| m.max(v.abs()))
}

/// Columns of a vertical colour bar with one-decimal labels ("-1.0" is the widest).
fn bar_width(scale: Scale) -> u16 {
    ColorBar::new(scale.map, super::theme::ColorDepth::TrueColor)
        .range(scale.range.0, scale.range.1)
        .width()
}

/// A square-cell map panel of `grid` in `area` (border included): the heat map, the hover highlight and
/// description, and its hit box. `stretch` is the vertical stretch (1 for faces).
#[allow(clippy::too_many_arguments)]
fn map_panel(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    id: MapId,
    grid: Option<&Grid>,
    title: Line<'_>,
    stretch: Option<u16>,
    hits: &mut Hitboxes,
) {
    map_panel_scaled(
        frame,
        area,
        (&app.theme, app.hover),
        id,
        grid,
        title,
        stretch,
        scale_of(id),
        hits,
    );
}

/// [`map_panel`] with an explicit colour scale, drawn with a theme and the cell under the mouse (if any)
/// rather than a whole [`App`], so that [`render_pair`] can draw runs that are not the explorer's.
#[allow(clippy::too_many_arguments)]
fn map_panel_scaled(
    frame: &mut Frame,
    area: Rect,
    (theme, hover): (&Theme, Option<Hover>),
    id: MapId,
    grid: Option<&Grid>,
    title: Line<'_>,
    stretch: Option<u16>,
    scale: Scale,
    hits: &mut Hitboxes,
) {
    let mut panel = block(theme, title);
    let inner = panel.inner(area);
    let Some(grid) = grid else {
        frame.render_widget(panel, area);
        let text = Paragraph::new(Line::styled("waiting for the run…", theme.dim)).centered();
        frame.render_widget(text, inner.centered_vertically(Constraint::Length(1)));
        return;
    };
    let stretch = stretch.unwrap_or_else(|| y_stretch_for(grid, inner, 2));
    let hovered = hover.filter(|h| h.map == id).map(|h| h.cell);
    if let Some(cell) = hovered {
        let text = hover_text(id, grid, cell);
        panel = panel.title_bottom(Line::styled(format!(" {text} "), theme.accent).right_aligned());
    }
    frame.render_widget(panel, area);
    let heatmap = Heatmap::new(grid)
        .range(scale.range.0, scale.range.1)
        .color_map(scale.map)
        .depth(theme.depth)
        .glyphs(theme.glyphs)
        .y_stretch(stretch)
        .highlight(hovered);
    frame.render_widget(heatmap, inner);
    hits.maps.push((id, inner, stretch));
}

/// The vertical stretch that makes a thin grid as tall as a panel's inside (as far as its width allows).
fn fill_stretch(grid: &Grid, panel: Rect) -> u16 {
    let inner = Rect::new(
        panel.x,
        panel.y,
        panel.width.saturating_sub(2),
        panel.height.saturating_sub(2),
    );
    let px_per_row = (2 * u32::from(inner.height) / grid.height.max(1) as u32).max(2);
    y_stretch_for(grid, inner, px_per_row)
}

/// What the mouse points at: position and value of a grid cell.
pub fn hover_text(id: MapId, grid: &Grid, (col, row): (usize, usize)) -> String {
    let value = grid.get(col, row).unwrap_or(f32::NAN);
    let quantity = match (id.source, id.layer) {
        (Source::Difference, _) => "Δφ",
        (_, Layer::Delamination(_)) => "broken",
        _ => "φ",
    };
    let value = if value.is_finite() {
        format!("{quantity} {value:.2}")
    } else {
        "no node".to_string()
    };
    let mm = |origin: f64, index: usize, size: f64| (origin + index as f64 * size) * 1e3;
    match id.layer {
        Layer::Edge => {
            let theta = (col as f64 + 0.5) * 360.0 / grid.width.max(1) as f64;
            format!("θ {theta:.0}° layer {} · {value}", row + 1)
        }
        Layer::Cross => format!(
            "x {:.1} mm layer {} · {value}",
            mm(grid.origin_x, col, grid.cell_width_m),
            row + 1
        ),
        _ => format!(
            "x {:.1} y {:.1} mm · {value}",
            mm(grid.origin_x, col, grid.cell_width_m),
            mm(grid.origin_y, row, grid.cell_height_m)
        ),
    }
}

/// A title line: name, then the area in the accent style.
fn titled<'a>(app: &App, name: &str, area_mm2: Option<f64>) -> Line<'a> {
    let mut spans = vec![Span::styled(format!(" {name} "), app.theme.title)];
    if let Some(a) = area_mm2 {
        spans.push(Span::styled(format!("{a:.1} mm² "), app.theme.accent));
    }
    Line::from(spans)
}

/// The first of `options` (name, accent text) whose title fits on the top border of a panel `width`
/// columns wide (corners excluded), else the last: the title says as much as the panel has room for.
fn fitted<'a>(theme: &Theme, width: u16, options: &[(&str, Option<String>)]) -> Line<'a> {
    let room = usize::from(width.saturating_sub(2));
    let length = |(name, extra): &(&str, Option<String>)| {
        name.chars().count() + 2 + extra.as_ref().map_or(0, |e| e.chars().count() + 1)
    };
    let Some(choice) = options
        .iter()
        .find(|o| length(o) <= room)
        .or(options.last())
    else {
        return Line::default();
    };
    let mut spans = vec![Span::styled(format!(" {} ", choice.0), theme.title)];
    if let Some(e) = &choice.1 {
        spans.push(Span::styled(format!("{e} "), theme.accent));
    }
    Line::from(spans)
}

/// A vertical colour bar with a heading, in `area` (top row = heading).
fn colour_bar(frame: &mut Frame, area: Rect, app: &App, scale: Scale, heading: &str) {
    if area.height < 3 || area.width < 3 {
        return;
    }
    let [head, bar] = Layout::vertical([Constraint::Length(1), Constraint::Fill(1)]).areas(area);
    frame.render_widget(
        Paragraph::new(Span::styled(heading.to_string(), app.theme.dim)),
        head,
    );
    let bar_widget = ColorBar::new(scale.map, app.theme.depth)
        .glyphs(app.theme.glyphs)
        .range(scale.range.0, scale.range.1)
        .label_style(app.theme.dim);
    frame.render_widget(bar_widget, bar);
}

/// Size of a square map panel (border included) for a round plate: the largest that fits `columns`
/// side by side in `width` (with gaps) and `height` rows.
fn square_panel(width: u16, height: u16, columns: u16) -> (u16, u16) {
    let per_column = width.saturating_sub(columns.saturating_sub(1)) / columns.max(1);
    let inner_w = per_column
        .saturating_sub(2)
        .min(2 * height.saturating_sub(2));
    let inner_h = inner_w.div_ceil(2);
    (inner_w + 2, inner_h + 2)
}

/// Faces view: top and bottom face maps side by side with a shared colour bar, the edge slice under
/// them, and (large layout) the cross-section under that.
pub fn render_faces(frame: &mut Frame, area: Rect, app: &App, tier: Tier, hits: &mut Hitboxes) {
    let snapshot = app.shown().map(|s| &**s);
    let layers = snapshot.map_or(6, |s| s.edge.height.max(1)) as u16;
    let (edge_min, cross_min) = match tier {
        Tier::Compact => (4, 0),
        Tier::Medium => (layers + 2, 0),
        Tier::Large => (layers + 3, layers + 3),
    };
    let bar_w = bar_width(DAMAGE);
    let avail = area.height.saturating_sub(edge_min + cross_min);
    let (panel_w, panel_h) = square_panel(area.width.saturating_sub(bar_w + 1), avail, 2);
    let [maps_row, edge, cross] = Layout::vertical([
        Constraint::Length(panel_h),
        Constraint::Fill(1),
        Constraint::Length(if cross_min > 0 {
            (area.height.saturating_sub(panel_h) / 2).max(cross_min)
        } else {
            0
        }),
    ])
    .areas(area);
    let [_, top, _, bottom, _, bar, _] = Layout::horizontal([
        Constraint::Fill(1),
        Constraint::Length(panel_w),
        Constraint::Length(1),
        Constraint::Length(panel_w),
        Constraint::Length(1),
        Constraint::Length(bar_w),
        Constraint::Fill(1),
    ])
    .areas(maps_row);
    let damage = snapshot.map(|s| s.current.damage);
    face_panel(frame, top, app, Source::Main, Layer::Top, snapshot, hits);
    face_panel(
        frame,
        bottom,
        app,
        Source::Main,
        Layer::Bottom,
        snapshot,
        hits,
    );
    colour_bar(
        frame,
        bar.inner(ratatui::layout::Margin::new(0, 1)),
        app,
        DAMAGE,
        "φ",
    );
    map_panel(
        frame,
        edge,
        app,
        MapId {
            source: Source::Main,
            layer: Layer::Edge,
        },
        snapshot.map(|s| &s.edge),
        edge_title(app, damage.map(|d| d.edge_area_mm2), snapshot, edge.width),
        snapshot.map(|s| fill_stretch(&s.edge, edge)),
        hits,
    );
    if cross.height > 0 {
        render_cross_section(frame, cross, app, hits);
    }
}

fn edge_title<'a>(app: &App, area_mm2: Option<f64>, s: Option<&Snapshot>, width: u16) -> Line<'a> {
    let mut line = titled(app, "Edge slice", area_mm2);
    if width >= 60 {
        let k = s.map_or(0, |s| s.edge.height);
        line.push_span(Span::styled(
            format!("unrolled 0→360°, {k} layers bottom→top "),
            app.theme.dim,
        ));
    }
    line
}

/// One face panel (top or bottom) of a source.
fn face_panel(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    source: Source,
    layer: Layer,
    snapshot: Option<&Snapshot>,
    hits: &mut Hitboxes,
) {
    let (name, area_mm2) = match layer {
        Layer::Top => ("Top", snapshot.map(|s| s.current.damage.top_area_mm2)),
        _ => ("Bottom", snapshot.map(|s| s.current.damage.bottom_area_mm2)),
    };
    let name = if area.width >= 30 {
        format!("{name} face")
    } else {
        name.to_string()
    };
    let grid = snapshot.and_then(|s| super::app::layer_grid(s, layer));
    map_panel(
        frame,
        area,
        app,
        MapId { source, layer },
        grid,
        titled(app, &name, area_mm2),
        Some(1),
        hits,
    );
}

/// The cross-section y = 0 with layer labels on the left and x labels under it.
pub fn render_cross_section(frame: &mut Frame, area: Rect, app: &App, hits: &mut Hitboxes) {
    let theme = &app.theme;
    let snapshot = app.shown().map(|s| &**s);
    let id = MapId {
        source: Source::Main,
        layer: Layer::Cross,
    };
    let Some(s) = snapshot else {
        map_panel(
            frame,
            area,
            app,
            id,
            None,
            titled(app, "Cross-section", None),
            None,
            hits,
        );
        return;
    };
    let grid = &s.cross_section;
    let outer = block(theme, Line::default()).inner(area);
    // Gutter for layer labels, one row for x labels.
    let [gutter, plot] =
        Layout::horizontal([Constraint::Length(4), Constraint::Fill(1)]).areas(outer);
    let [plot, axis] = Layout::vertical([Constraint::Fill(1), Constraint::Length(1)]).areas(plot);
    let px_per_row = (2 * u32::from(plot.height) / grid.height.max(1) as u32).max(2);
    let stretch = y_stretch_for(grid, plot, px_per_row);
    let heatmap = Heatmap::new(grid).y_stretch(stretch);
    let hovered = app.hover.filter(|h| h.map == id).map(|h| h.cell);
    let mut title = titled(app, "Cross-section y = 0", None);
    title.push_span(Span::styled(
        format!("z ×{stretch} ({} layers) ", grid.height),
        theme.dim,
    ));
    let mut panel = block(theme, title);
    if let Some(cell) = hovered {
        panel = panel.title_bottom(
            Line::styled(format!(" {} ", hover_text(id, grid, cell)), theme.accent).right_aligned(),
        );
    }
    frame.render_widget(panel, area);
    frame.render_widget(
        heatmap
            .depth(theme.depth)
            .glyphs(theme.glyphs)
            .range(DAMAGE.range.0, DAMAGE.range.1)
            .color_map(DAMAGE.map)
            .highlight(hovered),
        plot,
    );
    hits.maps.push((id, plot, stretch));
    let Some(placement) = heatmap.placement(plot) else {
        return;
    };
    // Layer labels: the top and bottom layer, and every layer when there is room.
    let every = if placement.height_px >= 2 * grid.height as u32 * 2 {
        1
    } else {
        grid.height.max(1)
    };
    for k in (0..grid.height).filter(|k| k % every == 0 || *k == grid.height - 1) {
        if let Some(p) = heatmap.position_of(plot, 0, k) {
            let label = if k == grid.height - 1 {
                "top".to_string()
            } else if k == 0 {
                "bot".to_string()
            } else {
                format!("{:>3}", k + 1)
            };
            frame.render_widget(
                Paragraph::new(Span::styled(label, theme.dim)),
                Rect::new(gutter.x, p.y, gutter.width, 1),
            );
        }
    }
    let x_mm = |col: usize| (grid.origin_x + col as f64 * grid.cell_width_m) * 1e3;
    let cells = placement.cells();
    let axis_area = Rect::new(cells.x, axis.y, cells.width, 1);
    let left = format!("{:.0} mm", x_mm(0));
    let right = format!("{:.0} mm", x_mm(grid.width.saturating_sub(1)));
    let [l, c, r] = Layout::horizontal([
        Constraint::Fill(1),
        Constraint::Length(1),
        Constraint::Fill(1),
    ])
    .areas(axis_area);
    frame.render_widget(Paragraph::new(Span::styled(left, theme.dim)), l);
    frame.render_widget(Paragraph::new(Span::styled("0", theme.dim)), c);
    frame.render_widget(
        Paragraph::new(Span::styled(right, theme.dim)).right_aligned(),
        r,
    );
}

/// Cross-section view: the section as large as it fits, and the faces' colour bar.
pub fn render_cross_section_view(frame: &mut Frame, area: Rect, app: &App, hits: &mut Hitboxes) {
    let bar_w = bar_width(DAMAGE);
    let [section, _, bar] = Layout::horizontal([
        Constraint::Fill(1),
        Constraint::Length(1),
        Constraint::Length(bar_w),
    ])
    .areas(area);
    render_cross_section(frame, section, app, hits);
    colour_bar(
        frame,
        bar.inner(ratatui::layout::Margin::new(0, 1)),
        app,
        DAMAGE,
        "φ",
    );
}

/// Delamination view: one map per interface (bottom first), or why there is none.
pub fn render_delamination(frame: &mut Frame, area: Rect, app: &App, hits: &mut Hitboxes) {
    let theme = &app.theme;
    let Some(s) = app.shown().map(|s| &**s) else {
        let panel = block(theme, titled(app, "Delamination", None));
        frame.render_widget(panel, area);
        return;
    };
    let n = s.delamination.len();
    if n == 0 {
        let panel = block(theme, titled(app, "Delamination", None));
        let inner = panel.inner(area);
        frame.render_widget(panel, area);
        let first = "Isotropic plate: no plies, so no interfaces to delaminate.";
        let second = "Choose a laminate preset (p) to see, per interface k|k+1, the fraction of \
                      interlayer bonds that broke.";
        let width = usize::from(inner.width);
        let height = (super::panels::wrap(first, width).len()
            + 1
            + super::panels::wrap(second, width).len()
            + 1) as u16;
        let text = vec![
            Line::styled(first, theme.title),
            Line::raw(""),
            Line::styled(second, theme.dim),
        ];
        let paragraph = Paragraph::new(text).centered().wrap(Wrap { trim: true });
        frame.render_widget(
            paragraph,
            inner.centered_vertically(Constraint::Length(height)),
        );
        return;
    }
    let bar_w = bar_width(DELAMINATION);
    let [maps_area, _, bar] = Layout::horizontal([
        Constraint::Fill(1),
        Constraint::Length(1),
        Constraint::Length(bar_w),
    ])
    .areas(area);
    // The column count that gives the largest square panels.
    let best = (1..=n as u16)
        .map(|cols| {
            let rows = (n as u16).div_ceil(cols);
            let (w, h) = square_panel(maps_area.width, maps_area.height / rows, cols);
            (w, h, cols, rows)
        })
        .max_by_key(|&(w, _, _, _)| w)
        .unwrap_or((0, 0, 1, 1));
    let (w, h, cols, rows) = best;
    let plies = labels::plies(&app.main.scenario.spec.material);
    let row_areas = Layout::vertical(vec![Constraint::Length(h); rows as usize]).split(maps_area);
    for (k, (grid, area_mm2)) in s.delamination.iter().zip(&s.delamination_mm2).enumerate() {
        let (r, c) = (k as u16 / cols, k as u16 % cols);
        let Some(row) = row_areas.get(r as usize) else {
            continue;
        };
        let cell = Rect::new(row.x + c * (w + 1), row.y, w, h).intersection(*row);
        map_panel(
            frame,
            cell,
            app,
            MapId {
                source: Source::Main,
                layer: Layer::Delamination(k),
            },
            Some(grid),
            titled(app, &interface_name(&plies, k, w), Some(*area_mm2)),
            Some(1),
            hits,
        );
    }
    colour_bar(
        frame,
        bar.inner(ratatui::layout::Margin::new(0, 1)),
        app,
        DELAMINATION,
        "broken",
    );
}

/// The interface's name as in every picture ([`labels::interface_label`], `−45|0 (plies 2|3)`), or in
/// a narrower panel its ply angles (`−45|0`; `plies 2|3` when the angles are not known).
fn interface_name(plies: &[FibreDirection], k: usize, width: u16) -> String {
    let full = labels::interface_label(plies, k);
    // The title also holds the damaged area (`12.3 mm² `) and the borders.
    if full.chars().count() + 12 <= usize::from(width) {
        return full;
    }
    match (plies.get(k), plies.get(k + 1)) {
        (Some(&a), Some(&b)) => format!("{}|{}", labels::angle(a), labels::angle(b)),
        _ => format!("plies {}", labels::interface_plies(k)),
    }
}

/// Two runs side by side with their difference: what compare mode shows (PMB | rate | rate − PMB), and
/// what `pdimpact view` shows for two runs of a sweep, a compare folder or a scorecard.
#[derive(Debug, Clone, Copy)]
pub struct Pair<'a> {
    /// Short names of the two runs for the titles, e.g. `PMB` and `rate`, or `v040` and `v080`.
    pub names: [&'a str; 2],
    /// Their snapshots, if there are any yet ("waiting for the run…" is drawn otherwise).
    pub snapshots: [Option<&'a Snapshot>; 2],
}

/// Compare mode: rows top / bottom, columns PMB, rate, rate − PMB; colour bars underneath.
pub fn render_compare(frame: &mut Frame, area: Rect, app: &App, _tier: Tier, hits: &mut Hitboxes) {
    if app.compare.is_none() {
        return;
    }
    let pair = Pair {
        names: ["PMB", "rate"],
        snapshots: [Source::Pmb, Source::Rate].map(|s| app.snapshot(s).map(|s| &**s)),
    };
    render_pair(frame, area, (&app.theme, app.hover), &pair, hits);
}

/// Rows top / bottom, columns the first run, the second and second − first, colour bars underneath.
/// The maps are identified as [`Source::Pmb`], [`Source::Rate`] and [`Source::Difference`] (the first
/// and second of the pair) for the mouse.
pub fn render_pair(
    frame: &mut Frame,
    area: Rect,
    look: (&Theme, Option<Hover>),
    pair: &Pair,
    hits: &mut Hitboxes,
) {
    let [maps_area, bars] =
        Layout::vertical([Constraint::Fill(1), Constraint::Length(2)]).areas(area);
    let (w, h) = square_panel(maps_area.width, maps_area.height / 2, 3);
    let [_, row_top, row_bottom, _] = Layout::vertical([
        Constraint::Fill(1),
        Constraint::Length(h),
        Constraint::Length(h),
        Constraint::Fill(1),
    ])
    .areas(maps_area);
    let diffs: Vec<Option<Grid>> = [Layer::Top, Layer::Bottom]
        .into_iter()
        .map(|layer| match pair.snapshots {
            [Some(a), Some(b)] => difference(layer_grid(a, layer)?, layer_grid(b, layer)?),
            _ => None,
        })
        .collect();
    // One symmetric range for both difference maps, rounded to a readable bound.
    let r = nice_range(max_abs(diffs.iter().flatten()));
    let diff_scale = Scale {
        map: DIFFERENCE.map,
        range: (-r, r),
    };
    for (row, layer, diff) in [
        (row_top, Layer::Top, &diffs[0]),
        (row_bottom, Layer::Bottom, &diffs[1]),
    ] {
        let [_, a, _, b, _, d, _] = compare_columns(row, w);
        compare_run_panel(frame, a, look, pair, 0, layer, hits);
        compare_run_panel(frame, b, look, pair, 1, layer, hits);
        compare_difference_panel(frame, d, look, pair, layer, diff.as_ref(), diff_scale, hits);
    }
    compare_bars(frame, compare_columns(bars, w), look.0, diff_scale);
}

/// The three columns `w` wide of a compare row, centred with one column between them:
/// `[_, pmb, _, rate, _, difference, _]`.
fn compare_columns(row: Rect, w: u16) -> [Rect; 7] {
    Layout::horizontal([
        Constraint::Fill(1),
        Constraint::Length(w),
        Constraint::Length(1),
        Constraint::Length(w),
        Constraint::Length(1),
        Constraint::Length(w),
        Constraint::Fill(1),
    ])
    .areas(row)
}

/// The name of a compare face for titles.
fn face_name(layer: Layer) -> &'static str {
    if layer == Layer::Top {
        "top"
    } else {
        "bottom"
    }
}

/// The damaged area of a face of a snapshot (mm²), if there is a snapshot.
fn face_area(s: Option<&Snapshot>, layer: Layer) -> Option<f64> {
    s.map(|s| match layer {
        Layer::Top => s.current.damage.top_area_mm2,
        _ => s.current.damage.bottom_area_mm2,
    })
}

/// One face of run `k` (0 or 1) of a pair, titled with the run, the face and its damaged area as far
/// as they fit.
fn compare_run_panel(
    frame: &mut Frame,
    panel: Rect,
    look: (&Theme, Option<Hover>),
    pair: &Pair,
    k: usize,
    layer: Layer,
    hits: &mut Hitboxes,
) {
    let label = pair.names[k];
    let source = [Source::Pmb, Source::Rate][k];
    let snap = pair.snapshots[k];
    let grid = snap.and_then(|s| layer_grid(s, layer));
    let both = format!("{label} {}", face_name(layer));
    let area = face_area(snap, layer);
    let title = fitted(
        look.0,
        panel.width,
        &[
            (&both, area.map(|a| format!("{a:.1} mm²"))),
            (&both, area.map(|a| format!("{a:.1}"))),
            (&both, None),
            (label, area.map(|a| format!("{a:.1}"))),
            (label, None),
        ],
    );
    map_panel_scaled(
        frame,
        panel,
        look,
        MapId { source, layer },
        grid,
        title,
        Some(1),
        DAMAGE,
        hits,
    );
}

/// The second − first map of a face, titled with the difference of the damaged areas as far as it fits.
#[allow(clippy::too_many_arguments)]
fn compare_difference_panel(
    frame: &mut Frame,
    panel: Rect,
    look: (&Theme, Option<Hover>),
    pair: &Pair,
    layer: Layer,
    diff: Option<&Grid>,
    scale: Scale,
    hits: &mut Hitboxes,
) {
    let id = MapId {
        source: Source::Difference,
        layer,
    };
    let delta = match pair.snapshots.map(|s| face_area(s, layer)) {
        [Some(a), Some(b)] => Some(b - a),
        _ => None,
    };
    let name = format!("{} − {} {}", pair.names[1], pair.names[0], face_name(layer));
    let short = format!("{} − {}", pair.names[1], pair.names[0]);
    let title = fitted(
        look.0,
        panel.width,
        &[
            (&name, delta.map(|x| format!("{x:+.1} mm²"))),
            (&name, delta.map(|x| format!("{x:+.1}"))),
            // The face before the number: the side table has the numbers too.
            (&name, None),
            (&short, delta.map(|x| format!("{x:+.1}"))),
            (&short, None),
            ("Δ", delta.map(|x| format!("{x:+.1}"))),
            ("Δ", None),
        ],
    );
    map_panel_scaled(frame, panel, look, id, diff, title, Some(1), scale, hits);
}

/// Horizontal colour bars under the compare maps: damage under the two runs, the difference (over
/// `diff_scale`) under the third column.
fn compare_bars(frame: &mut Frame, columns: [Rect; 7], theme: &Theme, diff_scale: Scale) {
    let [_, a, _, b, _, d, _] = columns;
    let damage_bar = Rect::new(a.x, a.y, b.right().saturating_sub(a.x), a.height);
    frame.render_widget(
        ColorBar::new(DAMAGE.map, theme.depth)
            .glyphs(theme.glyphs)
            .direction(Direction::Horizontal)
            .label_style(theme.dim),
        damage_bar,
    );
    let r = diff_scale.range.1;
    frame.render_widget(
        ColorBar::new(DIFFERENCE.map, theme.depth)
            .glyphs(theme.glyphs)
            .range(diff_scale.range.0, diff_scale.range.1)
            .precision(if r < 0.5 { 2 } else { 1 })
            .direction(Direction::Horizontal)
            .label_style(theme.dim),
        d,
    );
}
