//! Colour depth detection, colour maps for damage fields and the few UI colours.
//!
//! Terminals differ in how many colours they can show, so every colour the explorer draws goes through
//! [`quantize`] (UI colours) or [`color_for`] (data colours) with the [`ColorDepth`] in use: true colour
//! passes RGB through, 256-colour terminals get the nearest xterm palette entry, 16-colour terminals the
//! nearest ANSI colour, and with no colour at all the heat map falls back to shade glyphs.

use ratatui::style::{Color, Modifier, Style};

/// An sRGB colour as `(red, green, blue)`.
pub type Rgb = (u8, u8, u8);

/// How many colours the terminal can show; decides how RGB colours are quantised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColorDepth {
    /// 24-bit colour: RGB values are sent as they are.
    TrueColor,
    /// The xterm 256-colour palette (16 ANSI colours, a 6×6×6 cube and 24 greys).
    Ansi256,
    /// The 16 ANSI colours only.
    Ansi16,
    /// No colour at all (`NO_COLOR`, dumb terminals): draw with glyphs and modifiers.
    NoColor,
}

/// Decides the colour depth from environment variables, looked up through `env`, and the terminfo
/// database (see [`terminfo_colors`]).
///
/// In order of precedence:
/// 1. `NO_COLOR` set to any non-empty value (<https://no-color.org>) → [`ColorDepth::NoColor`];
/// 2. `TERM=dumb` → [`ColorDepth::NoColor`] (it wins over an inherited `COLORTERM`);
/// 3. `COLORTERM` = `truecolor` or `24bit` → [`ColorDepth::TrueColor`];
/// 4. the terminfo entry of `TERM`, by its `colors` capability: ≥ 2²⁴ true colour, ≥ 256 the
///    256-colour palette, ≥ 8 the 16 ANSI colours, fewer or none (`vt100`) no colour;
/// 5. without a terminfo entry, the name: ending in `-direct` true colour, in `256color` 256 colours,
///    anything else 16 colours.
pub fn detect(env: &impl Fn(&str) -> Option<String>) -> ColorDepth {
    detect_with(env, &terminfo_colors)
}

/// [`detect`] with the terminfo lookup injected: `colors(TERM)` is `None` when there is no entry,
/// else the entry's `colors` capability (0 when it has none).
pub fn detect_with(
    env: &impl Fn(&str) -> Option<String>,
    colors: &impl Fn(&str) -> Option<i32>,
) -> ColorDepth {
    let non_empty = |key: &str| env(key).filter(|v| !v.is_empty());
    if non_empty("NO_COLOR").is_some() {
        return ColorDepth::NoColor;
    }
    let term = non_empty("TERM").unwrap_or_default();
    let lower = term.to_ascii_lowercase();
    let colorterm = non_empty("COLORTERM")
        .unwrap_or_default()
        .to_ascii_lowercase();
    if lower == "dumb" {
        return ColorDepth::NoColor;
    }
    if colorterm == "truecolor" || colorterm == "24bit" {
        return ColorDepth::TrueColor;
    }
    match (!term.is_empty()).then(|| colors(&term)).flatten() {
        Some(n) if n >= 1 << 24 => ColorDepth::TrueColor,
        Some(n) if n >= 256 => ColorDepth::Ansi256,
        Some(n) if n >= 8 => ColorDepth::Ansi16,
        Some(_) => ColorDepth::NoColor,
        None if lower.ends_with("-direct") => ColorDepth::TrueColor,
        None if lower.ends_with("256color") => ColorDepth::Ansi256,
        None => ColorDepth::Ansi16,
    }
}

/// The `colors` capability of terminal `term` in the terminfo database (`TERMINFO`, `~/.terminfo`,
/// `TERMINFO_DIRS`, `/etc/terminfo`, `/lib/terminfo`, `/usr/share/terminfo`): `None` without an entry,
/// 0 for an entry without colours.
pub fn terminfo_colors(term: &str) -> Option<i32> {
    let db = terminfo::Database::from_name(term).ok()?;
    Some(
        db.get::<terminfo::capability::MaxColors>()
            .map_or(0, |c| c.0),
    )
}

