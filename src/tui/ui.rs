//! The screen: layout per terminal size and one render function per region.
//!
//! Three layouts: *compact* (80×24 up to 119 columns or 35 rows) keeps the two face maps, the edge
//! slice, a small chart, the parameters and the energy budget; *medium* gives the maps room; *large*
//! (160×45 and up) adds the cross-section under the edge slice and moves the chart to the right column.
//! Below [`MIN_WIDTH`]×[`MIN_HEIGHT`] a message says how much room is needed. [`draw`] returns where it
//! put the things the mouse can point at.

use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};
use ratatui::Frame;

use super::app::{App, Compare, Hitboxes, Overlay, RunView, View};
use super::form::{format_number, FieldId};
use super::keymap::{self, Context};
use super::style::{block, edited_style, fg, fixed, palette, Tier};
use super::theme::Theme;
use super::{maps, overlay, panels};
use crate::config::TimeStep;
use crate::runner::RunState;
use crate::snapshot::Snapshot;

/// Narrowest terminal the explorer draws in.
pub const MIN_WIDTH: u16 = 64;
/// Shortest terminal the explorer draws in.
pub const MIN_HEIGHT: u16 = 20;

/// Draw the whole screen; returns the hit boxes for the mouse.
pub fn draw(frame: &mut Frame, app: &App) -> Hitboxes {
    let area = frame.area();
    let mut hits = Hitboxes::default();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        render_too_small(frame, area, &app.theme);
        return hits;
    }
    let tier = Tier::of(area);
    // A notice longer than the width (an export's path, a refusal) wraps onto up to three rows.
    let notice_rows = app.notice.as_ref().map_or(1, |n| {
        panels::wrap(&n.text, usize::from(area.width))
            .len()
            .clamp(1, 3) as u16
    });
    let [status, body, hints] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Fill(1),
        Constraint::Length(notice_rows),
    ])
    .areas(area);
    render_status(frame, status, app);
    render_hints(frame, hints, app);
    let right_width = match tier {
        Tier::Compact => 30,
        Tier::Medium => 36,
        Tier::Large => (area.width / 4).clamp(44, 60),
    };
    let [left, right] =
        Layout::horizontal([Constraint::Fill(1), Constraint::Length(right_width)]).areas(body);
    if app.compare.is_some() {
        maps::render_compare(frame, left, app, tier, &mut hits);
        panels::render_compare_side(frame, right, app, tier, &mut hits);
    } else {
        render_main_left(frame, left, app, tier, &mut hits);
        render_main_right(frame, right, app, tier, &mut hits);
    }
    match app.overlay {
        Overlay::Help => overlay::render_help(frame, area, &app.theme),
        Overlay::Presets { selected } => {
            overlay::render_presets(frame, area, app, selected, &mut hits)
        }
        Overlay::Failure(target) => overlay::render_failure(frame, area, app, target),
        Overlay::None => {}
    }
    hits
}

/// Left column of the main screen: the maps of the current view, and the chart when it fits there.
fn render_main_left(frame: &mut Frame, area: Rect, app: &App, tier: Tier, hits: &mut Hitboxes) {
    let chart_height = match tier {
        Tier::Large => 0,
        Tier::Medium => 11,
        Tier::Compact => (area.height / 4).clamp(5, 7),
    };
    let [maps_area, chart] =
        Layout::vertical([Constraint::Fill(1), Constraint::Length(chart_height)]).areas(area);
    if let (None, Some(_)) = (&app.main.snapshot, app.main.failure()) {
        render_failure(frame, area, app);
        return;
    }
    match app.view {
        View::Faces => maps::render_faces(frame, maps_area, app, tier, hits),
        View::CrossSection => maps::render_cross_section_view(frame, maps_area, app, hits),
        View::Delamination => maps::render_delamination(frame, maps_area, app, hits),
    }
    if chart_height > 0 {
        panels::render_chart(frame, chart, app, tier);
    }
}

