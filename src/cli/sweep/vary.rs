//! `--vary KEY=LIST`: any preset key over a list of values. One key gives a line of points, two a
//! grid (first key the rows, second the columns). `--velocities LIST` is the short form of
//! `--vary projectile.velocity_m_s=LIST`.
//!
//! LIST is an inclusive range `START:STOP:STEP`, a comma list of numbers (sorted ascending), or a
//! comma list of words for text keys (`model.constitutive=pmb,rate`, kept in the order given). Each
//! value is applied as `--set KEY=VALUE`, so the preset validation checks keys and ranges.

use serde::{Deserialize, Serialize};

use super::velocities::{parse_numbers, velocity_label, ListSpec};

/// The key `--velocities` varies.
pub const VELOCITY_KEY: &str = "projectile.velocity_m_s";

/// Most keys one sweep may vary (a line or a grid).
pub const MAX_KEYS: usize = 2;

/// One varied key and its values, as they will be written after `KEY=`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vary {
    /// Dotted preset key, e.g. `projectile.penalty_n_m2`.
    pub key: String,
    /// The values in point order.
    pub values: Vec<String>,
    /// Every value is a number.
    pub numeric: bool,
}

impl Vary {
    /// The values as numbers (`None` for a text key).
    pub fn numbers(&self) -> Option<Vec<f64>> {
        self.numeric
            .then(|| self.values.iter().filter_map(|v| v.parse().ok()).collect())
    }
}

/// Parses one `--vary KEY=LIST`.
pub fn parse_vary(arg: &str) -> Result<Vary, String> {
    let Some((key, list)) = arg.split_once('=') else {
        return Err(format!(
            "--vary {arg:?}: expected KEY=LIST with a dotted preset key such as \
             projectile.penalty_n_m2=2.5e8,2.5e9 or material.alpha=0:0.5:0.25"
        ));
    };
    let key = key.trim();
    if key.is_empty() || !key.contains('.') || key.split('.').any(str::is_empty) {
        return Err(format!(
            "--vary {arg:?}: {key:?} is not a dotted preset key (SECTION.KEY, e.g. material.alpha)"
        ));
    }
    let flag = format!("--vary {key}");
    let velocity = key == VELOCITY_KEY;
    let spec = ListSpec {
        flag: &flag,
        unit: if velocity { " m/s" } else { "" },
        positive: velocity,
    };
    let words: Vec<&str> = list.split(',').map(str::trim).collect();
    let is_number = |w: &&str| w.parse::<f64>().is_ok();
    if list.contains(':') || words.iter().all(is_number) || velocity {
        let values = parse_numbers(&spec, list)?;
        return Ok(Vary {
            key: key.into(),
            values: values.iter().map(|&v| number_text(v)).collect(),
            numeric: true,
        });
    }
    if let Some(bad) = words.iter().find(|w| w.is_empty()) {
        return Err(format!(
            "{flag} {list:?}: an empty value {bad:?} in the list"
        ));
    }
    if words.iter().any(is_number) {
        return Err(format!(
            "{flag} {list:?}: a list mixes numbers and words; give numbers or words"
        ));
    }
    if let Some(w) = words
        .iter()
        .enumerate()
        .find(|(i, w)| words[..*i].contains(w))
    {
        return Err(format!("{flag} {list:?}: {} appears twice", w.1));
    }
    Ok(Vary {
        key: key.into(),
        values: words.iter().map(|w| w.to_string()).collect(),
        numeric: false,
    })
}

/// A number as it is written after `KEY=`: plain (`60`, `0.25`), in exponent form when very large or
/// small (`2.5e10`, `5e-8`).
pub fn number_text(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-3) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Checks a set of varied keys: one or two, each once.
pub fn check_keys(vary: &[Vary]) -> Result<(), String> {
    if vary.is_empty() || vary.len() > MAX_KEYS {
        return Err(format!(
            "give one --vary KEY=LIST (a line) or two (a grid), not {}",
            vary.len()
        ));
    }
    if vary.len() == 2 && vary[0].key == vary[1].key {
        return Err(format!("--vary {}: the key is varied twice", vary[0].key));
    }
    Ok(())
}