/// Which characters the explorer draws maps, bars and charts with.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum Glyphs {
    /// Half blocks, shades, eighth blocks and braille.
    #[default]
    Unicode,
    /// Characters every terminal has: coloured spaces for map pixels, `#` bars, one ASCII marker per
    /// chart series.
    Ascii,
}

/// The user's choice for `--glyphs`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum GlyphChoice {
    /// ASCII on the Linux console and VT terminals (`TERM=linux`, `vt100`, …), whose fonts lack
    /// half blocks, braille and eighth blocks; Unicode elsewhere.
    #[default]
    Auto,
    /// Half blocks, shades, eighth blocks and braille.
    Unicode,
    /// Only ASCII characters in maps, bars and charts.
    Ascii,
}

impl GlyphChoice {
    /// The glyphs to draw with: the forced ones, or from `TERM` for [`GlyphChoice::Auto`].
    pub fn resolve(self, env: &impl Fn(&str) -> Option<String>) -> Glyphs {
        match self {
            GlyphChoice::Unicode => Glyphs::Unicode,
            GlyphChoice::Ascii => Glyphs::Ascii,
            GlyphChoice::Auto => {
                let term = env("TERM").unwrap_or_default().to_ascii_lowercase();
                let console =
                    term == "linux" || term.starts_with("linux-") || term.starts_with("vt");
                if console {
                    Glyphs::Ascii
                } else {
                    Glyphs::Unicode
                }
            }
        }
    }
}

/// Why the explorer cannot draw on this terminal, if it cannot: `TERM=dumb` has no cursor movement.
pub fn unusable_terminal(env: &impl Fn(&str) -> Option<String>) -> Option<String> {
    (env("TERM").as_deref() == Some("dumb")).then(|| {
        "TERM=dumb: this terminal cannot move the cursor, so the explorer cannot draw on it; run it \
         in a terminal emulator (TERM=xterm-256color, linux, …), or use `pdimpact run --preset NAME` \
         for a headless run"
            .to_string()
    })
}

/// The user's choice for a `--color` flag: detect automatically, force a depth, or turn colour off.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum ColorChoice {
    /// Detect from NO_COLOR, COLORTERM and the terminfo entry of TERM.
    #[default]
    Auto,
    /// Force 24-bit colour.
    #[value(name = "truecolor", alias = "24bit")]
    TrueColor,
    /// Force the xterm 256-colour palette.
    #[value(name = "256", alias = "ansi256")]
    Ansi256,
    /// Force the 16 ANSI colours.
    #[value(name = "16", alias = "ansi16")]
    Ansi16,
    /// No colour.
    #[value(alias = "none")]
    Never,
}

impl ColorChoice {
    /// The depth to draw with: the forced one, or [`detect`] on `env` for [`ColorChoice::Auto`].
    pub fn resolve(self, env: &impl Fn(&str) -> Option<String>) -> ColorDepth {
        match self {
            ColorChoice::Auto => detect(env),
            ColorChoice::TrueColor => ColorDepth::TrueColor,
            ColorChoice::Ansi256 => ColorDepth::Ansi256,
            ColorChoice::Ansi16 => ColorDepth::Ansi16,
            ColorChoice::Never => ColorDepth::NoColor,
        }
    }
}

/// The colour maps are export's (one set for the figures and the screen).
pub use crate::export::ColorMap;

/// Where [`ColorMap::Damage`] starts on a terminal: its first colours are indistinguishable from black.
const INFERNO_START: f64 = 0.12;

/// The colour of a normalised value `t` (clamped to 0..1; NaN is treated as 0) in `map` as the explorer
/// draws it: [`ColorMap::rgb`], except that the damage map skips its darkest 12 % so that undamaged
/// material stays distinguishable from a black terminal background.
pub fn screen_rgb(map: ColorMap, t: f32) -> Rgb {
    let t = if t.is_nan() {
        0.0
    } else {
        f64::from(t.clamp(0.0, 1.0))
    };
    let t = match map {
        ColorMap::Damage => INFERNO_START + (1.0 - INFERNO_START) * t,
        _ => t,
    };
    let [r, g, b] = map.rgb(t);
    (r, g, b)
}