/// Right column of the main screen: parameters, energy budget, (chart,) run facts.
fn render_main_right(frame: &mut Frame, area: Rect, app: &App, tier: Tier, hits: &mut Hitboxes) {
    let params_height = panels::params_height(app, area.width).min(area.height.saturating_sub(6));
    let energy_height = 10.min(area.height.saturating_sub(params_height));
    let chart_height = if tier == Tier::Large {
        area.height
            .saturating_sub(params_height + energy_height + 6)
    } else {
        0
    };
    let [params, energy, chart, info] = Layout::vertical([
        Constraint::Length(params_height),
        Constraint::Length(energy_height),
        Constraint::Length(chart_height),
        Constraint::Fill(1),
    ])
    .areas(area);
    panels::render_params(frame, params, app, hits);
    panels::render_energy(frame, energy, app);
    if chart_height > 0 {
        panels::render_chart(frame, chart, app, tier);
    }
    panels::render_info(frame, info, app);
}

/// Why the run could not start, in full, where the maps would be: the failure window's text
/// ([`overlay::failure_lines`]).
fn render_failure(frame: &mut Frame, area: Rect, app: &App) {
    let Some(explained) = super::failure::explain(app, super::app::Target::Main) else {
        return;
    };
    let panel = block(&app.theme, format!(" {} ", explained.title));
    let inner = panel.inner(area);
    frame.render_widget(panel, area);
    let lines = overlay::failure_lines(&app.theme, &explained);
    frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), inner);
}

/// Steps per second to show: measured, or the state's reason for not having a rate.
fn speed_text(run: &RunView) -> String {
    match (&run.state, run.speed.steps_per_s()) {
        (RunState::Running, Some(rate)) if rate >= 100.0 => format!("{rate:.0} st/s"),
        (RunState::Running, Some(rate)) => format!("{rate:.1} st/s"),
        (RunState::Running, None) => "… st/s".to_string(),
        _ => "– st/s".to_string(),
    }
}

/// The names of a run state, in one table: the status line's badge and the log's word.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLabel {
    /// The badge on the status line, e.g. ` ▶ RUN `.
    pub badge: &'static str,
    /// The word in the log, e.g. `running`.
    pub word: &'static str,
    /// Whether the state is alarming (its badge is drawn in the warning style).
    pub alarming: bool,
}

/// The names of `state`.
pub fn state_label(state: &RunState) -> StateLabel {
    let (badge, word, alarming) = match state {
        RunState::Idle => (" IDLE ", "idle", false),
        RunState::Building => (" BUILD ", "building", false),
        RunState::Running => (" ▶ RUN ", "running", false),
        RunState::Paused => (" ‖ PAUSED ", "paused", false),
        RunState::Finished => (" ■ DONE ", "finished", false),
        RunState::Failed(_) => (" ✗ FAILED ", "failed", true),
    };
    StateLabel {
        badge,
        word,
        alarming,
    }
}

/// The status line: run state, time, step, speed, projectile velocity and contact force; in compare
/// mode the state, time, velocity and speed of both runs.
fn render_status(frame: &mut Frame, area: Rect, app: &App) {
    let wide = area.width >= 110;
    let line = match &app.compare {
        Some(compare) => Line::from(compare_status(&app.theme, compare, wide, area.width >= 140)),
        None => fit(main_status(app, wide), area.width),
    };
    frame.render_widget(Paragraph::new(line), area);
}

/// The badge of a run state, reversed; alarming states in the warning style.
fn badge_span(theme: &Theme, state: &RunState) -> Span<'static> {
    let StateLabel {
        badge, alarming, ..
    } = state_label(state);
    let style = if alarming {
        theme.warn.add_modifier(Modifier::REVERSED)
    } else {
        theme
            .accent
            .add_modifier(Modifier::REVERSED | Modifier::BOLD)
    };
    Span::styled(badge, style)
}

