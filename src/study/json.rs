//! JSON for numbers that may not be finite: JSON has no NaN or infinity (serde_json writes `null`), so
//! the fields that can hold one say which it stands for and read `null` back as that value.

use serde::Serializer;

/// A finite value as a number, anything else as `null` (what both modules below write).
fn finite_or_null<S: Serializer>(v: f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(v)
    } else {
        s.serialize_none()
    }
}

/// `f64::INFINITY` as `null` (e.g. an open bracket's upper end, the reach ratio with an empty sector).
pub mod infinite_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes a finite value as a number, anything else as `null`.
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        super::finite_or_null(*v, s)
    }

    /// Reads `null` as `f64::INFINITY`.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

/// `f64::NAN` as `null` (e.g. the mean φ of a region without nodes).
pub mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes a finite value as a number, anything else as `null`.
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        super::finite_or_null(*v, s)
    }

    /// Reads `null` as `f64::NAN`.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}
