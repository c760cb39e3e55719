//! (De)serialisation helpers for attribute values whose XML text form differs
//! from what serde/quick-xml would produce by default.

use serde::{Deserialize, Deserializer, Serializer};

/// Formats an `f64` so that parsing the text gives back exactly the same value.
///
/// Finite values use Rust's shortest round-trip representation (`{:?}`, which
/// switches to exponent notation for very large or very small magnitudes);
/// non-finite values use the `xs:double` spellings `INF`, `-INF` and `NaN`.
pub fn format_f64(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_string()
    } else if v == f64::INFINITY {
        "INF".to_string()
    } else if v == f64::NEG_INFINITY {
        "-INF".to_string()
    } else {
        let s = format!("{v:?}");
        // "1.0" -> "1" keeps the XML compact; both parse to the same value.
        match s.strip_suffix(".0") {
            Some(stripped) => stripped.to_string(),
            None => s,
        }
    }
}

/// Formats an `f32` like [`format_f64`]: the shortest text that parses back to the same `f32`
/// (`xs:float`).
pub fn format_f32(v: f32) -> String {
    if v.is_nan() {
        "NaN".to_string()
    } else if v == f32::INFINITY {
        "INF".to_string()
    } else if v == f32::NEG_INFINITY {
        "-INF".to_string()
    } else {
        let s = format!("{v:?}");
        match s.strip_suffix(".0") {
            Some(stripped) => stripped.to_string(),
            None => s,
        }
    }
}

/// Parses an `xs:double` lexical value.
pub fn parse_f64(s: &str) -> Result<f64, String> {
    let t = s.trim();
    match t {
        "INF" | "+INF" => Ok(f64::INFINITY),
        "-INF" => Ok(f64::NEG_INFINITY),
        "NaN" => Ok(f64::NAN),
        _ => t
            .parse::<f64>()
            .map_err(|e| format!("invalid xs:double {s:?}: {e}")),
    }
}

pub mod opt_f64 {
    use super::*;

    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(x) => s.serialize_str(&format_f64(*x)),
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        let s = String::deserialize(d)?;
        parse_f64(&s).map(Some).map_err(serde::de::Error::custom)
    }
}

/// `Option<f32>` as an `xs:float` attribute.
pub mod opt_f32 {
    use super::*;

    pub fn serialize<S: Serializer>(v: &Option<f32>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(x) => s.serialize_str(&format_f32(*x)),
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f32>, D::Error> {
        let s = String::deserialize(d)?;
        let t = s.trim();
        match t {
            "INF" | "+INF" => Ok(Some(f32::INFINITY)),
            "-INF" => Ok(Some(f32::NEG_INFINITY)),
            "NaN" => Ok(Some(f32::NAN)),
            _ => t
                .parse::<f32>()
                .map(Some)
                .map_err(|e| serde::de::Error::custom(format!("invalid xs:float {s:?}: {e}"))),
        }
    }
}

/// `Option<Vec<u32>>` as an `xs:list` attribute: `None` = attribute absent,
/// `Some(vec![])` = `""` (empty list).
pub mod opt_u32_list {
    use super::*;

    pub fn serialize<S: Serializer>(v: &Option<Vec<u32>>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(list) => {
                let text: Vec<String> = list.iter().map(|i| i.to_string()).collect();
                s.serialize_str(&text.join(" "))
            }
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<u32>>, D::Error> {
        let s = String::deserialize(d)?;
        s.split_whitespace()
            .map(|t| {
                t.parse::<u32>()
                    .map_err(|e| serde::de::Error::custom(format!("invalid index {t:?}: {e}")))
            })
            .collect::<Result<Vec<u32>, D::Error>>()
            .map(Some)
    }
}

/// `Option<Vec<DependencyKind>>` as an `xs:list` attribute.
pub mod opt_kind_list {
    use super::*;
    use crate::DependencyKind;

    pub fn serialize<S: Serializer>(
        v: &Option<Vec<DependencyKind>>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        match v {
            Some(list) => {
                let text: Vec<&str> = list.iter().map(|k| k.as_str()).collect();
                s.serialize_str(&text.join(" "))
            }
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<Vec<DependencyKind>>, D::Error> {
        let s = String::deserialize(d)?;
        s.split_whitespace()
            .map(|t| {
                DependencyKind::parse(t).ok_or_else(|| {
                    serde::de::Error::custom(format!("invalid dependenciesKind {t:?}"))
                })
            })
            .collect::<Result<Vec<DependencyKind>, D::Error>>()
            .map(Some)
    }
}
