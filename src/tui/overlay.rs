//! Windows over the main screen: the help (generated from [`super::keymap::KEYMAP`]), the preset
//! list, and a failed run's window ([`super::failure`]).

use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Wrap};
use ratatui::Frame;

use super::app::{App, Hitboxes, Target};
use super::failure::{self, Explanation, Fix};
use super::keymap;
use super::style::block;
use super::theme::Theme;
use crate::config::presets;

/// Lines about the mouse, after the key tables.
const MOUSE_HELP: [(&str, &str); 3] = [
    ("hover", "node position and damage"),
    ("wheel", "change the focused value"),
    ("click", "focus a parameter"),
];

/// Columns of the key label in the help.
const KEY_WIDTH: usize = 10;

/// A centred rectangle of at most `width`×`height` inside `area`.
fn centred(area: Rect, width: u16, height: u16) -> Rect {
    let w = width.min(area.width);
    let h = height.min(area.height);
    Rect::new(
        area.x + (area.width - w) / 2,
        area.y + (area.height - h) / 2,
        w,
        h,
    )
}

/// One help section as lines: a heading and `key  description` rows.
fn section_lines<'a>(
    theme: &Theme,
    heading: &'a str,
    rows: &[(&'a str, &'a str)],
) -> Vec<Line<'a>> {
    let mut lines = vec![Line::styled(heading, theme.title)];
    for (key, help) in rows {
        lines.push(Line::from(vec![
            Span::styled(
                format!(" {key:<KEY_WIDTH$}"),
                theme.accent.add_modifier(Modifier::BOLD),
            ),
            Span::raw(*help),
        ]));
    }
    lines
}

/// The help overlay: the key map in one or two columns, and the mouse.
pub fn render_help(frame: &mut Frame, area: Rect, theme: &Theme) {
    let sections = keymap::help_sections();
    let mut first: Vec<Line> = Vec::new();
    let mut second: Vec<Line> = Vec::new();
    for (i, (heading, rows)) in sections.iter().enumerate() {
        let target = if i == 0 { &mut first } else { &mut second };
        if !target.is_empty() {
            target.push(Line::raw(""));
        }
        target.extend(section_lines(theme, heading, rows));
    }
    second.push(Line::raw(""));
    second.extend(section_lines(theme, "Mouse", &MOUSE_HELP));
    let widest = |lines: &[Line]| lines.iter().map(Line::width).max().unwrap_or(0) as u16;
    let (w1, w2) = (widest(&first), widest(&second));
    let two_columns = w1 + w2 + 5 <= area.width;
    let (width, height) = if two_columns {
        (w1 + w2 + 5, first.len().max(second.len()) as u16 + 2)
    } else {
        (w1.max(w2) + 2, (first.len() + second.len() + 1) as u16 + 2)
    };
    let window = centred(area, width, height);
    // A help that fills most of the screen hides the rest too, so no fragments show at its sides.
    if u32::from(width) * u32::from(height) * 2 > u32::from(area.width) * u32::from(area.height) {
        frame.render_widget(Clear, area);
    } else {
        frame.render_widget(Clear, window);
    }
    let close = keymap::KEYMAP
        .iter()
        .find(|b| b.context == keymap::Context::Help)
        .map_or("Esc", |b| b.label);
    let panel = block(theme, " Keys ")
        .title(Line::styled(format!(" {close} close "), theme.dim).right_aligned());
    let inner = panel.inner(window);
    frame.render_widget(panel, window);
    if two_columns {
        let [a, _, b] = Layout::horizontal([
            Constraint::Length(w1),
            Constraint::Length(3),
            Constraint::Fill(1),
        ])
        .areas(inner);
        frame.render_widget(Paragraph::new(first), a);
        frame.render_widget(Paragraph::new(second), b);
    } else {
        first.push(Line::raw(""));
        first.extend(second);
        frame.render_widget(Paragraph::new(first), inner);
    }
}