/// The status of the two compare runs, PMB first; with `dt`, the Δt of each when it is "auto".
fn compare_status(theme: &Theme, compare: &Compare, wide: bool, dt: bool) -> Vec<Span<'static>> {
    let mut spans: Vec<Span> = Vec::new();
    for (label, run) in [("PMB", &compare.pmb), ("rate", &compare.rate)] {
        if !spans.is_empty() {
            spans.push(Span::styled(" │ ", theme.border));
        }
        spans.push(compare_badge(theme, run, wide));
        spans.push(Span::styled(format!(" {label} "), theme.title));
        if let Some(s) = &run.snapshot {
            let auto = dt && run.scenario.spec.run.dt_s == TimeStep::Auto;
            spans.push(Span::raw(if wide {
                format!(
                    "t {:.1}/{:.0} µs  v {:.1} m/s  {}",
                    s.time_s * 1e6,
                    s.end_time_s * 1e6,
                    s.current.projectile.velocity_down_m_s(),
                    if auto {
                        format!("Δt {:.3} µs auto  ", s.dt_s * 1e6)
                    } else {
                        String::new()
                    }
                )
            } else {
                format!(
                    "{:.1} µs {:.1} m/s ",
                    s.time_s * 1e6,
                    s.current.projectile.velocity_down_m_s()
                )
            }));
        }
        spans.push(Span::styled(speed_text(run), theme.dim));
    }
    spans
}

/// The badge of one compare run: the full badge when wide, else only its glyph; a run held for the
/// other to catch up shows `⇄`.
fn compare_badge(theme: &Theme, run: &RunView, wide: bool) -> Span<'static> {
    if run.held && run.state == RunState::Paused {
        // Paused only to let the other run catch up.
        Span::styled(
            if wide { " ⇄ SYNC " } else { " ⇄ " },
            theme.dim.add_modifier(Modifier::REVERSED),
        )
    } else if wide {
        badge_span(theme, &run.state)
    } else {
        // Only the glyph of the badge: the state word does not fit twice in 80 columns.
        let text = state_label(&run.state).badge;
        let glyph = text.trim().split(' ').next().unwrap_or("").to_string();
        Span::styled(
            format!(" {glyph} "),
            theme.accent.add_modifier(Modifier::REVERSED),
        )
    }
}

/// The main run's status items as (priority, spans): badge, preset, then what the run is doing.
fn main_status(app: &App, wide: bool) -> Vec<(u8, Vec<Span<'static>>)> {
    let theme = &app.theme;
    let run = &app.main;
    let mut items: Vec<(u8, Vec<Span>)> = vec![
        (10, vec![badge_span(theme, &run.state)]),
        (
            3,
            vec![Span::styled(
                format!(" {} ", app.form.applied_value(FieldId::Preset)),
                theme.title,
            )],
        ),
    ];
    if app.recorded.is_some() {
        items.push((3, vec![Span::styled(" recorded ", theme.dim)]));
    }
    if let Some(s) = app.shown() {
        let total = run.info.as_ref().map_or(0, |i| i.total_steps);
        let sep = Span::styled(if wide { " │ " } else { " " }, theme.border);
        // Scrubbed (or a recorded run): the time shown and the time computed.
        let computed = app
            .computed_time_s()
            .filter(|_| app.scrub.is_some() || app.recorded.is_some());
        items.extend(
            progress_items(theme, run, s, total, wide, computed)
                .into_iter()
                .map(|(priority, span)| (priority, vec![sep.clone(), span])),
        );
    } else if let RunState::Failed(_) = &run.state {
        items.push((
            10,
            vec![Span::styled(
                " the run could not start: its message is below (! shows it in a window)",
                theme.warn,
            )],
        ));
    } else {
        items.push((
            9,
            vec![Span::styled(" building the lattice and bonds…", theme.dim)],
        ));
    }
    items
}

