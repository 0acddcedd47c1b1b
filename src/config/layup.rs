//! The ply-stack grammar: stacking sequences such as `[0]6`, `[+45/-45/0]s` or `[0/90]2s`.
//!
//! A laminate plate has one ply per lattice layer, layer k = 0 being the bottom face (docs/MODEL.md §4). A
//! stacking sequence lists fibre angles in degrees, bottom to top, inside brackets:
//!
//! ```text
//! layup  := '[' ply ('/' ply)* ']' count? 's'?
//! ply    := sign? number '°'?
//! sign   := '+' | '-' | '−' | '±' | '∓' | '+-' | '-+'
//! number := digits ('.' digits?)? | '.' digits
//! count  := digits            (at least 1)
//! ```
//!
//! Whitespace is allowed between any two tokens (`[ +45 / -45 / 0 ]s`). `±45` expands to `+45/-45` and
//! `∓45` to `-45/+45`; a count `n` repeats the whole bracket n times; `s` appends the mirror image of the
//! sequence so far (so `[0/90]2s` is 0/90/0/90/90/0/90/0). Only the directions of the simple cubic lattice
//! in the ply plane are fibre directions: 0°, 90°, ±45° and their equivalents modulo 180° (135 ≡ −45,
//! −90 ≡ 90, 180 ≡ 0); any other angle is refused, because no bond of the lattice could carry that fibre.
//!
//! Errors carry the offending text and a column, and display with a caret under the problem.

use std::f64::consts::FRAC_1_SQRT_2;
use std::fmt;
use std::str::FromStr;

use super::text::plural;

/// Most plies a stacking sequence may expand to. A plate has one ply per lattice layer, so anything near
/// this is already far beyond a buildable lattice; the cap keeps a typo such as `[0]6000000000` from
/// trying to allocate the expansion.
pub const MAX_PLIES: usize = 10_000;

/// Tolerance (degrees) when matching an angle to a lattice direction, so that angles computed in floating
/// point (e.g. `atan2` of a diagonal) still match; written decimals such as `45.0` are exact anyway.
const ANGLE_TOLERANCE_DEG: f64 = 1e-9;

/// The reminder attached to every refused angle.
const ALLOWED_ANGLES: &str = "allowed: 0, 90, +45, -45 and equivalents mod 180";

/// A lattice fibre direction in the ply plane, used by the bond builder to pick the fibre bonds of a ply.
///
/// These are the only in-plane directions along which the simple cubic lattice has bonds through an
/// interior node, hence the only fibre angles the model supports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FibreDirection {
    /// Fibres along x (0°).
    Deg0,
    /// Fibres along y (90°).
    Deg90,
    /// Fibres along the (1, 1) diagonal (+45°).
    Plus45,
    /// Fibres along the (1, −1) diagonal (−45°, equivalently 135°).
    Minus45,
}

impl FibreDirection {
    /// The lattice direction of a fibre at `a` degrees, or `None` when `a` (modulo 180°) is not 0, 45, 90
    /// or 135 (to within 1e-9°) or is not finite. A fibre has no arrow, hence the period of 180°.
    pub fn from_angle_deg(a: f64) -> Option<FibreDirection> {
        if !a.is_finite() {
            return None;
        }
        let reduced = a.rem_euclid(180.0);
        let eighths = (reduced / 45.0).round();
        if (reduced - 45.0 * eighths).abs() > ANGLE_TOLERANCE_DEG {
            return None;
        }
        // `eighths` is 0..=4 here; 4 (just below 180°) wraps to 0°.
        Some(match eighths as u8 % 4 {
            0 => FibreDirection::Deg0,
            1 => FibreDirection::Plus45,
            2 => FibreDirection::Deg90,
            _ => FibreDirection::Minus45,
        })
    }

    /// Unit vector (x, y) of the fibre in the ply plane (x = 0°, +45° = (1,1)/√2), for testing whether a
    /// bond is parallel to the fibre.
    pub fn unit(self) -> [f64; 2] {
        match self {
            FibreDirection::Deg0 => [1.0, 0.0],
            FibreDirection::Deg90 => [0.0, 1.0],
            FibreDirection::Plus45 => [FRAC_1_SQRT_2, FRAC_1_SQRT_2],
            FibreDirection::Minus45 => [FRAC_1_SQRT_2, -FRAC_1_SQRT_2],
        }
    }

