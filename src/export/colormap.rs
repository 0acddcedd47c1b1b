//! Colour maps shared by the PNG exporter and the terminal UI.
//!
//! Kept free of any image or terminal type: a map turns a number in 0..1 into an sRGB triple, and
//! [`normalize`] turns a physical value and its display range into that number.

/// How values are coloured: the one set of colour maps of the PNG figures and the terminal explorer.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum ColorMap {
    /// Perceptually uniform "inferno": 0 (intact) is near black, 1 (fully damaged) bright yellow, so damage
    /// stands out and the map survives greyscale printing.
    #[default]
    Damage,
    /// Diverging blue–white–red ("RdBu" reversed) for signed quantities such as the difference of two
    /// damage maps over −1..1: 0 is blue, 0.5 white, 1 red.
    Difference,
    /// Perceptually uniform purple–green–yellow (matplotlib's viridis), a colour-blind-safe sequential
    /// map; the explorer draws delamination with it.
    Viridis,
    /// Diverging blue–dark grey–orange for dark backgrounds: the middle (zero) is a dark grey that sits
    /// quietly on a dark terminal instead of glaring white, blue is negative, orange positive, both ends
    /// bright; the explorer draws differences with it. Use it with a symmetric range such as −1..1.
    IceFire,
}

/// Stops of [`ColorMap::IceFire`], evenly spaced over 0..1.
const ICE_FIRE: [[u8; 3]; 5] = [
    [125, 205, 255],
    [45, 115, 215],
    [50, 50, 62],
    [205, 75, 40],
    [255, 195, 95],
];

impl ColorMap {
    /// The colour of `value_0_to_1`; values outside 0..1 are clamped and `NaN` is drawn as 0.
    pub fn rgb(self, value_0_to_1: f64) -> [u8; 3] {
        let t = if value_0_to_1.is_nan() {
            0.0
        } else {
            value_0_to_1.clamp(0.0, 1.0)
        };
        let color = match self {
            ColorMap::Damage => colorous::INFERNO.eval_continuous(t),
            ColorMap::Difference => colorous::RED_BLUE.eval_continuous(1.0 - t),
            ColorMap::Viridis => colorous::VIRIDIS.eval_continuous(t),
            ColorMap::IceFire => return piecewise(&ICE_FIRE, t),
        };
        color.into_array()
    }

    /// Whether the map is diverging (centred on the middle of its range) rather than sequential.
    pub fn is_diverging(self) -> bool {
        matches!(self, ColorMap::Difference | ColorMap::IceFire)
    }

    /// The value range the map is meant for: 0..1 (damage) for sequential maps, −1..1 for diverging.
    pub fn default_range(self) -> (f64, f64) {
        if self.is_diverging() {
            (-1.0, 1.0)
        } else {
            (0.0, 1.0)
        }
    }
}

/// Linear interpolation between evenly spaced colour stops at `t` in 0..1.
fn piecewise(stops: &[[u8; 3]], t: f64) -> [u8; 3] {
    let n = stops.len().saturating_sub(1).max(1);
    let x = t.clamp(0.0, 1.0) * n as f64;
    let i = (x.floor() as usize).min(n - 1);
    let f = x - i as f64;
    let (a, b) = (stops[i], stops[(i + 1).min(stops.len() - 1)]);
    let lerp = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * f).round() as u8;
    [lerp(a[0], b[0]), lerp(a[1], b[1]), lerp(a[2], b[2])]
}

