//! The text regions: the parameters form, the energy budget, the time-series chart, the run facts,
//! and compare mode's side column.

use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Chart, Dataset, GraphType, Paragraph};
use ratatui::Frame;

use super::app::{App, Hitboxes, RunView};
use super::form::{format_number, FieldId, Problem};
use super::history::Timeline;
use super::style::{block, edited_style, fg, fixed, palette, Tier};
use super::theme::Theme;
use crate::snapshot::{Sample, Snapshot};

/// Rows the parameters panel needs at `width` columns: one per field, the problem lines, the focused
/// field's help (wrapped), and the border.
pub fn params_height(app: &App, width: u16) -> u16 {
    let inner = width.saturating_sub(2);
    let problem_lines = problem_lines(app, inner).len() as u16;
    let help_lines = wrap(&field_help(app), usize::from(inner)).len() as u16;
    FieldId::ALL.len() as u16 + problem_lines + help_lines + 2
}

/// The line under the parameters: the focused field, and the keys that change it.
fn field_help(app: &App) -> String {
    let form = &app.form;
    if form.editing.is_some() {
        return "Enter accepts · Esc cancels".to_string();
    }
    match form.focus {
        FieldId::Preset => "Enter/p: list · h l cycle".to_string(),
        FieldId::Model => "Enter/h/l toggles".to_string(),
        FieldId::Layup => "Enter types, e.g. [0/90]3".to_string(),
        f => format!("{} · Enter/h/l", f.description()),
    }
}