/// Time, step, speed, velocity, force and the projectile's fate of a running main run, each with its
/// priority on the status line.
fn progress_items(
    theme: &Theme,
    run: &RunView,
    s: &Snapshot,
    total: u64,
    wide: bool,
    computed_s: Option<f64>,
) -> Vec<(u8, Span<'static>)> {
    let p = &s.current.projectile;
    let force_kn = fixed(p.contact_force_n * 1e-3, 2);
    let time = match computed_s {
        Some(c) if wide => Span::styled(
            format!(
                "shown t {:.2} µs · computed {:.2} µs",
                s.time_s * 1e6,
                c * 1e6
            ),
            theme.accent,
        ),
        Some(c) => Span::styled(
            format!("t {:.1} µs (computed {:.1})", s.time_s * 1e6, c * 1e6),
            theme.accent,
        ),
        None => Span::raw(format!(
            "t {:.1}/{:.0} µs",
            s.time_s * 1e6,
            s.end_time_s * 1e6
        )),
    };
    let mut items = vec![
        (9, time),
        (
            8,
            Span::raw(if wide {
                format!("step {}/{total}", s.step)
            } else {
                format!("{}/{total}", s.step)
            }),
        ),
        (7, Span::styled(speed_text(run), theme.dim)),
        (
            6,
            Span::styled(
                format!("v {:.1} m/s", p.velocity_down_m_s()),
                fg(theme, palette::PROJECTILE, Modifier::empty()),
            ),
        ),
        (
            5,
            Span::styled(
                format!("F {force_kn} kN"),
                fg(theme, palette::FORCE, Modifier::empty()),
            ),
        ),
    ];
    // Δt as run: "auto" is 0.8 × Δt_crit of the case, found when the run started.
    if run.scenario.spec.run.dt_s == TimeStep::Auto {
        let dt = format!("{:.3}", s.dt_s * 1e6);
        let text = if wide {
            format!("Δt {dt} µs = 0.8 Δt_crit (auto)")
        } else {
            format!("Δt {dt} µs auto")
        };
        items.push((4, Span::styled(text, theme.accent)));
    } else if wide {
        let dt = format_number(s.dt_s * 1e6);
        items.push((1, Span::styled(format!("Δt {dt} µs"), theme.dim)));
    }
    // What is true of the ball: its centre below the bottom face (perforated), moving up out of
    // contact (rebounded), or touched by nodes; touched with no force to speak of (nodes of a plug
    // or debris moving with it) is said as such.
    if p.perforated {
        items.push((4, Span::styled("PERFORATED", theme.warn)));
    } else if p.rebounded {
        items.push((2, Span::styled("rebounded", theme.dim)));
    } else if p.in_contact && force_kn == "0.00" {
        items.push((1, Span::styled("touched, F ≈ 0", theme.dim)));
    } else if p.in_contact {
        items.push((1, Span::styled("in contact", theme.dim)));
    }
    items
}