    /// The canonical angle in degrees, in (−90, 90]: 0, 90, 45 or −45.
    pub fn angle_deg(self) -> f64 {
        match self {
            FibreDirection::Deg0 => 0.0,
            FibreDirection::Deg90 => 90.0,
            FibreDirection::Plus45 => 45.0,
            FibreDirection::Minus45 => -45.0,
        }
    }
}

/// Writes the angle as it appears in a canonical stacking sequence: `0`, `90`, `+45` or `-45`.
impl fmt::Display for FibreDirection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FibreDirection::Deg0 => "0",
            FibreDirection::Deg90 => "90",
            FibreDirection::Plus45 => "+45",
            FibreDirection::Minus45 => "-45",
        })
    }
}

/// A parsed stacking sequence, bottom ply first.
///
/// It keeps the normalised structure of the source text (the bracket's directions with `±` pairs
/// expanded, the repeat count and the symmetry flag) so that [`Display`](fmt::Display) writes it back
/// compactly, plus the expanded ply list. Two layups written the same way up to spelling (`45` / `+45.0`
/// / `-135`, `±45` / `+45/-45`, whitespace) are equal; `[0]2` and `[0/0]` expand alike but are not.
#[derive(Debug, Clone, PartialEq)]
pub struct Layup {
    /// The bracket's plies, bottom first, `±θ` already split in two.
    group: Vec<FibreDirection>,
    /// How many times the bracket repeats (at least 1).
    repeat: usize,
    /// Whether the repeated sequence is followed by its mirror image.
    symmetric: bool,
    /// The full expansion, one entry per ply, bottom (k = 0) first.
    plies: Vec<FibreDirection>,
    /// `plies` as canonical angles in degrees.
    angles: Vec<f64>,
}

impl Layup {
    /// Parses a stacking sequence such as `[+45/-45/0]s`; see the module documentation for the grammar.
    /// Malformed text and non-lattice angles give a [`LayupError`] pointing at the problem.
    pub fn parse(text: &str) -> Result<Layup, LayupError> {
        Parser::new(text).layup()
    }

    /// Fibre angles in degrees, bottom (k = 0) to top, canonicalised to (-90, 90]: 0, 45, -45, 90.
    pub fn angles_deg(&self) -> &[f64] {
        &self.angles
    }

    /// Number of plies after expansion, which must equal the plate's number of lattice layers.
    pub fn len(&self) -> usize {
        self.plies.len()
    }

    /// Whether the layup has no ply; never true for a parsed layup (an empty bracket is refused).
    pub fn is_empty(&self) -> bool {
        self.plies.is_empty()
    }

    /// Fibre direction of every ply, bottom (k = 0) to top, for the bond builder.
    pub fn directions(&self) -> Vec<FibreDirection> {
        self.plies.clone()
    }

    /// Check the number of plies against the plate's layer count; error shows the text with a caret.
    ///
    /// The error shows the canonical text (see [`Display`](fmt::Display)) with the caret under the
    /// closing bracket, where the repeat count and symmetry that set the ply count are written.
    pub fn check_layers(&self, n_layers: usize) -> Result<(), LayupError> {
        if self.len() == n_layers {
            return Ok(());
        }
        let text = self.to_string();
        let column = text.chars().position(|c| c == ']').unwrap_or(0);
        Err(LayupError {
            message: format!(
                "has {} but the plate has {} (thickness / spacing)",
                plural(self.len(), "ply", "plies"),
                plural(n_layers, "layer", "layers"),
            ),
            text,
            column,
        })
    }
}

/// Writes the compact canonical form, e.g. `[+45/-45/0]s`, `[0]6` or `[0/90]2s`: no whitespace, angles as
/// `0`, `90`, `+45`, `-45`, `±` pairs written out, the count only when above 1. It parses back to an equal
/// [`Layup`].
impl fmt::Display for Layup {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("[")?;
        for (i, direction) in self.group.iter().enumerate() {
            if i > 0 {
                f.write_str("/")?;
            }
            write!(f, "{direction}")?;
        }
        f.write_str("]")?;
        if self.repeat > 1 {
            write!(f, "{}", self.repeat)?;
        }
        if self.symmetric {
            f.write_str("s")?;
        }
        Ok(())
    }
}

/// Same as [`Layup::parse`], so that `"[0]6".parse::<Layup>()` works.
impl FromStr for Layup {
    type Err = LayupError;