/// Greedy word wrap of `text` to `width` columns (words longer than a line are cut).
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let width = width.max(8);
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let needed = line.chars().count() + usize::from(!line.is_empty()) + word.chars().count();
        if needed > width && !line.is_empty() {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
        while line.chars().count() > width {
            let head: String = line.chars().take(width).collect();
            line = line.chars().skip(width).collect();
            lines.push(head);
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

/// The problem to show in the form (the form's own, or the run's failure when it names a form field),
/// wrapped to `width`; a ply-stack error keeps its text and caret lines unwrapped so they line up.
fn problem_lines(app: &App, width: u16) -> Vec<(Option<FieldId>, String)> {
    let width = usize::from(width.saturating_sub(3));
    let (field, lines, keep_tail) = if let Some(p) = app.form.problem() {
        (p.field(), p.lines(), matches!(p, Problem::Layup(_)))
    } else if let Some(f) = app.main.failure() {
        match f.field.as_deref().and_then(FieldId::for_key) {
            Some(field) => (
                Some(field),
                f.message.lines().map(str::to_string).collect(),
                f.message.lines().count() > 1,
            ),
            None => return Vec::new(),
        }
    } else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (i, line) in lines.into_iter().enumerate() {
        if keep_tail && i > 0 {
            out.push((field, line));
        } else {
            out.extend(wrap(&line, width).into_iter().map(|l| (field, l)));
        }
    }
    out
}

/// The parameters panel: one row per field, edited values marked `*`, the value being typed with its
/// cursor, problems under their field.
pub fn render_params(frame: &mut Frame, area: Rect, app: &App, hits: &mut Hitboxes) {
    let theme = &app.theme;
    let form = &app.form;
    let mut panel = block(theme, " Parameters ");
    if form.is_dirty() {
        panel = panel.title(Line::styled(" * r applies ", edited_style(theme)).right_aligned());
    }
    let inner = panel.inner(area);
    frame.render_widget(panel, area);
    let problems = problem_lines(app, inner.width);
    let mut lines: Vec<Line> = Vec::new();
    let label_width = 7;
    for field in FieldId::ALL {
        let focused = form.focus == field;
        let edited = form.is_edited(field);
        let marker = if focused { "▸" } else { " " };
        let label_style = if focused {
            theme.accent.add_modifier(Modifier::BOLD)
        } else {
            theme.dim
        };
        let mut spans = vec![
            Span::styled(marker, theme.accent),
            Span::styled(format!("{:<label_width$}", field.label()), label_style),
        ];
        if !form.applies(field) {
            spans.push(Span::styled("— isotropic", theme.dim));
        } else if let (true, Some(input)) = (focused, &form.editing) {
            let chars: Vec<char> = input.value().chars().collect();
            let cursor = input.cursor();
            let before: String = chars[..cursor.min(chars.len())].iter().collect();
            let at: String = chars.get(cursor).map_or(" ".to_string(), |c| c.to_string());
            let after: String = chars.iter().skip(cursor + 1).collect();
            let style = edited_style(theme);
            spans.push(Span::styled(before, style));
            spans.push(Span::styled(at, style.add_modifier(Modifier::REVERSED)));
            spans.push(Span::styled(after, style));
            spans.push(Span::styled(format!(" {}", field.unit()), theme.dim));
        } else {
            let value = form.value(field);
            let unused = field == FieldId::Damping && form.value(FieldId::Model) == "pmb";
            let style = if edited {
                edited_style(theme)
            } else if unused {
                theme.dim
            } else {
                Style::new()
            };
            spans.push(Span::styled(value.to_string(), style));
            if !field.unit().is_empty() {
                spans.push(Span::styled(format!(" {}", field.unit()), theme.dim));
            }
            if edited {
                spans.push(Span::styled("*", edited_style(theme)));
                if inner.width >= 28 {
                    spans.push(Span::styled(
                        format!(" was {}", form.applied_value(field)),
                        theme.dim,
                    ));
                }
            } else if unused && inner.width >= 24 {
                spans.push(Span::styled(" (pmb: χ=0)", theme.dim));
            }
        }
        let row = Rect::new(inner.x, inner.y + lines.len() as u16, inner.width, 1);
        if row.bottom() <= inner.bottom() {
            hits.fields.push((field, row));
        }
        lines.push(Line::from(spans));
        for (_, text) in problems.iter().filter(|(f, _)| *f == Some(field)) {
            lines.push(Line::styled(format!(" {text}"), theme.warn));
        }
    }
    for (_, text) in problems.iter().filter(|(f, _)| f.is_none()) {
        lines.push(Line::styled(text.clone(), theme.warn));
    }
    // Wrapped, so that a long description keeps its keys ("· Enter/h/l") in a narrow column.
    for l in wrap(&field_help(app), usize::from(inner.width)) {
        lines.push(Line::styled(l, theme.dim));
    }
    frame.render_widget(Paragraph::new(lines), inner);
}

/// One energy term: label, value (J), colour.
/// Chart markers per series where colour cannot tell the series apart (no colour) or braille is not
/// available (ASCII glyphs): the n-th series uses the n-th.
pub const SERIES_MARKERS: [char; 6] = ['*', '+', 'o', 'x', '#', '%'];

/// One line dataset per series, and a legend entry per series appended to `title`: a coloured
/// `━name` over braille lines, or `*name`, `+name`, … with each series' own marker
/// ([`SERIES_MARKERS`]) without colour or with ASCII glyphs.
pub fn line_series<'a>(
    theme: &Theme,
    title: &mut Vec<Span<'a>>,
    series: impl Iterator<Item = (&'a str, &'a [(f64, f64)], super::theme::Rgb)>,
) -> Vec<Dataset<'a>> {
    let own_markers = theme.depth == super::theme::ColorDepth::NoColor
        || theme.glyphs == super::theme::Glyphs::Ascii;
    series
        .enumerate()
        .map(|(i, (name, data, rgb))| {
            let (marker, key) = if own_markers {
                let m = SERIES_MARKERS[i % SERIES_MARKERS.len()];
                (Marker::Custom(m), m)
            } else {
                (Marker::Braille, '━')
            };
            title.push(Span::styled(
                format!("{key}{name} "),
                fg(theme, rgb, Modifier::BOLD),
            ));
            Dataset::default()
                .marker(marker)
                .graph_type(GraphType::Line)
                .style(fg(theme, rgb, Modifier::empty()))
                .data(data)
        })
        .collect()
}

