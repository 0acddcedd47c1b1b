//! The `--velocities` list of `sweep` and `compare`: an inclusive range `START:STOP:STEP` or a comma
//! list `60,100,140` (m/s), and the folder label of each velocity (`v060`, `v062p5`).

/// Most points one sweep may have (a guard against a mistyped step).
pub const MAX_POINTS: usize = 1000;

/// What the flag accepts, for error messages.
const EXPECTED: &str =
    "expected START:STOP:STEP with 0 < START ≤ STOP and STEP > 0 (m/s, inclusive), \
                        or a comma list of velocities > 0 such as 60,100,140";

/// Parses `--velocities` into ascending, distinct velocities (m/s). Errors name the flag and what is
/// allowed.
pub fn parse_velocities(text: &str) -> Result<Vec<f64>, String> {
    let fail = |why: String| format!("--velocities {text:?}: {why}; {EXPECTED}");
    let number = |s: &str, what: &str| -> Result<f64, String> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| fail(format!("{what} {:?} is not a number", s.trim())))?;
        if !v.is_finite() {
            return Err(fail(format!("{what} {v} is not finite")));
        }
        Ok(v)
    };
    let mut values = if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        let [start, stop, step] = parts[..] else {
            return Err(fail(format!(
                "{} parts separated by ':', not 3",
                parts.len()
            )));
        };
        let (start, stop, step) = (
            number(start, "START")?,
            number(stop, "STOP")?,
            number(step, "STEP")?,
        );
        if start <= 0.0 {
            return Err(fail(format!("START {start} m/s is not > 0")));
        }
        if start > stop {
            return Err(fail(format!(
                "START {start} m/s is greater than STOP {stop} m/s"
            )));
        }
        if step <= 0.0 {
            return Err(fail(format!("STEP {step} m/s is not > 0")));
        }
        let n = ((stop - start) / step + 1e-9).floor() + 1.0;
        if n > MAX_POINTS as f64 {
            return Err(fail(format!("that is {n} points: allowed ≤ {MAX_POINTS}")));
        }
        (0..n as usize)
            .map(|i| tidy(start + i as f64 * step))
            .collect()
    } else {
        let mut v = Vec::new();
        for s in text.split(',') {
            let x = number(s, "velocity")?;
            if x <= 0.0 || tidy(x) <= 0.0 {
                return Err(fail(format!(
                    "velocity {} m/s is not > 0 (velocities are kept to 1e-6 m/s)",
                    crate::config::num(x)
                )));
            }
            v.push(tidy(x));
        }
        if v.len() > MAX_POINTS {
            return Err(fail(format!(
                "that is {} points: allowed ≤ {MAX_POINTS}",
                v.len()
            )));
        }
        v
    };
    values.sort_by(f64::total_cmp);
    if let Some(w) = values.windows(2).find(|w| w[0] == w[1]) {
        return Err(fail(format!("{} m/s appears twice", w[0])));
    }
    Ok(values)
}

/// Rounds away the binary noise of `start + i·step` (to 1 µm/s), so 0.1 + 2 × 0.1 is 0.3.
fn tidy(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// Folder label of a velocity: `v060` for 60 m/s, `v062p5` for 62.5 m/s, `v1000` for 1000 m/s.
pub fn velocity_label(v: f64) -> String {
    let text = format!("{v}");
    let (int, frac) = text.split_once('.').unwrap_or((&text, ""));
    let int: u64 = int.parse().unwrap_or(0);
    if frac.is_empty() {
        format!("v{int:03}")
    } else {
        format!("v{int:03}p{frac}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_inclusive() {
        let v = parse_velocities("30:200:10").expect("range");
        assert_eq!(v.len(), 18);
        assert_eq!((v[0], v[17]), (30.0, 200.0));
        assert_eq!(parse_velocities("60:60:5").expect("one"), [60.0]);
        assert_eq!(
            parse_velocities("0.1:0.3:0.1").expect("decimals"),
            [0.1, 0.2, 0.3]
        );
        assert_eq!(parse_velocities("30:45:10").expect("partial"), [30.0, 40.0]);
    }

    #[test]
    fn lists_are_sorted() {
        assert_eq!(
            parse_velocities("140, 60,100").expect("list"),
            [60.0, 100.0, 140.0]
        );
        assert_eq!(parse_velocities("75").expect("single"), [75.0]);
    }

    #[test]
    fn bad_input_names_the_flag_and_the_rule() {
        for (bad, why) in [
            ("200:30:10", "greater than STOP"),
            ("30:200:0", "STEP 0 m/s is not > 0"),
            ("30:200:-5", "STEP -5 m/s is not > 0"),
            ("abc", "\"abc\" is not a number"),
            ("-30:200:10", "START -30 m/s is not > 0"),
            ("60,-100", "velocity -100 m/s is not > 0"),
            ("60,,100", "is not a number"),
            ("0", "velocity 0 m/s is not > 0"),
            ("30:200", "2 parts"),
            ("1:100000:0.01", "allowed ≤ 1000"),
            ("60,60", "appears twice"),
            ("inf", "not finite"),
            ("", "is not a number"),
        ] {
            let e = parse_velocities(bad).expect_err(bad);
            assert!(e.starts_with("--velocities "), "{e}");
            assert!(e.contains(why), "{bad}: {e}");
            assert!(e.contains("START:STOP:STEP"), "{e}");
        }
    }

    #[test]
    fn labels_sort_and_are_unique() {
        assert_eq!(velocity_label(60.0), "v060");
        assert_eq!(velocity_label(5.0), "v005");
        assert_eq!(velocity_label(200.0), "v200");
        assert_eq!(velocity_label(62.5), "v062p5");
        assert_eq!(velocity_label(1000.0), "v1000");
    }
}