/// A colour that stands out against every colour of `map`, for marking a hovered cell.
pub fn highlight_rgb(map: ColorMap) -> Rgb {
    match map {
        ColorMap::Damage => (0, 255, 255),
        ColorMap::Viridis => (255, 0, 255),
        ColorMap::Difference => (0, 200, 0),
        ColorMap::IceFire => (60, 255, 120),
    }
}

/// The colour of a normalised value in `map`, quantised to `depth`.
///
/// True colour gives [`Color::Rgb`], 256 colours the nearest xterm index ([`xterm256_index`]), 16 colours
/// the nearest ANSI colour other than black (black is the usual terminal background, against which cells
/// without a node are drawn, so data must not use it). With [`ColorDepth::NoColor`] the result is
/// [`Color::Reset`]: renderers draw shade glyphs instead.
pub fn color_for(depth: ColorDepth, value_0_1: f32, map: ColorMap) -> Color {
    let rgb = screen_rgb(map, value_0_1);
    match depth {
        ColorDepth::Ansi16 => nearest_ansi(&ANSI16[1..], rgb),
        _ => quantize(depth, rgb),
    }
}

/// An RGB colour as the nearest colour available at `depth` ([`Color::Reset`] for no colour).
pub fn quantize(depth: ColorDepth, rgb: Rgb) -> Color {
    match depth {
        ColorDepth::TrueColor => Color::Rgb(rgb.0, rgb.1, rgb.2),
        ColorDepth::Ansi256 => Color::Indexed(xterm256_index(rgb)),
        ColorDepth::Ansi16 => nearest_ansi16(rgb),
        ColorDepth::NoColor => Color::Reset,
    }
}

/// The six channel levels of the xterm 6×6×6 colour cube (indices 16..=231).
const CUBE_LEVELS: [u8; 6] = [0, 95, 135, 175, 215, 255];

/// Index of the nearest entry of the xterm 256-colour palette, choosing between the colour cube
/// (16..=231) and the grey ramp (232..=255) by RGB distance; the 16 ANSI colours are skipped because
/// terminals redefine them.
pub fn xterm256_index(rgb: Rgb) -> u8 {
    let level = |v: u8| nearest_index(&CUBE_LEVELS, v);
    let (r, g, b) = (level(rgb.0), level(rgb.1), level(rgb.2));
    let cube_index = 16 + 36 * r + 6 * g + b;
    let mean = ((u16::from(rgb.0) + u16::from(rgb.1) + u16::from(rgb.2)) / 3) as u8;
    let grey_levels: [u8; 24] = std::array::from_fn(|i| 8 + 10 * i as u8);
    let grey_index = 232 + nearest_index(&grey_levels, mean);
    let cube_rgb = xterm_rgb(cube_index);
    let grey_rgb = xterm_rgb(grey_index);
    if distance2(grey_rgb, rgb) < distance2(cube_rgb, rgb) {
        grey_index
    } else {
        cube_index
    }
}

/// Position of the entry of `levels` nearest to `v` (the first one on a tie).
fn nearest_index(levels: &[u8], v: u8) -> u8 {
    let (index, _) = levels
        .iter()
        .enumerate()
        .min_by_key(|(_, &level)| level.abs_diff(v))
        .expect("levels are not empty");
    index as u8
}

/// Squared RGB distance.
fn distance2(a: Rgb, b: Rgb) -> u32 {
    let d = |x: u8, y: u8| u32::from(x.abs_diff(y)).pow(2);
    d(a.0, b.0) + d(a.1, b.1) + d(a.2, b.2)
}

/// The 16 ANSI colours in palette order, with xterm's default RGB values.
const ANSI16: [(Color, Rgb); 16] = [
    (Color::Black, (0, 0, 0)),
    (Color::Red, (205, 0, 0)),
    (Color::Green, (0, 205, 0)),
    (Color::Yellow, (205, 205, 0)),
    (Color::Blue, (0, 0, 238)),
    (Color::Magenta, (205, 0, 205)),
    (Color::Cyan, (0, 205, 205)),
    (Color::Gray, (229, 229, 229)),
    (Color::DarkGray, (127, 127, 127)),
    (Color::LightRed, (255, 0, 0)),
    (Color::LightGreen, (0, 255, 0)),
    (Color::LightYellow, (255, 255, 0)),
    (Color::LightBlue, (92, 92, 255)),
    (Color::LightMagenta, (255, 0, 255)),
    (Color::LightCyan, (0, 255, 255)),
    (Color::White, (255, 255, 255)),
];

