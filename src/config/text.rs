//! Numbers and values in messages, written as a person writes them: `0`, `-0.02`, `2e-7`, `1e-300`, never
//! `0e0` or three hundred digits; and long values cut to a readable length.

/// `count` and its noun, singular for one: `plural(1, "ply", "plies")` is "1 ply", `plural(3, …)`
/// "3 plies" (messages never say "1 threads").
pub fn plural(count: usize, one: &str, many: &str) -> String {
    format!("{count} {}", if count == 1 { one } else { many })
}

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

/// A message cut to `max` characters like [`clip_to`], except for a list of the valid keys
/// (`…, expected one of `a`, `b`, …`), which is the program's own text and is kept whole: a user who
/// mistyped a key needs all of them (issue 19, item 13).
pub fn clip_message(message: &str, max: usize) -> String {
    match message.find("expected one of ") {
        Some(at) => format!("{}{}", clip_to(&message[..at], max), &message[at..]),
        None => clip_to(message, max),
    }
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

    #[test]
    fn a_list_of_valid_keys_is_not_cut() {
        let keys: Vec<String> = (0..40).map(|k| format!("`fiber_key_{k}`")).collect();
        let m = format!("unknown field `x`, expected one of {}", keys.join(", "));
        let c = clip_message(&m, 240);
        assert_eq!(c, m);
        assert!(c.ends_with("`fiber_key_39`"));
        // The user's part before it is still cut.
        let long = format!("unknown field `{}`, expected one of `a`", "y".repeat(500));
        let c = clip_message(&long, 60);
        assert!(
            c.contains(" characters)") && c.ends_with("expected one of `a`"),
            "{c}"
        );
    }
}