    fn from_str(text: &str) -> Result<Layup, LayupError> {
        Layup::parse(text)
    }
}

/// Error with the offending text and a caret under the problem.
///
/// Displays on three lines, e.g.
///
/// ```text
/// ply stack "[+45/-45/30]s": 30° is not a lattice direction (allowed: 0, 90, +45, -45 and equivalents mod 180)
///   [+45/-45/30]s
///            ^
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct LayupError {
    /// What is wrong, without the text (e.g. `repeat count must be at least 1`).
    pub message: String,
    /// The stacking sequence as given to [`Layup::parse`] (or the canonical form, for
    /// [`Layup::check_layers`]).
    pub text: String,
    /// Index, in chars of `text`, of the first character of the problem; `text.chars().count()` when the
    /// text ended too early.
    pub column: usize,
}

impl fmt::Display for LayupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Line breaks in the text would break the caret's alignment: show them as spaces (one char each).
        let shown: String = self
            .text
            .chars()
            .map(|c| if c.is_control() && c != '\t' { ' ' } else { c })
            .collect();
        // Copy tabs into the caret line so that it lines up whatever the terminal's tab width.
        let pad: String = shown
            .chars()
            .chain(std::iter::repeat(' '))
            .take(self.column)
            .map(|c| if c == '\t' { '\t' } else { ' ' })
            .collect();
        write!(
            f,
            "ply stack \"{shown}\": {}\n  {shown}\n  {pad}^",
            self.message
        )
    }
}

/// How a ply's angle was signed in the text.
#[derive(Debug, Clone, Copy)]
enum Sign {
    /// No sign: the angle as written.
    None,
    /// `+θ`.
    Plus,
    /// `-θ` (ASCII hyphen or U+2212 minus).
    Minus,
    /// `±θ` or `+-θ`: two plies, +θ then −θ.
    PlusMinus,
    /// `∓θ` or `-+θ`: two plies, −θ then +θ.
    MinusPlus,
}

impl Sign {
    /// The sign as shown in error messages.
    fn symbol(self) -> &'static str {
        match self {
            Sign::None => "",
            Sign::Plus => "+",
            Sign::Minus => "-",
            Sign::PlusMinus => "±",
            Sign::MinusPlus => "∓",
        }
    }
}

/// A hand-written single-pass parser over the chars of the text, so that columns are char indices.
struct Parser<'a> {
    text: &'a str,
    chars: Vec<char>,
    pos: usize,
}

impl<'a> Parser<'a> {
    fn new(text: &'a str) -> Self {
        Parser {
            text,
            chars: text.chars().collect(),
            pos: 0,
        }
    }

    fn peek(&self) -> Option<char> {
        self.chars.get(self.pos).copied()
    }

    fn peek_at(&self, offset: usize) -> Option<char> {
        self.chars.get(self.pos + offset).copied()
    }

    fn skip_whitespace(&mut self) {
        while self.peek().is_some_and(char::is_whitespace) {
            self.pos += 1;
        }
    }

    /// Consumes a run of ASCII digits and returns it (possibly empty).
    fn digits(&mut self) -> String {
        let start = self.pos;
        while self.peek().is_some_and(|c| c.is_ascii_digit()) {
            self.pos += 1;
        }
        self.chars[start..self.pos].iter().collect()
    }

    fn error(&self, column: usize, message: impl Into<String>) -> LayupError {
        LayupError {
            message: message.into(),
            text: self.text.to_owned(),
            column,
        }
    }