/// The items that fit `width` columns, dropping the lowest priorities first, in their order.
fn fit(items: Vec<(u8, Vec<Span<'_>>)>, width: u16) -> Line<'_> {
    let widths: Vec<usize> = items
        .iter()
        .map(|(_, spans)| spans.iter().map(Span::width).sum())
        .collect();
    let mut keep = vec![true; items.len()];
    let mut total: usize = widths.iter().sum();
    let mut order: Vec<usize> = (0..items.len()).collect();
    order.sort_by_key(|&i| items[i].0);
    for i in order {
        // Priority 10 is never dropped (the paragraph cuts what does not fit).
        if total <= usize::from(width) || items[i].0 >= 10 {
            break;
        }
        keep[i] = false;
        total -= widths[i];
    }
    Line::from(
        items
            .into_iter()
            .zip(keep)
            .filter(|(_, k)| *k)
            .flat_map(|((_, spans), _)| spans)
            .collect::<Vec<_>>(),
    )
}

/// The bottom line: a notice, or the keys of the current context.
fn render_hints(frame: &mut Frame, area: Rect, app: &App) {
    let theme = &app.theme;
    if let Some(notice) = &app.notice {
        let style = if notice.error {
            theme.warn
        } else {
            theme.accent
        };
        let lines: Vec<Line> = panels::wrap(&notice.text, usize::from(area.width))
            .into_iter()
            .map(|l| Line::styled(l, style))
            .collect();
        frame.render_widget(Paragraph::new(lines), area);
        return;
    }
    if let (Some(target), Context::Main) = (super::failure::failed_target(app), app.context()) {
        let which = match target {
            super::app::Target::Main => "the run",
            super::app::Target::Pmb => "the PMB run",
            super::app::Target::Rate => "the rate run",
        };
        let items = vec![
            (
                10,
                vec![Span::styled(format!("✗ {which} failed  "), theme.warn)],
            ),
            (
                9,
                vec![
                    Span::styled("!", theme.accent.add_modifier(Modifier::BOLD)),
                    Span::styled(" why and the fix  ", theme.dim),
                ],
            ),
            (
                8,
                vec![
                    Span::styled("r", theme.accent.add_modifier(Modifier::BOLD)),
                    Span::styled(" restart  ", theme.dim),
                ],
            ),
            (
                7,
                vec![
                    Span::styled("?", theme.accent.add_modifier(Modifier::BOLD)),
                    Span::styled(" help  ", theme.dim),
                ],
            ),
        ];
        frame.render_widget(Paragraph::new(fit(items, area.width)), area);
        return;
    }
    let context = app.context();
    let mut items: Vec<(u8, Vec<Span>)> = Vec::new();
    if context == Context::Main && app.form.is_dirty() {
        items.push((
            9,
            vec![Span::styled("* edited: r applies  ", edited_style(theme))],
        ));
    }
    for (key, word) in keymap::hints(context) {
        // A recorded run has no run to pause, step or compare (r runs its case live).
        if app.recorded.is_some() && matches!(word, "pause" | "step" | "compare") {
            continue;
        }
        // Compare mode shows the present only.
        if app.compare.is_some() && word == "time" {
            continue;
        }
        // Help and quit are what a lost user looks for; the rest is in the help.
        let priority = match word {
            "help" => 10,
            "quit" => 9,
            "pause" | "restart" => 8,
            "compare" | "export" => 6,
            "step" => 5,
            "edit" => 4,
            "view" => 3,
            _ => 7,
        };
        items.push((
            priority,
            vec![
                Span::styled(key, theme.accent.add_modifier(Modifier::BOLD)),
                Span::styled(format!(" {word}  "), theme.dim),
            ],
        ));
    }
    if context == Context::Main {
        items.push((
            1,
            vec![Span::styled(format!("[{}]", app.view.name()), theme.dim)],
        ));
    }
    frame.render_widget(Paragraph::new(fit(items, area.width)), area);
}

/// What to show when the terminal is too small for any layout.
fn render_too_small(frame: &mut Frame, area: Rect, theme: &Theme) {
    let size = format!(
        "needs at least {MIN_WIDTH}×{MIN_HEIGHT}; this terminal is {}×{}.",
        area.width, area.height
    );
    let hint = "Enlarge the window or use a smaller font. q quits.";
    let width = usize::from(area.width.max(1));
    let rows = 1 + panels::wrap(&size, width).len() + panels::wrap(hint, width).len();
    let text = vec![
        Line::styled("pdimpact", theme.title),
        Line::raw(size),
        Line::styled(hint, theme.dim),
    ];
    // One spare row: the paragraph's wrapping may break a line differently.
    let height = (rows as u16 + 1).min(area.height);
    let top = area.y + area.height.saturating_sub(height) / 2;
    let message = Rect::new(area.x, top, area.width, height);
    frame.render_widget(
        Paragraph::new(text).centered().wrap(Wrap { trim: true }),
        message,
    );
}