/// The nearest of the 16 ANSI colours (xterm's default RGB values), measured in the perceptual OKLab
/// space: with so few candidates, RGB distance would turn dark blues grey.
pub fn nearest_ansi16(rgb: Rgb) -> Color {
    nearest_ansi(&ANSI16, rgb)
}

/// The candidate nearest to `rgb` in OKLab.
fn nearest_ansi(candidates: &[(Color, Rgb)], rgb: Rgb) -> Color {
    let target = oklab(rgb);
    let distance = |c: &Rgb| {
        let [l, a, b] = oklab(*c);
        (l - target[0]).powi(2) + (a - target[1]).powi(2) + (b - target[2]).powi(2)
    };
    candidates
        .iter()
        .min_by(|x, y| distance(&x.1).total_cmp(&distance(&y.1)))
        .map(|(color, _)| *color)
        .expect("candidates are not empty")
}

/// sRGB → OKLab (Björn Ottosson, 2020).
fn oklab(rgb: Rgb) -> [f32; 3] {
    let linear = |c: u8| {
        let c = f32::from(c) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    let (r, g, b) = (linear(rgb.0), linear(rgb.1), linear(rgb.2));
    let l = (0.412_221_46 * r + 0.536_332_55 * g + 0.051_445_995 * b).cbrt();
    let m = (0.211_903_5 * r + 0.680_699_5 * g + 0.107_396_96 * b).cbrt();
    let s = (0.088_302_46 * r + 0.281_718_85 * g + 0.629_978_7 * b).cbrt();
    [
        0.210_454_26 * l + 0.793_617_8 * m - 0.004_072_047 * s,
        1.977_998_5 * l - 2.428_592_2 * m + 0.450_593_7 * s,
        0.025_904_037 * l + 0.782_771_77 * m - 0.808_675_77 * s,
    ]
}

/// The RGB value of an xterm palette index (xterm's defaults for the 16 ANSI colours).
pub fn xterm_rgb(index: u8) -> Rgb {
    match index {
        0..=15 => ANSI16[usize::from(index)].1,
        16..=231 => {
            let i = usize::from(index - 16);
            (
                CUBE_LEVELS[i / 36],
                CUBE_LEVELS[i / 6 % 6],
                CUBE_LEVELS[i % 6],
            )
        }
        232..=255 => {
            let v = 8 + 10 * (index - 232);
            (v, v, v)
        }
    }
}

/// The RGB value a colour is shown with (xterm defaults for named and indexed colours); `None` for
/// [`Color::Reset`], whose value is the terminal's own default.
pub fn color_to_rgb(color: Color) -> Option<Rgb> {
    match color {
        Color::Reset => None,
        Color::Rgb(r, g, b) => Some((r, g, b)),
        Color::Indexed(i) => Some(xterm_rgb(i)),
        named => ANSI16
            .iter()
            .find(|(c, _)| *c == named)
            .map(|(_, rgb)| *rgb),
    }
}

/// Styles for the explorer's chrome, already adapted to one colour depth.
///
/// Each field is a full [`Style`] rather than a bare colour so that, without colour, the same roles are
/// told apart by modifiers (bold titles, dim secondary text, reversed accents).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Theme {
    /// The depth the styles were made for; also what heat maps should be drawn with.
    pub depth: ColorDepth,
    /// The characters maps, bars and charts are drawn with.
    pub glyphs: Glyphs,
    /// Block borders.
    pub border: Style,
    /// Block titles and headings.
    pub title: Style,
    /// Selected items, keys in help text, the focused pane.
    pub accent: Style,
    /// Warnings and alarming values (perforation, energy balance error).
    pub warn: Style,
    /// Secondary text: units, hints, inactive items.
    pub dim: Style,
}