    /// The whole text: bracket, optional count, optional `s`, nothing else.
    fn layup(mut self) -> Result<Layup, LayupError> {
        self.skip_whitespace();
        match self.peek() {
            Some('[') => self.pos += 1,
            None => {
                return Err(self.error(
                    self.pos,
                    "empty ply stack; write e.g. \"[0]6\" or \"[+45/-45/0]s\"",
                ))
            }
            Some(c) if c.is_ascii_digit() || "+-−±∓.".contains(c) => {
                return Err(self.error(
                    self.pos,
                    "the ply list must be in brackets, e.g. \"[0/90]\" or \"[0/90]s\"",
                ))
            }
            Some(c) => {
                return Err(self.error(
                    self.pos,
                    format!("expected '[' to open the ply list, found '{c}'"),
                ))
            }
        }
        let group = self.group()?;
        let close = self.pos - 1;

        self.skip_whitespace();
        let count_column = self.pos;
        let repeat = match self.digits() {
            digits if digits.is_empty() => 1,
            digits => match digits.parse::<usize>() {
                Ok(0) => return Err(self.error(count_column, "repeat count must be at least 1")),
                Ok(n) => n,
                Err(_) => {
                    return Err(
                        self.error(count_column, format!("repeat count {digits} is too large"))
                    )
                }
            },
        };

        self.skip_whitespace();
        let symmetric = matches!(self.peek(), Some('s' | 'S'));
        if symmetric {
            self.pos += 1;
        }

        self.skip_whitespace();
        if let Some(c) = self.peek() {
            let message = if symmetric && c.is_ascii_digit() {
                "the repeat count goes before the 's', e.g. \"[0/90]2s\"".to_owned()
            } else {
                format!(
                    "unexpected '{c}' after the ply list; only a repeat count and/or 's' may follow ']'"
                )
            };
            return Err(self.error(self.pos, message));
        }

        let total = group
            .len()
            .checked_mul(repeat)
            .and_then(|n| n.checked_mul(if symmetric { 2 } else { 1 }))
            .filter(|&n| n <= MAX_PLIES);
        let Some(total) = total else {
            let column = if repeat > 1 { count_column } else { close };
            return Err(self.error(column, format!("expands to more than {MAX_PLIES} plies")));
        };

        let mut plies = Vec::with_capacity(total);
        for _ in 0..repeat {
            plies.extend_from_slice(&group);
        }
        if symmetric {
            let mirror: Vec<FibreDirection> = plies.iter().rev().copied().collect();
            plies.extend(mirror);
        }
        let angles = plies.iter().map(|d| d.angle_deg()).collect();
        Ok(Layup {
            group,
            repeat,
            symmetric,
            plies,
            angles,
        })
    }

    /// The plies between `[` (already consumed) and `]` (consumed here).
    fn group(&mut self) -> Result<Vec<FibreDirection>, LayupError> {
        let mut group = Vec::new();
        loop {
            self.skip_whitespace();
            match self.peek() {
                None => return Err(self.error(self.pos, "missing ']' to close the ply list")),
                Some(']') if group.is_empty() => {
                    return Err(self.error(
                        self.pos,
                        "empty ply list: give at least one angle, e.g. \"[0]\"",
                    ))
                }
                Some(']') => return Err(self.error(self.pos, "missing angle between '/' and ']'")),
                Some('/') if group.is_empty() => {
                    return Err(self.error(self.pos, "missing angle before the first '/'"))
                }
                Some('/') => {
                    return Err(self.error(self.pos, "missing angle between two '/' (empty ply)"))
                }
                Some('[') => {
                    return Err(self.error(
                        self.pos,
                        "unexpected '[': nested brackets are not supported",
                    ))
                }
                Some(_) => self.ply(&mut group)?,
            }
            self.skip_whitespace();
            match self.peek() {
                Some('/') => self.pos += 1,
                Some(']') => {
                    self.pos += 1;
                    return Ok(group);
                }
                None => return Err(self.error(self.pos, "missing ']' to close the ply list")),
                Some(c) => {
                    return Err(self.error(
                        self.pos,
                        format!("expected '/' or ']' after an angle, found '{c}'"),
                    ))
                }
            }
        }
    }

    /// One signed angle, pushing one direction (two for `±θ` / `∓θ`) onto `group`.
    fn ply(&mut self, group: &mut Vec<FibreDirection>) -> Result<(), LayupError> {
        let start = self.pos;
        let (sign, width) = match (self.peek(), self.peek_at(1)) {
            (Some('+'), Some('-' | '−')) => (Sign::PlusMinus, 2),
            (Some('-' | '−'), Some('+')) => (Sign::MinusPlus, 2),
            (Some('+'), _) => (Sign::Plus, 1),
            (Some('-' | '−'), _) => (Sign::Minus, 1),
            (Some('±'), _) => (Sign::PlusMinus, 1),
            (Some('∓'), _) => (Sign::MinusPlus, 1),
            _ => (Sign::None, 0),
        };
        self.pos += width;
        self.skip_whitespace();

        let number_column = self.pos;
        while self
            .peek()
            .is_some_and(|c| !c.is_whitespace() && !"[]/".contains(c))
        {
            self.pos += 1;
        }
        let token: String = self.chars[number_column..self.pos].iter().collect();
        if token.is_empty() {
            return Err(self.error(
                number_column,
                format!("expected a number of degrees after '{}'", sign.symbol()),
            ));
        }
        let number = token.strip_suffix('°').unwrap_or(&token);
        let magnitude = parse_degrees(number).ok_or_else(|| {
            self.error(
                number_column,
                format!("'{token}' is not a number of degrees"),
            )
        })?;

        let refuse = || {
            self.error(
                start,
                format!(
                    "{}{number}° is not a lattice direction ({ALLOWED_ANGLES})",
                    sign.symbol()
                ),
            )
        };
        let plus = FibreDirection::from_angle_deg(magnitude).ok_or_else(refuse)?;
        let minus = FibreDirection::from_angle_deg(-magnitude).ok_or_else(refuse)?;
        match sign {
            Sign::None | Sign::Plus => group.push(plus),
            Sign::Minus => group.push(minus),
            Sign::PlusMinus => group.extend([plus, minus]),
            Sign::MinusPlus => group.extend([minus, plus]),
        }
        Ok(())
    }
}