/// Maps `value` into 0..1 for the display range `(min, max)`, clamping outside it.
///
/// A degenerate range (`max <= min`, or non-finite bounds) maps everything to 0 so that a grid with no
/// damage yet still renders. `NaN` stays `NaN`: the caller decides how to draw a missing value.
pub fn normalize(value: f64, (min, max): (f64, f64)) -> f64 {
    let span = max - min;
    if value.is_nan() {
        f64::NAN
    } else if span > 0.0 && span.is_finite() {
        ((value - min) / span).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn luminance([r, g, b]: [u8; 3]) -> f64 {
        0.2126 * f64::from(r) + 0.7152 * f64::from(g) + 0.0722 * f64::from(b)
    }

    #[test]
    fn damage_goes_from_dark_to_bright() {
        let dark = ColorMap::Damage.rgb(0.0);
        let bright = ColorMap::Damage.rgb(1.0);
        assert!(luminance(dark) < 10.0, "{dark:?}");
        assert!(luminance(bright) > 200.0, "{bright:?}");
        let steps: Vec<f64> = (0..=10)
            .map(|i| luminance(ColorMap::Damage.rgb(f64::from(i) / 10.0)))
            .collect();
        assert!(steps.windows(2).all(|w| w[0] < w[1]), "{steps:?}");
    }

    #[test]
    fn difference_is_blue_white_red() {
        let [r0, _, b0] = ColorMap::Difference.rgb(0.0);
        let [r1, _, b1] = ColorMap::Difference.rgb(1.0);
        assert!(b0 > r0, "low end is blue");
        assert!(r1 > b1, "high end is red");
        assert!(
            luminance(ColorMap::Difference.rgb(0.5)) > 230.0,
            "middle is near white"
        );
    }

    #[test]
    fn viridis_goes_from_dark_to_bright() {
        let steps: Vec<f64> = (0..=10)
            .map(|i| luminance(ColorMap::Viridis.rgb(f64::from(i) / 10.0)))
            .collect();
        assert!(steps.windows(2).all(|w| w[0] < w[1]), "{steps:?}");
    }

    #[test]
    fn ice_fire_is_dark_in_the_middle_and_bright_at_the_ends() {
        let map = ColorMap::IceFire;
        assert!(luminance(map.rgb(0.5)) < 60.0);
        assert!(luminance(map.rgb(0.0)) > 150.0 && luminance(map.rgb(1.0)) > 150.0);
        let [r, _, b] = map.rgb(0.1);
        assert!(b > r, "negative is blue");
        let [r, _, b] = map.rgb(0.9);
        assert!(r > b, "positive is orange");
        assert_eq!(map.rgb(0.0), ICE_FIRE[0]);
        assert_eq!(map.rgb(0.5), ICE_FIRE[2]);
        assert_eq!(map.rgb(1.0), ICE_FIRE[4]);
    }

    #[test]
    fn diverging_maps_are_meant_for_minus_one_to_one() {
        for (map, diverging) in [
            (ColorMap::Damage, false),
            (ColorMap::Difference, true),
            (ColorMap::Viridis, false),
            (ColorMap::IceFire, true),
        ] {
            assert_eq!(map.is_diverging(), diverging, "{map:?}");
            let range = if diverging { (-1.0, 1.0) } else { (0.0, 1.0) };
            assert_eq!(map.default_range(), range, "{map:?}");
        }
    }

    #[test]
    fn out_of_range_and_nan_are_clamped() {
        for map in [
            ColorMap::Damage,
            ColorMap::Difference,
            ColorMap::Viridis,
            ColorMap::IceFire,
        ] {
            assert_eq!(map.rgb(-3.0), map.rgb(0.0));
            assert_eq!(map.rgb(7.0), map.rgb(1.0));
            assert_eq!(map.rgb(f64::NAN), map.rgb(0.0));
        }
    }

    #[test]
    fn default_is_damage() {
        assert_eq!(ColorMap::default(), ColorMap::Damage);
    }

    #[test]
    fn normalize_maps_the_range_onto_0_1() {
        assert_eq!(normalize(-1.0, (-1.0, 1.0)), 0.0);
        assert_eq!(normalize(0.0, (-1.0, 1.0)), 0.5);
        assert_eq!(normalize(1.0, (-1.0, 1.0)), 1.0);
        assert_eq!(normalize(5.0, (0.0, 1.0)), 1.0);
        assert_eq!(normalize(f64::NEG_INFINITY, (0.0, 1.0)), 0.0);
        assert_eq!(normalize(0.3, (0.0, 0.0)), 0.0);
        assert_eq!(normalize(0.3, (0.0, f64::NAN)), 0.0);
        assert!(normalize(f64::NAN, (0.0, 1.0)).is_nan());
    }
}