/// The preset list: name and description, the selected row highlighted, the current preset marked.
pub fn render_presets(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    selected: usize,
    hits: &mut Hitboxes,
) {
    let theme = &app.theme;
    let name_w = presets::PRESETS
        .iter()
        .map(|(n, _)| n.chars().count())
        .max()
        .unwrap_or(8);
    let rows: Vec<(String, String)> = presets::PRESETS
        .iter()
        .map(|(n, text)| (n.to_string(), presets::description(text)))
        .collect();
    let desc_w = rows
        .iter()
        .map(|(_, d)| d.chars().count())
        .max()
        .unwrap_or(0);
    let width = (name_w + desc_w + 6) as u16;
    let height = rows.len() as u16 + 4;
    let window = centred(area, width.max(30), height);
    frame.render_widget(Clear, window);
    let panel = block(theme, " Presets ")
        .title(Line::styled(" Enter loads · Esc closes ", theme.dim).right_aligned());
    let inner = panel.inner(window);
    frame.render_widget(panel, window);
    let current = app.form.preset();
    let mut lines = Vec::new();
    for (i, (name, description)) in rows.iter().enumerate() {
        let mark = if name == current { "•" } else { " " };
        let mut style = ratatui::style::Style::new();
        if i == selected {
            style = theme.accent.add_modifier(Modifier::REVERSED);
        }
        lines.push(Line::from(vec![
            Span::styled(
                format!("{mark} {name:<name_w$}  "),
                style.add_modifier(Modifier::BOLD),
            ),
            Span::styled(
                description.clone(),
                if i == selected { style } else { theme.dim },
            ),
        ]));
        let y = inner.y + i as u16;
        if y < inner.bottom() {
            hits.presets
                .push((i, Rect::new(inner.x, y, inner.width, 1)));
        }
    }
    lines.push(Line::raw(""));
    lines.push(Line::styled(
        "The values load into the form; r runs them.",
        theme.dim,
    ));
    frame.render_widget(Paragraph::new(lines), inner);
}

/// The text of a failure: the message whole, the values that differ from the preset, what to do, and
/// the fix key. Shared by the failure window and the panel of a run that could not start.
pub fn failure_lines(theme: &Theme, e: &Explanation) -> Vec<Line<'static>> {
    let mut lines: Vec<Line> = e
        .message
        .lines()
        .map(|l| Line::styled(l.to_string(), theme.warn))
        .collect();
    lines.push(Line::raw(""));
    if !e.edits.is_empty() {
        lines.push(Line::styled(
            "Values that differ from the preset:",
            theme.title,
        ));
        for edit in &e.edits {
            lines.push(Line::raw(format!("  {edit}")));
        }
        lines.push(Line::raw(""));
    }
    lines.push(Line::styled(e.advice.clone(), theme.dim));
    let key = |k: &str, what: &str| {
        Line::from(vec![
            Span::styled(
                format!(" {k:<6}"),
                theme.accent.add_modifier(Modifier::BOLD),
            ),
            Span::raw(what.to_string()),
        ])
    };
    lines.push(Line::raw(""));
    if e.fix == Some(Fix::AutoTimeStep) {
        lines.push(key(
            "a",
            "set run.dt_s = \"auto\" (0.8 × Δt_crit) and run again",
        ));
    }
    lines.push(key("r", "run again with the edited parameters"));
    lines
}

/// A failed run's window: [`failure_lines`] wrapped to the window, which closes with Esc (and `!`
/// opens again).
pub fn render_failure(frame: &mut Frame, area: Rect, app: &App, target: Target) {
    let theme = &app.theme;
    let Some(e) = failure::explain(app, target) else {
        return;
    };
    let mut lines = failure_lines(theme, &e);
    lines.push(Line::from(vec![
        Span::styled(
            format!(" {:<6}", "Esc q"),
            theme.accent.add_modifier(Modifier::BOLD),
        ),
        Span::raw("close (! opens this again)"),
    ]));
    let width = area.width.saturating_sub(4).min(100);
    // Rows the wrapped text takes (the paragraph wraps at word boundaries as `wrap` does).
    let inner_width = usize::from(width.saturating_sub(2));
    let rows: usize = lines
        .iter()
        .map(|l| {
            let text: String = l.spans.iter().map(|s| s.content.as_ref()).collect();
            super::panels::wrap(&text, inner_width).len()
        })
        .sum();
    let window = centred(area, width, rows as u16 + 3);
    frame.render_widget(Clear, window);
    let panel = block(theme, format!(" ✗ {} ", e.title))
        .title(Line::styled(" Esc closes ", theme.dim).right_aligned());
    let inner = panel.inner(window);
    frame.render_widget(panel, window);
    frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), inner);
}
