//! Numbers and values in messages, written as a person writes them: `0`, `-0.02`, `2e-7`, `1e-300`, never
//! `0e0` or three hundred digits; and long values cut to a readable length.

/// A number as a person writes it: plain decimals from 0.0001 to 10⁷ (`0`, `-0.02`, `12.5`), scientific
/// notation outside (`2e-7`, `1e-300`, `3.2e9`); `NaN`, `inf`, `-inf` as such. Shortest form that reads
/// back to the same value.
pub fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-4..1e7).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Longest value echoed in a message, in characters.
pub const CLIP_CHARS: usize = 60;

/// `value`, or its first [`CLIP_CHARS`] characters followed by `… (N characters)` when longer.
pub fn clip(value: &str) -> String {
    clip_to(value, CLIP_CHARS)
}

/// `text`, or its first `max` characters followed by `… (N characters)` when longer.
pub fn clip_to(text: &str, max: usize) -> String {
    let n = text.chars().count();
    if n <= max {
        return text.to_string();
    }
    let head: String = text.chars().take(max).collect();
    format!("{head}… ({n} characters)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_written() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(-0.02), "-0.02");
        assert_eq!(num(100.0), "100");
        assert_eq!(num(2e-7), "2e-7");
        assert_eq!(num(1e-300), "1e-300");
        assert_eq!(num(3.2e9), "3.2e9");
        assert_eq!(num(0.32), "0.32");
        assert_eq!(num(f64::NAN), "NaN");
    }

    #[test]
    fn long_values_are_cut() {
        assert_eq!(clip("short"), "short");
        let long = "9".repeat(300_000);
        let c = clip(&long);
        assert!(c.len() < 100, "{c}");
        assert!(c.ends_with("… (300000 characters)"), "{c}");
    }
}