/// One point of a line or grid: the value index of each key.
pub fn grid(vary: &[Vary]) -> Vec<Vec<usize>> {
    let mut points = vec![Vec::new()];
    for v in vary {
        points = points
            .into_iter()
            .flat_map(|p| {
                (0..v.values.len()).map(move |i| {
                    let mut q = p.clone();
                    q.push(i);
                    q
                })
            })
            .collect();
    }
    points
}

/// Folder label of one value of a key: `v060` for a velocity, else `LEAF-VALUE` with characters
/// outside `A-Za-z0-9._+-` replaced by `_` (e.g. `alpha-0.25`, `constitutive-pmb`).
pub fn value_label(key: &str, value: &str) -> String {
    if key == VELOCITY_KEY {
        if let Ok(v) = value.parse::<f64>() {
            return velocity_label(v);
        }
    }
    let leaf = key.rsplit('.').next().unwrap_or(key);
    let clean: String = value
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._+-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{leaf}-{clean}")
}

/// Folder label of a point: its value labels joined with `_`.
pub fn point_label(vary: &[Vary], index: &[usize]) -> String {
    vary.iter()
        .zip(index)
        .map(|(v, &i)| value_label(&v.key, &v.values[i]))
        .collect::<Vec<_>>()
        .join("_")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_words_and_ranges() {
        let v = parse_vary("material.alpha=0:0.5:0.25").expect("range");
        assert_eq!(v.values, ["0", "0.25", "0.5"]);
        assert!(v.numeric);
        let v = parse_vary("projectile.penalty_n_m2=2.5e10,2.5e8").expect("list");
        assert_eq!(v.numbers().expect("numbers"), [2.5e8, 2.5e10]);
        let v = parse_vary("model.constitutive=rate,pmb").expect("words");
        assert_eq!(v.values, ["rate", "pmb"]);
        assert!(!v.numeric && v.numbers().is_none());
        assert_eq!(
            parse_vary("projectile.velocity_m_s=60,100")
                .expect("v")
                .values,
            ["60", "100"]
        );
    }

    #[test]
    fn bad_lists_are_refused_with_the_key() {
        for (bad, why) in [
            ("alpha", "expected KEY=LIST"),
            ("alpha=0.1", "not a dotted preset key"),
            ("material.=1", "not a dotted preset key"),
            ("material.alpha=0.5:0:0.1", "greater than STOP"),
            ("material.alpha=0:1:0", "STEP 0 is not > 0"),
            ("material.alpha=0.1,abc", "mixes numbers and words"),
            ("model.constitutive=pmb,,rate", "empty value"),
            ("model.constitutive=pmb,pmb", "pmb appears twice"),
            ("material.alpha=0.1,0.1", "appears twice"),
            ("projectile.velocity_m_s=-5", "is not > 0"),
            ("projectile.velocity_m_s=fast", "is not a number"),
        ] {
            let e = parse_vary(bad).expect_err(bad);
            assert!(e.starts_with("--vary "), "{e}");
            assert!(e.contains(why), "{bad}: {e}");
        }
        let a = parse_vary("material.alpha=0,1").expect("a");
        assert!(check_keys(&[a.clone(), a.clone()]).is_err());
        assert!(check_keys(&[a.clone(), a.clone(), a]).is_err());
        assert!(check_keys(&[]).is_err());
    }

    #[test]
    fn grids_and_labels() {
        let v = parse_vary("projectile.velocity_m_s=60,100").expect("v");
        let k = parse_vary("projectile.penalty_n_m2=2.5e8,2.5e10").expect("k");
        let g = grid(&[v.clone(), k.clone()]);
        assert_eq!(g, [[0, 0], [0, 1], [1, 0], [1, 1]]);
        assert_eq!(
            point_label(&[v.clone(), k], &[1, 0]),
            "v100_penalty_n_m2-2.5e8"
        );
        assert_eq!(point_label(&[v], &[0]), "v060");
        assert_eq!(value_label("material.layup", "[0]6"), "layup-_0_6");
        assert_eq!(value_label("material.alpha", "0.25"), "alpha-0.25");
    }
}