/// An unsigned decimal number of degrees (`45`, `45.0`, `45.`, `.5`), or `None`. Stricter than
/// `f64::from_str`, which would also take `inf`, `NaN`, exponents and a sign.
fn parse_degrees(number: &str) -> Option<f64> {
    let (whole, fraction) = number.split_once('.').unwrap_or((number, ""));
    let all_digits = |s: &str| s.chars().all(|c| c.is_ascii_digit());
    let valid =
        all_digits(whole) && all_digits(fraction) && !(whole.is_empty() && fraction.is_empty());
    if valid {
        number.parse().ok()
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn angles(text: &str) -> Vec<f64> {
        match Layup::parse(text) {
            Ok(layup) => layup.angles_deg().to_vec(),
            Err(e) => panic!("{text:?} should parse:\n{e}"),
        }
    }

    fn error(text: &str) -> LayupError {
        match Layup::parse(text) {
            Ok(layup) => panic!("{text:?} should be refused, got {layup:?}"),
            Err(e) => e,
        }
    }

    #[test]
    fn examples_expand_bottom_to_top() {
        assert_eq!(angles("[0]6"), [0.0; 6]);
        assert_eq!(angles("[+45/-45/0]s"), [45.0, -45.0, 0.0, 0.0, -45.0, 45.0]);
        assert_eq!(angles("[±45/0]s"), angles("[+45/-45/0]s"));
        assert_eq!(
            angles("[0/90]2s"),
            [0.0, 90.0, 0.0, 90.0, 90.0, 0.0, 90.0, 0.0]
        );
        assert_eq!(
            angles("[45/-45/0/0/-45/45]"),
            [45.0, -45.0, 0.0, 0.0, -45.0, 45.0]
        );
        assert_eq!(angles("[0/90]3"), [0.0, 90.0, 0.0, 90.0, 0.0, 90.0]);
        assert_eq!(angles("[ +45 / -45 / 0 ]s"), angles("[+45/-45/0]s"));
        assert_eq!(angles("  [ 0 / 90 ] 2 s  "), angles("[0/90]2s"));
        assert_eq!(angles("[\t0/90]\n"), [0.0, 90.0]);
    }

    #[test]
    fn plus_minus_spellings() {
        let reference = Layup::parse("[+45/-45/0]s");
        assert_eq!(Layup::parse("[±45/0]s"), reference);
        assert_eq!(Layup::parse("[+-45/0]s"), reference);
        assert_eq!(Layup::parse("[+−45/0]s"), reference);
        assert_eq!(angles("[∓45]"), [-45.0, 45.0]);
        assert_eq!(angles("[-+45]"), [-45.0, 45.0]);
        assert_eq!(angles("[± 45]"), [45.0, -45.0]);
        // ±0 and ±90 are legal if pointless: both halves are the same direction.
        assert_eq!(angles("[±90/±0]"), [90.0, 90.0, 0.0, 0.0]);
    }

    #[test]
    fn angle_spellings_and_equivalents() {
        assert_eq!(angles("[135]"), [-45.0]);
        assert_eq!(angles("[-90]"), [90.0]);
        assert_eq!(angles("[180]"), [0.0]);
        assert_eq!(
            angles("[-135/225/270/360/-0]"),
            [45.0, 45.0, 90.0, 0.0, 0.0]
        );
        assert_eq!(angles("[45.0/-45.00/90./.0]"), [45.0, -45.0, 90.0, 0.0]);
        assert_eq!(angles("[45°/−45°]"), [45.0, -45.0]);
        assert_eq!(Layup::parse("[135/+45.0]"), Layup::parse("[-45/45]"));
        // -0 canonicalises to +0, not -0.0.
        assert!(angles("[-0]")[0].is_sign_positive());
    }

    #[test]
    fn trailing_count_and_symmetry() {
        assert_eq!(angles("[0/90]1"), [0.0, 90.0]);
        assert_eq!(angles("[0/90]S"), [0.0, 90.0, 90.0, 0.0]);
        assert_eq!(angles("[0/90]02"), [0.0, 90.0, 0.0, 90.0]);
        assert_eq!(angles("[90]1s"), [90.0, 90.0]);
        assert_eq!(Layup::parse("[0]10").map(|l| l.len()), Ok(10));
    }

    #[test]
    fn display_is_compact_and_canonical() {
        let shown = |text: &str| Layup::parse(text).map(|l| l.to_string());
        assert_eq!(shown("[0]6").as_deref(), Ok("[0]6"));
        assert_eq!(shown("[ +45 / -45 / 0 ]s").as_deref(), Ok("[+45/-45/0]s"));
        assert_eq!(shown("[±45/0]s").as_deref(), Ok("[+45/-45/0]s"));
        assert_eq!(shown("[0/90] 2 S").as_deref(), Ok("[0/90]2s"));
        assert_eq!(
            shown("[135/45.0/-90/180]1").as_deref(),
            Ok("[-45/+45/90/0]")
        );
    }

    #[test]
    fn from_str_matches_parse() {
        assert_eq!("[0/90]2s".parse::<Layup>(), Layup::parse("[0/90]2s"));
        assert_eq!("[30]".parse::<Layup>().map_err(|e| e.column), Err(1));
    }

    #[test]
    fn directions_follow_the_angles() {
        let layup = Layup::parse("[+45/-45/0/90]").expect("valid layup");
        assert_eq!(
            layup.directions(),
            [
                FibreDirection::Plus45,
                FibreDirection::Minus45,
                FibreDirection::Deg0,
                FibreDirection::Deg90
            ]
        );
        assert_eq!(layup.len(), 4);
        assert!(!layup.is_empty());
        for (direction, &angle) in layup.directions().iter().zip(layup.angles_deg()) {
            assert_eq!(direction.angle_deg(), angle);
        }
    }

    #[test]
    fn fibre_direction_from_angle() {
        use FibreDirection::*;
        assert_eq!(FibreDirection::from_angle_deg(0.0), Some(Deg0));
        assert_eq!(FibreDirection::from_angle_deg(-180.0), Some(Deg0));
        assert_eq!(
            FibreDirection::from_angle_deg(179.999_999_999_9),
            Some(Deg0)
        );
        assert_eq!(FibreDirection::from_angle_deg(90.0), Some(Deg90));
        assert_eq!(FibreDirection::from_angle_deg(-90.0), Some(Deg90));
        assert_eq!(FibreDirection::from_angle_deg(45.0), Some(Plus45));
        assert_eq!(FibreDirection::from_angle_deg(-135.0), Some(Plus45));
        assert_eq!(
            FibreDirection::from_angle_deg(1f64.atan2(1.0).to_degrees()),
            Some(Plus45)
        );
        assert_eq!(FibreDirection::from_angle_deg(135.0), Some(Minus45));
        assert_eq!(FibreDirection::from_angle_deg(-45.0), Some(Minus45));
        assert_eq!(FibreDirection::from_angle_deg(30.0), None);
        assert_eq!(FibreDirection::from_angle_deg(22.5), None);
        assert_eq!(FibreDirection::from_angle_deg(44.9), None);
        assert_eq!(FibreDirection::from_angle_deg(f64::NAN), None);
        assert_eq!(FibreDirection::from_angle_deg(f64::INFINITY), None);
    }

    #[test]
    fn fibre_direction_unit_vectors() {
        for direction in [
            FibreDirection::Deg0,
            FibreDirection::Deg90,
            FibreDirection::Plus45,
            FibreDirection::Minus45,
        ] {
            let [x, y] = direction.unit();
            let angle = direction.angle_deg().to_radians();
            assert!((x - angle.cos()).abs() < 1e-15, "{direction:?}");
            assert!((y - angle.sin()).abs() < 1e-15, "{direction:?}");
            assert_eq!(
                FibreDirection::from_angle_deg(direction.angle_deg()),
                Some(direction)
            );
        }
        assert_eq!(
            FibreDirection::Plus45.unit(),
            [FRAC_1_SQRT_2, FRAC_1_SQRT_2]
        );
    }

    #[test]
    fn full_error_message() {
        let e = error("[+45/-45/30]s");
        assert_eq!(
            e.to_string(),
            "ply stack \"[+45/-45/30]s\": 30° is not a lattice direction \
             (allowed: 0, 90, +45, -45 and equivalents mod 180)\n  [+45/-45/30]s\n           ^"
        );
        assert_eq!(e.column, 9);
        assert_eq!(e.text, "[+45/-45/30]s");
    }

    #[test]
    fn errors_point_at_the_problem() {
        // (text, caret column in chars, a fragment of the message)
        let cases: &[(&str, usize, &str)] = &[
            ("", 0, "empty ply stack"),
            ("   ", 3, "empty ply stack"),
            ("0/90", 0, "must be in brackets"),
            ("iso", 0, "expected '['"),
            ("(0/90)", 0, "expected '['"),
            ("[0/90", 5, "missing ']'"),
            ("[", 1, "missing ']'"),
            ("[0/90 s", 6, "expected '/' or ']'"),
            ("[]", 1, "empty ply list"),
            ("[ ]6", 2, "empty ply list"),
            ("[0//90]", 3, "between two '/'"),
            ("[/0]", 1, "before the first '/'"),
            ("[0/]", 3, "between '/' and ']'"),
            ("[0 90]", 3, "expected '/' or ']'"),
            ("[[0]]", 1, "nested brackets"),
            ("[0]6x", 4, "unexpected 'x' after the ply list"),
            ("[0]s s", 5, "unexpected 's'"),
            ("[0]/[90]", 3, "unexpected '/'"),
            ("[0/90]s2", 7, "count goes before the 's'"),
            ("[0]0", 3, "at least 1"),
            ("[0] 00s", 4, "at least 1"),
            ("[0]99999999999999999999999", 3, "too large"),
            ("[0/90]5000s", 6, "more than 10000 plies"),
            ("[0/abc]", 3, "'abc' is not a number"),
            ("[4a]", 1, "'4a' is not a number"),
            ("[1e2]", 1, "'1e2' is not a number"),
            ("[inf]", 1, "'inf' is not a number"),
            ("[++45]", 2, "'+45' is not a number"),
            ("[.]", 1, "'.' is not a number"),
            ("[+]", 2, "expected a number of degrees after '+'"),
            ("[0/±]", 4, "after '±'"),
            ("[+45/-45/30]s", 9, "30° is not a lattice direction"),
            ("[22.5]", 1, "22.5° is not a lattice direction"),
            ("[0/ -30]", 4, "-30° is not a lattice direction"),
            ("[0/±30]", 3, "±30° is not a lattice direction"),
            ("[44.9999]", 1, "44.9999° is not"),
        ];
        for &(text, column, fragment) in cases {
            let e = error(text);
            assert_eq!(e.column, column, "caret column for {text:?}: {e}");
            assert!(
                e.message.contains(fragment),
                "message for {text:?} should contain {fragment:?}: {e}"
            );
            assert_eq!(e.text, text);
        }
    }

    #[test]
    fn caret_counts_chars_not_bytes() {
        let e = error("[±45/∓45/10]");
        assert_eq!(e.column, 9);
        assert!(
            e.to_string().ends_with("\n  [±45/∓45/10]\n           ^"),
            "{e}"
        );
    }

    #[test]
    fn caret_line_copies_tabs_and_hides_line_breaks() {
        let e = error("\t[0/\n30]");
        assert_eq!(e.column, 5);
        assert_eq!(
            e.to_string(),
            "ply stack \"\t[0/ 30]\": 30° is not a lattice direction \
             (allowed: 0, 90, +45, -45 and equivalents mod 180)\n  \t[0/ 30]\n  \t    ^"
        );
    }

    #[test]
    fn missing_bracket_caret_is_after_the_text() {
        let e = error("[0/90");
        assert_eq!(
            e.to_string(),
            "ply stack \"[0/90\": missing ']' to close the ply list\n  [0/90\n       ^"
        );
    }

    #[test]
    fn check_layers_compares_ply_count() {
        let layup = Layup::parse("[ +45 / -45 / 0 ]s").expect("valid layup");
        assert_eq!(layup.check_layers(6), Ok(()));
        let e = layup.check_layers(5).expect_err("6 plies on 5 layers");
        assert_eq!(e.text, "[+45/-45/0]s");
        assert_eq!(e.column, 10);
        assert_eq!(
            e.to_string(),
            "ply stack \"[+45/-45/0]s\": has 6 plies but the plate has 5 layers (thickness / spacing)\n  \
             [+45/-45/0]s\n            ^"
        );
        let single = Layup::parse("[0]").expect("valid layup");
        let e = single.check_layers(1).and(single.check_layers(2));
        assert_eq!(
            e.map_err(|e| e.message),
            Err("has 1 ply but the plate has 2 layers (thickness / spacing)".to_owned())
        );
    }

    /// One token of a generated stacking sequence, with the directions it expands to.
    fn token() -> impl Strategy<Value = (String, Vec<f64>)> {
        prop_oneof![
            prop_oneof![Just("0"), Just("+0"), Just("-0"), Just("180"), Just("0.0")]
                .prop_map(|s| (s.to_owned(), vec![0.0])),
            prop_oneof![
                Just("90"),
                Just("-90"),
                Just("+90"),
                Just("270"),
                Just("90.0")
            ]
            .prop_map(|s| (s.to_owned(), vec![90.0])),
            prop_oneof![
                Just("45"),
                Just("+45"),
                Just("-135"),
                Just("45.0"),
                Just("225")
            ]
            .prop_map(|s| (s.to_owned(), vec![45.0])),
            prop_oneof![
                Just("-45"),
                Just("135"),
                Just("−45"),
                Just("-45.00"),
                Just("315")
            ]
            .prop_map(|s| (s.to_owned(), vec![-45.0])),
            prop_oneof![
                Just("±45"),
                Just("+-45"),
                Just("+−45"),
                Just("∓135"),
                Just("±225")
            ]
            .prop_map(|s| (s.to_owned(), vec![45.0, -45.0])),
            prop_oneof![Just("∓45"), Just("-+45"), Just("±135"), Just("∓ 45")]
                .prop_map(|s| (s.to_owned(), vec![-45.0, 45.0])),
        ]
    }

    /// Whitespace to sprinkle between tokens.
    fn gap() -> impl Strategy<Value = &'static str> {
        prop_oneof![4 => Just(""), 1 => Just(" "), 1 => Just("  "), 1 => Just("\t")]
    }

    proptest! {
        #[test]
        fn display_round_trips_and_length_adds_up(
            tokens in prop::collection::vec((token(), gap(), gap()), 1..8),
            repeat in 1usize..4,
            write_one in any::<bool>(),
            symmetric in any::<bool>(),
            (before, after) in (gap(), gap()),
        ) {
            let body: Vec<String> = tokens.iter().map(|((s, _), l, r)| format!("{l}{s}{r}")).collect();
            let count = if repeat > 1 || write_one { repeat.to_string() } else { String::new() };
            let text = format!(
                "{before}[{}]{after}{count}{after}{}{before}",
                body.join("/"),
                if symmetric { "s" } else { "" },
            );
            let layup = Layup::parse(&text).map_err(|e| TestCaseError::fail(format!("{e}")))?;

            let mut expected: Vec<f64> = Vec::new();
            for _ in 0..repeat {
                expected.extend(tokens.iter().flat_map(|((_, a), _, _)| a.iter().copied()));
            }
            if symmetric {
                let mirror: Vec<f64> = expected.iter().rev().copied().collect();
                expected.extend(mirror);
            }
            let expanded: usize = tokens.iter().map(|((_, a), _, _)| a.len()).sum();
            prop_assert_eq!(layup.len(), expanded * repeat * if symmetric { 2 } else { 1 });
            prop_assert_eq!(layup.angles_deg(), &expected[..]);

            let shown = layup.to_string();
            prop_assert!(!shown.contains(char::is_whitespace), "{}", shown);
            let again = Layup::parse(&shown).map_err(|e| TestCaseError::fail(format!("{e}")))?;
            prop_assert_eq!(again.angles_deg(), layup.angles_deg());
            prop_assert_eq!(&again, &layup);
            prop_assert_eq!(again.to_string(), shown);
            prop_assert_eq!(layup.check_layers(layup.len()), Ok(()));
        }
    }
}
