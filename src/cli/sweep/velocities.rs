//! The `--velocities` list of `sweep` and `compare` and the number lists of `--vary`: an inclusive
//! range `START:STOP:STEP` or a comma list `60,100,140`, and the folder label of each velocity
//! (`v060`, `v062p5`).

/// Most points one sweep may have (a guard against a mistyped step).
pub const MAX_POINTS: usize = 1000;

/// What a number list must look like: the flag it came from, its unit and whether values must be > 0.
#[derive(Debug, Clone, Copy)]
pub struct ListSpec<'a> {
    /// Flag (and key) for messages, e.g. `--velocities` or `--vary material.alpha`.
    pub flag: &'a str,
    /// Unit for messages, e.g. ` m/s` (empty for none).
    pub unit: &'a str,
    /// Values must be > 0.
    pub positive: bool,
}

/// Parses `--velocities` into ascending, distinct velocities (m/s). Errors name the flag and what is
/// allowed.
pub fn parse_velocities(text: &str) -> Result<Vec<f64>, String> {
    parse_numbers(
        &ListSpec {
            flag: "--velocities",
            unit: " m/s",
            positive: true,
        },
        text,
    )
}

/// Parses an inclusive `START:STOP:STEP` range or a comma list into ascending, distinct numbers.
pub fn parse_numbers(spec: &ListSpec, text: &str) -> Result<Vec<f64>, String> {
    let unit = spec.unit;
    let expected = if spec.positive {
        format!(
            "expected START:STOP:STEP with 0 < START ≤ STOP and STEP > 0 ({}, inclusive), \
             or a comma list of values > 0 such as 60,100,140",
            if unit.is_empty() {
                "inclusive"
            } else {
                unit.trim()
            }
        )
    } else {
        "expected START:STOP:STEP with START ≤ STOP and STEP > 0 (inclusive), or a comma list \
         such as 0,0.25,0.5"
            .to_string()
    };
    let fail = |why: String| format!("{} {text:?}: {why}; {expected}", spec.flag);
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
    let velocity = spec.flag == "--velocities";
    let item = if velocity { "velocity" } else { "value" };
    // Velocities become folder labels: kept to 1e-6 m/s. Any other key may be tiny (a damping time of
    // 1e-8 s), so its values keep 12 significant digits.
    let round = |x: f64| if velocity { tidy(x) } else { tidy_relative(x) };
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
        if spec.positive && start <= 0.0 {
            return Err(fail(format!("START {start}{unit} is not > 0")));
        }
        if start > stop {
            return Err(fail(format!(
                "START {start}{unit} is greater than STOP {stop}{unit}"
            )));
        }
        if step <= 0.0 {
            return Err(fail(format!("STEP {step}{unit} is not > 0")));
        }
        let n = ((stop - start) / step + 1e-9).floor() + 1.0;
        if n > MAX_POINTS as f64 {
            return Err(fail(format!("that is {n} points: allowed ≤ {MAX_POINTS}")));
        }
        (0..n as usize)
            .map(|i| round(start + i as f64 * step))
            .collect()
    } else {
        let mut v = Vec::new();
        for s in text.split(',') {
            let x = number(s, item)?;
            if spec.positive && (x <= 0.0 || round(x) <= 0.0) {
                return Err(fail(format!(
                    "{item} {}{unit} is not > 0{}",
                    crate::config::num(x),
                    if velocity {
                        " (velocities are kept to 1e-6 m/s)"
                    } else {
                        ""
                    }
                )));
            }
            v.push(round(x));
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
        return Err(fail(format!("{}{unit} appears twice", w[0])));
    }
    Ok(values)
}

/// Rounds away the binary noise of `start + i·step` (to 1 µm/s), so 0.1 + 2 × 0.1 is 0.3.
pub fn tidy(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// Rounds away the binary noise of `start + i·step` to 12 significant digits, for keys of any scale.
pub fn tidy_relative(v: f64) -> f64 {
    format!("{v:.11e}").parse().unwrap_or(v)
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
