//! Colour maps shared by the PNG exporter and the terminal UI.
//!
//! Kept free of any image or terminal type: a map turns a number in 0..1 into an sRGB triple, and
//! [`normalize`] turns a physical value and its display range into that number.

/// How values are coloured.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum ColorMap {
    /// Perceptually uniform "inferno": 0 (intact) is near black, 1 (fully damaged) bright yellow, so damage
    /// stands out and the map survives greyscale printing.
    #[default]
    Damage,
    /// Diverging blue–white–red ("RdBu" reversed) for signed quantities such as the difference of two
    /// damage maps over −1..1: 0 is blue, 0.5 white, 1 red.
    Difference,
}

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
        };
        color.into_array()
    }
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
    fn out_of_range_and_nan_are_clamped() {
        for map in [ColorMap::Damage, ColorMap::Difference] {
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