fn energy_rows(s: &Sample) -> [(&'static str, f64, super::theme::Rgb); 6] {
    let e = &s.energy;
    [
        ("ball KE", e.projectile_kinetic, palette::PROJECTILE),
        ("plate KE", e.plate_kinetic, palette::PLATE),
        ("strain", e.strain, palette::STRAIN),
        ("damping", e.damping, palette::DAMPING),
        ("broken", e.broken_bonds, palette::BROKEN),
        ("contact", e.contact, palette::CONTACT),
    ]
}

/// A horizontal bar of `fraction` (0..1) of `width` cells with eighth-block precision, or of whole
/// `#` cells with ASCII glyphs.
fn bar(fraction: f64, width: usize, glyphs: super::theme::Glyphs) -> String {
    if glyphs == super::theme::Glyphs::Ascii {
        let n = ((fraction.clamp(0.0, 1.0) * width as f64).round() as usize).min(width);
        return format!("{}{}", "#".repeat(n), " ".repeat(width - n));
    }
    const EIGHTHS: [&str; 8] = ["", "▏", "▎", "▍", "▌", "▋", "▊", "▉"];
    let eighths = (fraction.clamp(0.0, 1.0) * width as f64 * 8.0).round() as usize;
    let mut s = "█".repeat(eighths / 8);
    s.push_str(EIGHTHS[eighths % 8]);
    let used = eighths / 8 + usize::from(!eighths.is_multiple_of(8));
    s.push_str(&" ".repeat(width.saturating_sub(used)));
    s
}

/// The energy budget as bars of the initial kinetic energy, and the balance error; damping and
/// broken bonds (the paper's "damage versus damping" competition) are compared on the last line.
pub fn render_energy(frame: &mut Frame, area: Rect, app: &App) {
    let theme = &app.theme;
    let Some(s) = app.shown().map(|s| &**s) else {
        frame.render_widget(block(theme, " Energy budget "), area);
        return;
    };
    render_energy_of(frame, area, theme, s);
}

fn render_energy_of(frame: &mut Frame, area: Rect, theme: &Theme, s: &Snapshot) {
    let e = &s.current.energy;
    let e0 = e.projectile_kinetic_initial;
    let panel = block(theme, " Energy (J) ")
        .title(Line::styled(format!(" E₀ {e0:.3} "), theme.dim).right_aligned());
    let inner = panel.inner(area);
    frame.render_widget(panel, area);
    let label_w = 9;
    let value_w = 7;
    let bar_w = (inner.width as usize).saturating_sub(label_w + value_w + 1);
    let mut lines: Vec<Line> = energy_rows(&s.current)
        .into_iter()
        .map(|(label, value, rgb)| {
            let style = fg(theme, rgb, Modifier::empty());
            let fraction = if e0 > 0.0 { value / e0 } else { 0.0 };
            Line::from(vec![
                Span::styled(format!("{label:<label_w$}"), theme.dim),
                Span::styled(bar(fraction, bar_w, theme.glyphs), style),
                Span::raw(format!(" {value:>6.3}")),
            ])
        })
        .collect();
    let relative = if e0 > 0.0 {
        100.0 * e.balance_error / e0
    } else {
        0.0
    };
    let style = if relative.abs() > 2.0 {
        theme.warn
    } else {
        theme.dim
    };
    lines.push(Line::styled(
        format!("balance err {:.3} J {relative:+.2}%", e.balance_error),
        style,
    ));
    if e.damping > 0.0 {
        lines.push(Line::from(vec![
            Span::styled("broken", fg(theme, palette::BROKEN, Modifier::BOLD)),
            Span::styled(" : ", theme.dim),
            Span::styled("damping", fg(theme, palette::DAMPING, Modifier::BOLD)),
            Span::styled(
                format!(" = {:.1} : 1", e.broken_bonds / e.damping),
                theme.dim,
            ),
        ]));
    } else {
        lines.push(Line::styled("no damping (PMB bonds)", theme.dim));
    }
    frame.render_widget(Paragraph::new(lines), inner);
}

/// A time series normalised to its largest absolute value (so several fit one axis), and that value.
fn normalised(
    history: &[Sample],
    f: impl Fn(&Sample) -> f64,
    scale: Option<f64>,
) -> (Vec<(f64, f64)>, f64) {
    let max = scale.unwrap_or_else(|| history.iter().map(|s| f(s).abs()).fold(0.0, f64::max));
    let points = history
        .iter()
        .map(|s| (s.t_s * 1e6, if max > 0.0 { f(s) / max } else { 0.0 }))
        .collect();
    (points, max)
}

/// The chart of projectile velocity, contact force and damaged areas over time, each normalised to its
/// full scale (named in the title in the series' colour).
pub fn render_chart(frame: &mut Frame, area: Rect, app: &App, tier: Tier) {
    let theme = &app.theme;
    let Some(s) = app.shown().map(|s| &**s) else {
        frame.render_widget(block(theme, " History "), area);
        return;
    };
    let v0 = s
        .history
        .first()
        .map_or(0.0, |x| x.projectile.velocity_down_m_s())
        .abs()
        .max(1e-9);
    let h = &s.history;
    let (velocity, _) = normalised(h, |x| x.projectile.velocity_down_m_s(), Some(v0));
    let (force, f_max) = normalised(h, |x| x.projectile.contact_force_n, None);
    let a_max = h
        .iter()
        .map(|x| {
            x.damage
                .top_area_mm2
                .max(x.damage.bottom_area_mm2)
                .max(x.damage.edge_area_mm2)
        })
        .fold(0.0, f64::max);
    let (top, _) = normalised(h, |x| x.damage.top_area_mm2, Some(a_max));
    let (bottom, _) = normalised(h, |x| x.damage.bottom_area_mm2, Some(a_max));
    let (edge, _) = normalised(h, |x| x.damage.edge_area_mm2, Some(a_max));
    let series = [
        ("v", &velocity, palette::PROJECTILE),
        ("F", &force, palette::FORCE),
        ("top", &top, palette::BROKEN),
        ("bottom", &bottom, palette::BOTTOM),
        ("edge", &edge, palette::EDGE),
    ];
    let scales = format!("v/{v0:.0} m/s F/{:.2} kN A/{a_max:.0} mm²", f_max * 1e-3);
    let mut title = vec![Span::styled(" History ", theme.title)];
    let datasets = line_series(
        theme,
        &mut title,
        series.iter().map(|(n, d, c)| (*n, &d[..], *c)),
    );
    let end_us = s.end_time_s * 1e6;
    let y_min = velocity.iter().map(|p| p.1).fold(0.0, f64::min).max(-1.0);
    let axes = area.height >= 10 && tier != Tier::Compact;
    let room = usize::from(area.width.saturating_sub(4));
    let bottom_title = if axes {
        format!(" {scales} ")
    } else {
        format!(" 0–{end_us:.0} µs · {scales} ")
    };
    let bottom_title = if bottom_title.chars().count() <= room {
        bottom_title
    } else {
        format!(" 0–{end_us:.0} µs, each / its max ")
    };
    let panel = block(theme, Line::from(title))
        .title_bottom(Line::styled(bottom_title, theme.dim).right_aligned());
    let x_labels = if axes {
        vec![
            Span::raw("0"),
            Span::raw(format!("{:.0}", end_us / 2.0)),
            Span::raw(format!("{end_us:.0} µs")),
        ]
    } else {
        Vec::new()
    };
    let y_labels = if axes {
        vec![Span::raw("0"), Span::raw("max")]
    } else {
        Vec::new()
    };
    let chart = Chart::new(datasets)
        .block(panel)
        .x_axis(
            Axis::default()
                .bounds([0.0, end_us.max(1e-9)])
                .style(theme.dim)
                .labels(x_labels),
        )
        .y_axis(
            Axis::default()
                .bounds([y_min, 1.05])
                .style(theme.dim)
                .labels(y_labels),
        )
        .legend_position(None);
    frame.render_widget(chart, area);
}

/// Facts about the run: lattice size, time step, threads, and the runner's overhead.
pub fn render_info(frame: &mut Frame, area: Rect, app: &App) {
    if area.height < 3 {
        return;
    }
    let theme = &app.theme;
    let panel = block(theme, " Run ");
    let inner = panel.inner(area);
    frame.render_widget(panel, area);
    let mut lines = Vec::new();
    if let (Some(info), Some(s)) = (&app.main.info, app.shown().map(|s| &**s)) {
        lines.push(Line::from(vec![
            Span::raw(format!("{} nodes", info.nodes)),
            Span::styled(" · ", theme.dim),
            Span::raw(format!("{:.2} M bonds", info.bonds as f64 * 1e-6)),
        ]));
        lines.push(Line::from(vec![
            Span::raw(format!("dt {} µs", format_number(s.dt_s * 1e6))),
            Span::styled(format!(" (crit {:.3}) ", info.dt_crit_s * 1e6), theme.dim),
            Span::raw(format!("{} thr", info.threads)),
        ]));
        let stats = &app.main.stats;
        let wall = stats.stepping_s + stats.sampling_s + stats.publishing_s;
        if wall > 0.0 {
            lines.push(Line::styled(
                format!(
                    "snapshots {:.1} % of wall time",
                    100.0 * stats.publishing_s / wall
                ),
                theme.dim,
            ));
        }
        lines.push(Line::styled(
            format!(
                "broken bonds {:.3} %",
                100.0 * s.current.damage.broken_bond_fraction
            ),
            theme.dim,
        ));
        lines.push(Line::styled(frames_line(app), theme.dim));
    } else {
        lines.push(Line::styled("building…", theme.dim));
    }
    frame.render_widget(Paragraph::new(lines), inner);
}

/// The Run panel's line about the past frames: how many, and the ring's memory against its cap (live)
/// or the size of `frames.bin` (recorded).
fn frames_line(app: &App) -> String {
    let mb = |b: usize| b as f64 / f64::from(1u32 << 20);
    match (&app.timeline, &app.recorded) {
        (Timeline::Recorded(f), Some(r)) => format!(
            "{} frames · frames.bin {:.2} MB",
            f.len(),
            r.frames_bytes as f64 / f64::from(1u32 << 20)
        ),
        (Timeline::Recorded(f), None) => format!("{} frames", f.len()),
        (Timeline::Live(ring), _) => format!(
            "frames {} · {:.1}/{:.0} MB",
            ring.len(),
            mb(ring.bytes()),
            mb(ring.cap_bytes())
        ),
    }
}

/// Compare mode's right column: the parameters, and a table of PMB vs rate.
pub fn render_compare_side(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    _tier: Tier,
    hits: &mut Hitboxes,
) {
    let params_height = params_height(app, area.width).min(area.height.saturating_sub(8));
    let table_height = 13.min(area.height.saturating_sub(params_height));
    let [params, table, chart] = Layout::vertical([
        Constraint::Length(params_height),
        Constraint::Length(table_height),
        Constraint::Fill(1),
    ])
    .areas(area);
    if chart.height >= 8 {
        render_compare_chart(frame, chart, app);
    }
    render_params(frame, params, app, hits);
    let theme = &app.theme;
    let Some(compare) = &app.compare else {
        return;
    };
    let panel = block(theme, " PMB vs rate ");
    let inner = panel.inner(table);
    frame.render_widget(panel, table);
    let get = |run: &RunView, f: &dyn Fn(&Snapshot) -> f64| run.snapshot.as_deref().map(f);
    type Row<'a> = (&'a str, &'a dyn Fn(&Snapshot) -> f64, usize);
    let w = (usize::from(inner.width.saturating_sub(9)) / 3).clamp(6, 9);
    // Narrow columns lose a decimal so that signed values keep a space between them.
    let fine = if w >= 7 { 3 } else { 2 };
    let rows: [Row; 8] = [
        ("t µs", &|s| s.time_s * 1e6, 1),
        ("top mm²", &|s| s.current.damage.top_area_mm2, 1),
        ("bot mm²", &|s| s.current.damage.bottom_area_mm2, 1),
        ("edge mm²", &|s| s.current.damage.edge_area_mm2, 1),
        ("v m/s", &|s| s.current.projectile.velocity_down_m_s(), 1),
        (
            "F kN",
            &|s| s.current.projectile.contact_force_n * 1e-3,
            fine - 1,
        ),
        ("broken J", &|s| s.current.energy.broken_bonds, fine),
        ("damp. J", &|s| s.current.energy.damping, fine),
    ];
    let mut lines = vec![Line::from(vec![
        Span::styled(format!("{:<9}", ""), theme.dim),
        Span::styled(format!("{:>w$}", "PMB"), theme.title),
        Span::styled(format!("{:>w$}", "rate"), theme.title),
        Span::styled(format!("{:>w$}", "Δ"), theme.title),
    ])];
    for (label, f, decimals) in rows {
        let a = get(&compare.pmb, f);
        let b = get(&compare.rate, f);
        let cell = |v: Option<f64>| v.map_or("–".to_string(), |v| fixed(v, decimals));
        let delta = match (a, b) {
            (Some(a), Some(b)) if fixed(b - a, decimals).starts_with('-') => fixed(b - a, decimals),
            (Some(a), Some(b)) => format!("+{}", fixed(b - a, decimals)),
            _ => "–".to_string(),
        };
        lines.push(Line::from(vec![
            Span::styled(format!("{label:<9}"), theme.dim),
            Span::raw(format!("{:>w$}", cell(a))),
            Span::raw(format!("{:>w$}", cell(b))),
            Span::styled(format!("{delta:>w$}"), theme.accent),
        ]));
    }
    if let (Some(a), Some(b)) = (
        compare.pmb.snapshot.as_deref(),
        compare.rate.snapshot.as_deref(),
    ) {
        let dt = (a.time_s - b.time_s).abs();
        if dt > 0.5 * a.dt_s.max(b.dt_s) {
            lines.push(Line::styled(
                format!("times differ by {:.1} µs", dt * 1e6),
                theme.dim,
            ));
        }
    }
    for (name, run) in [("PMB", &compare.pmb), ("rate", &compare.rate)] {
        if run.failure().is_some() {
            lines.push(Line::styled(
                format!("✗ {name} failed: ! shows why"),
                theme.warn,
            ));
        }
    }
    frame.render_widget(Paragraph::new(lines), inner);
}

/// Compare mode's chart: damaged areas of the top and bottom faces over time, PMB and rate, in mm².
fn render_compare_chart(frame: &mut Frame, area: Rect, app: &App) {
    let theme = &app.theme;
    let Some(compare) = &app.compare else {
        return;
    };
    let points = |run: &RunView, f: fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        run.snapshot.as_deref().map_or(Vec::new(), |s| {
            s.history.iter().map(|x| (x.t_s * 1e6, f(x))).collect()
        })
    };
    let top = |x: &Sample| x.damage.top_area_mm2;
    let bottom = |x: &Sample| x.damage.bottom_area_mm2;
    let series = [
        ("PMB top", points(&compare.pmb, top), palette::BROKEN),
        ("bot", points(&compare.pmb, bottom), palette::BOTTOM),
        ("rate top", points(&compare.rate, top), palette::PROJECTILE),
        ("bot", points(&compare.rate, bottom), palette::EDGE),
    ];
    let y_max = series
        .iter()
        .flat_map(|(_, p, _)| p.iter().map(|q| q.1))
        .fold(1.0, f64::max);
    let end_us = compare
        .rate
        .snapshot
        .as_deref()
        .or(compare.pmb.snapshot.as_deref())
        .map_or(1.0, |s| s.end_time_s * 1e6);
    let mut title = vec![Span::styled(" Area ", theme.title)];
    let datasets = line_series(
        theme,
        &mut title,
        series.iter().map(|(n, d, c)| (*n, &d[..], *c)),
    );
    let chart = Chart::new(datasets)
        .block(block(theme, Line::from(title)))
        .x_axis(
            Axis::default()
                .bounds([0.0, end_us])
                .style(theme.dim)
                .labels(vec![Span::raw("0"), Span::raw(format!("{end_us:.0} µs"))]),
        )
        .y_axis(
            Axis::default()
                .bounds([0.0, y_max * 1.05])
                .style(theme.dim)
                .labels(vec![Span::raw("0"), Span::raw(format!("{y_max:.0} mm²"))]),
        )
        .legend_position(None);
    frame.render_widget(chart, area);
}