impl Theme {
    /// The theme for `depth`: one RGB palette, quantised for 256 colours, hand-picked ANSI colours for 16,
    /// and modifiers only without colour.
    pub fn new(depth: ColorDepth) -> Self {
        match depth {
            ColorDepth::TrueColor | ColorDepth::Ansi256 => {
                let fg = |rgb| Style::new().fg(quantize(depth, rgb));
                Theme {
                    depth,
                    glyphs: Glyphs::Unicode,
                    border: fg((98, 104, 128)),
                    title: fg((215, 222, 245)).add_modifier(Modifier::BOLD),
                    accent: fg((110, 190, 255)),
                    warn: fg((255, 150, 80)).add_modifier(Modifier::BOLD),
                    dim: fg((128, 134, 156)),
                }
            }
            ColorDepth::Ansi16 => Theme {
                depth,
                glyphs: Glyphs::Unicode,
                border: Style::new().fg(Color::DarkGray),
                title: Style::new().fg(Color::White).add_modifier(Modifier::BOLD),
                accent: Style::new().fg(Color::LightCyan),
                warn: Style::new()
                    .fg(Color::LightYellow)
                    .add_modifier(Modifier::BOLD),
                dim: Style::new().fg(Color::DarkGray),
            },
            ColorDepth::NoColor => Theme {
                depth,
                glyphs: Glyphs::Unicode,
                border: Style::new(),
                title: Style::new().add_modifier(Modifier::BOLD),
                accent: Style::new().add_modifier(Modifier::REVERSED),
                warn: Style::new().add_modifier(Modifier::BOLD | Modifier::UNDERLINED),
                dim: Style::new().add_modifier(Modifier::DIM),
            },
        }
    }
}

impl Theme {
    /// The same styles drawn with `glyphs`.
    pub fn with_glyphs(self, glyphs: Glyphs) -> Self {
        Theme { glyphs, ..self }
    }
}

