//! What the region render functions ([`super::ui`], [`super::maps`], [`super::panels`],
//! [`super::overlay`]) share: the size [`Tier`] they lay themselves out for, the [`palette`] of plotted
//! quantities, and the styled building blocks ([`fg`], [`edited_style`], [`block`]). It sits below all of
//! them, so none of the render modules needs another.

use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, BorderType};

use super::theme::{quantize, ColorDepth, Rgb, Theme};

/// How much room there is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Tier {
    /// Up to 119×35: everything essential, tightly.
    Compact,
    /// Roomier maps.
    Medium,
    /// 160×45 and up: cross-section strip and a tall chart as well.
    Large,
}

impl Tier {
    /// The tier of a terminal area.
    pub fn of(area: Rect) -> Tier {
        if area.width >= 160 && area.height >= 45 {
            Tier::Large
        } else if area.width >= 120 && area.height >= 36 {
            Tier::Medium
        } else {
            Tier::Compact
        }
    }
}

/// Colours of the plotted quantities, shared by the chart, the energy bars and the legends.
pub mod palette {
    use super::Rgb;
    /// Projectile velocity / kinetic energy.
    pub const PROJECTILE: Rgb = (110, 190, 255);
    /// Contact force.
    pub const FORCE: Rgb = (250, 200, 90);
    /// Plate kinetic energy.
    pub const PLATE: Rgb = (120, 220, 160);
    /// Strain energy.
    pub const STRAIN: Rgb = (240, 160, 70);
    /// Damping dissipation.
    pub const DAMPING: Rgb = (190, 140, 255);
    /// Energy of broken bonds, and damaged area of the top face.
    pub const BROKEN: Rgb = (255, 105, 105);
    /// Contact energy.
    pub const CONTACT: Rgb = (170, 170, 185);
    /// Damaged area of the bottom face.
    pub const BOTTOM: Rgb = (255, 170, 210);
    /// Damaged area of the edge slice.
    pub const EDGE: Rgb = (140, 230, 230);
    /// Edited-but-unapplied values.
    pub const EDITED: Rgb = (255, 215, 90);
}

/// A foreground style for a palette colour at the theme's depth; without colour, `fallback` modifiers.
pub fn fg(theme: &Theme, rgb: Rgb, fallback: Modifier) -> Style {
    match theme.depth {
        ColorDepth::NoColor => Style::new().add_modifier(fallback),
        depth => Style::new().fg(quantize(depth, rgb)),
    }
}

/// The style of edited-but-unapplied values.
pub fn edited_style(theme: &Theme) -> Style {
    fg(theme, palette::EDITED, Modifier::UNDERLINED).add_modifier(Modifier::BOLD)
}

/// A bordered block with the theme's border and title styles.
pub fn block<'a>(theme: &Theme, title: impl Into<Line<'a>>) -> Block<'a> {
    Block::bordered()
        .border_type(BorderType::Rounded)
        .border_style(theme.border)
        .title(title.into().style(theme.title))
}

/// `v` with `decimals` decimals, never `-0.00`: a value that rounds to zero is written without a
/// sign (a contact force of −0.4 N in kN is `0.00`, not `-0.00`).
pub fn fixed(v: f64, decimals: usize) -> String {
    let text = format!("{v:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::fixed;

    #[test]
    fn values_that_round_to_zero_have_no_sign() {
        assert_eq!(fixed(-0.0004, 2), "0.00");
        assert_eq!(fixed(-0.0, 1), "0.0");
        assert_eq!(fixed(-0.006, 2), "-0.01");
        assert_eq!(fixed(12.345, 1), "12.3");
        assert_eq!(fixed(-3.0, 0), "-3");
    }
}