impl Default for Theme {
    /// The true-colour theme.
    fn default() -> Self {
        Theme::new(ColorDepth::TrueColor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fake environment from `(key, value)` pairs.
    fn env<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |key| {
            pairs
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn detect_follows_the_conventions() {
        use ColorDepth::*;
        let cases: &[(&[(&str, &str)], ColorDepth)] = &[
            (&[], Ansi16),
            (&[("TERM", "xterm")], Ansi16),
            (&[("TERM", "xterm-256color")], Ansi256),
            (&[("TERM", "tmux-256color")], Ansi256),
            (&[("TERM", "xterm-direct")], TrueColor),
            (
                &[("TERM", "xterm-256color"), ("COLORTERM", "truecolor")],
                TrueColor,
            ),
            (&[("TERM", "xterm"), ("COLORTERM", "24bit")], TrueColor),
            (&[("COLORTERM", "TrueColor")], TrueColor),
            (&[("TERM", "xterm"), ("COLORTERM", "yes")], Ansi16),
            (&[("TERM", "dumb")], NoColor),
            (&[("TERM", "dumb"), ("COLORTERM", "truecolor")], NoColor),
            (&[("NO_COLOR", "1"), ("COLORTERM", "truecolor")], NoColor),
            (&[("NO_COLOR", ""), ("TERM", "xterm-256color")], Ansi256),
        ];
        // Without terminfo entries the name decides.
        for (vars, expected) in cases {
            assert_eq!(detect_with(&env(vars), &|_| None), *expected, "{vars:?}");
        }
    }

    #[test]
    fn terminfo_colours_decide_after_no_color_and_colorterm() {
        use ColorDepth::*;
        // The `colors` capabilities of ncurses' entries.
        let db = |term: &str| match term {
            "xterm" | "linux" => Some(8),
            "vt100" => Some(0),
            "xterm-256color" => Some(256),
            "xterm-direct" => Some(1 << 24),
            "ansi-16" => Some(16),
            _ => None,
        };
        for (vars, expected) in [
            (&[("TERM", "vt100")][..], NoColor),
            (&[("TERM", "xterm")], Ansi16),
            (&[("TERM", "linux")], Ansi16),
            (&[("TERM", "ansi-16")], Ansi16),
            (&[("TERM", "xterm-256color")], Ansi256),
            (&[("TERM", "xterm-direct")], TrueColor),
            (&[("TERM", "vt100"), ("COLORTERM", "truecolor")], TrueColor),
            (&[("TERM", "xterm-256color"), ("NO_COLOR", "1")], NoColor),
            (&[("TERM", "foot-256color")], Ansi256),
        ] {
            assert_eq!(detect_with(&env(vars), &db), expected, "{vars:?}");
        }
        // The real database, where this machine has it (Debian's ncurses-base: vt100 has no colours).
        if let Some(n) = terminfo_colors("vt100") {
            assert_eq!(n, 0);
            assert_eq!(detect(&env(&[("TERM", "vt100")])), NoColor);
        }
        assert_eq!(terminfo_colors("no-such-terminal-xyz"), None);
    }

    #[test]
    fn glyphs_are_ascii_on_the_console_and_dumb_is_refused() {
        for (term, glyphs) in [
            ("linux", Glyphs::Ascii),
            ("vt100", Glyphs::Ascii),
            ("xterm-256color", Glyphs::Unicode),
            ("", Glyphs::Unicode),
        ] {
            let vars = [("TERM", term)];
            assert_eq!(GlyphChoice::Auto.resolve(&env(&vars)), glyphs, "{term}");
            assert_eq!(GlyphChoice::Unicode.resolve(&env(&vars)), Glyphs::Unicode);
            assert_eq!(GlyphChoice::Ascii.resolve(&env(&vars)), Glyphs::Ascii);
        }
        let dumb = unusable_terminal(&env(&[("TERM", "dumb")])).expect("refused");
        assert!(
            dumb.contains("TERM=dumb") && dumb.contains("pdimpact run"),
            "{dumb}"
        );
        assert_eq!(unusable_terminal(&env(&[("TERM", "linux")])), None);
    }

    #[test]
    fn color_choice_forces_or_detects() {
        let vars = env(&[("TERM", "xterm-256color")]);
        assert_eq!(ColorChoice::Auto.resolve(&vars), ColorDepth::Ansi256);
        assert_eq!(ColorChoice::TrueColor.resolve(&vars), ColorDepth::TrueColor);
        assert_eq!(ColorChoice::Ansi16.resolve(&vars), ColorDepth::Ansi16);
        assert_eq!(ColorChoice::Never.resolve(&vars), ColorDepth::NoColor);
    }

    #[test]
    fn color_choice_parses_flag_values() {
        use clap::ValueEnum;
        let parse = |s| ColorChoice::from_str(s, true).unwrap();
        assert_eq!(parse("auto"), ColorChoice::Auto);
        assert_eq!(parse("truecolor"), ColorChoice::TrueColor);
        assert_eq!(parse("24bit"), ColorChoice::TrueColor);
        assert_eq!(parse("256"), ColorChoice::Ansi256);
        assert_eq!(parse("16"), ColorChoice::Ansi16);
        assert_eq!(parse("never"), ColorChoice::Never);
    }

    #[test]
    fn xterm256_quantises_known_colours() {
        let cases = [
            ((0, 0, 0), 16),
            ((255, 255, 255), 231),
            ((255, 0, 0), 196),
            ((0, 255, 0), 46),
            ((0, 0, 255), 21),
            ((95, 135, 175), 67),
            ((100, 140, 170), 67),
            ((128, 128, 128), 244),
            ((18, 18, 18), 233),
            ((100, 100, 100), 241),
            ((238, 238, 238), 255),
            ((31, 12, 72), 17),
        ];
        for (rgb, index) in cases {
            assert_eq!(xterm256_index(rgb), index, "{rgb:?}");
        }
    }

    #[test]
    fn xterm_rgb_inverts_the_palette() {
        for index in 16..=255u8 {
            assert_eq!(xterm256_index(xterm_rgb(index)), index);
        }
        assert_eq!(xterm_rgb(196), (255, 0, 0));
        assert_eq!(xterm_rgb(244), (128, 128, 128));
    }

    #[test]
    fn ansi16_picks_perceptually_near_colours() {
        assert_eq!(nearest_ansi16((0, 0, 0)), Color::Black);
        assert_eq!(nearest_ansi16((250, 250, 250)), Color::White);
        assert_eq!(nearest_ansi16((200, 10, 10)), Color::Red);
        assert_eq!(nearest_ansi16((5, 48, 160)), Color::Blue);
        assert_eq!(nearest_ansi16((128, 128, 128)), Color::DarkGray);
    }

    #[test]
    fn data_colours_avoid_the_background() {
        for i in 0..=20 {
            let t = i as f32 / 20.0;
            for map in [
                ColorMap::Damage,
                ColorMap::Viridis,
                ColorMap::Difference,
                ColorMap::IceFire,
            ] {
                assert_ne!(color_for(ColorDepth::Ansi16, t, map), Color::Black);
                assert_ne!(color_for(ColorDepth::Ansi256, t, map), Color::Indexed(16));
            }
        }
    }

    #[test]
    fn sequential_maps_run_dark_to_bright() {
        let luma =
            |(r, g, b): Rgb| 0.2126 * f32::from(r) + 0.7152 * f32::from(g) + 0.0722 * f32::from(b);
        for map in [ColorMap::Damage, ColorMap::Viridis] {
            let lumas: Vec<f32> = (0..=10)
                .map(|i| luma(screen_rgb(map, i as f32 / 10.0)))
                .collect();
            assert!(lumas.windows(2).all(|w| w[0] < w[1]), "{map:?}: {lumas:?}");
        }
    }

    #[test]
    fn diverging_map_is_white_in_the_middle() {
        let (r, g, b) = screen_rgb(ColorMap::Difference, 0.5);
        assert!(r > 230 && g > 230 && b > 230);
        let (r, _, b) = screen_rgb(ColorMap::Difference, 0.0);
        assert!(b > r, "negative is blue");
        let (r, _, b) = screen_rgb(ColorMap::Difference, 1.0);
        assert!(r > b, "positive is red");
    }

    #[test]
    fn damage_on_screen_skips_the_darkest_twelve_percent() {
        // 0 on screen is inferno at 0.12, 1 is inferno's end; other maps are drawn as they are.
        let [r, g, b] = ColorMap::Damage.rgb(INFERNO_START);
        assert_eq!(screen_rgb(ColorMap::Damage, 0.0), (r, g, b));
        let [r, g, b] = ColorMap::Damage.rgb(1.0);
        assert_eq!(screen_rgb(ColorMap::Damage, 1.0), (r, g, b));
        assert_eq!(
            screen_rgb(ColorMap::Damage, f32::NAN),
            screen_rgb(ColorMap::Damage, 0.0)
        );
        for map in [ColorMap::Viridis, ColorMap::Difference, ColorMap::IceFire] {
            let [r, g, b] = map.rgb(0.3_f32.into());
            assert_eq!(screen_rgb(map, 0.3), (r, g, b), "{map:?}");
        }
    }

    #[test]
    fn color_for_honours_the_depth() {
        let map = ColorMap::Viridis;
        let (r, g, b) = screen_rgb(map, 0.3);
        assert_eq!(
            color_for(ColorDepth::TrueColor, 0.3, map),
            Color::Rgb(r, g, b)
        );
        assert_eq!(
            color_for(ColorDepth::Ansi256, 0.3, map),
            Color::Indexed(xterm256_index((r, g, b)))
        );
        assert_eq!(color_for(ColorDepth::NoColor, 0.3, map), Color::Reset);
    }

    #[test]
    fn color_to_rgb_resolves_every_kind() {
        assert_eq!(color_to_rgb(Color::Reset), None);
        assert_eq!(color_to_rgb(Color::Rgb(1, 2, 3)), Some((1, 2, 3)));
        assert_eq!(color_to_rgb(Color::Indexed(21)), Some((0, 0, 255)));
        assert_eq!(color_to_rgb(Color::LightBlue), Some((92, 92, 255)));
        assert_eq!(color_to_rgb(Color::Indexed(12)), Some((92, 92, 255)));
    }

    #[test]
    fn themes_use_only_colours_of_their_depth() {
        let no_color = Theme::new(ColorDepth::NoColor);
        assert_eq!(no_color.title.fg, None);
        assert!(no_color.title.add_modifier.contains(Modifier::BOLD));
        assert!(matches!(
            Theme::new(ColorDepth::Ansi256).accent.fg,
            Some(Color::Indexed(_))
        ));
        assert!(matches!(
            Theme::new(ColorDepth::TrueColor).warn.fg,
            Some(Color::Rgb(..))
        ));
    }
}
