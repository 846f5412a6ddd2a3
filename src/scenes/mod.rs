//! Scenes and protocols: each study of the thesis as library code.
//!
//! A scene is a mesh + model + constraints + loads, built from a small typed
//! description. Every description:
//! - is a plain struct with public fields in SI-free "thesis units" documented
//!   per field, `Default` giving the thesis's default case;
//! - derives `serde::Deserialize` with `#[serde(deny_unknown_fields, default)]`,
//!   so a scene file (TOML, see [`from_toml_str`]) may set any subset of keys
//!   and an unknown key is an error naming it;
//! - has `validate()`, which rejects bad values with a message naming the key,
//!   before any computation.
//!
//! Protocol pieces (indentation, release and classification, transition
//! pipelines, surveys, buckling analyses) are functions over a built scene that
//! return typed reports and take a [`crate::progress::Progress`] sink; drivers
//! (the `dsm` CLI, examples, tests, the C ABI) are a few lines over them.

pub mod cap;
pub mod chapter2;
pub mod cylinder;
pub mod lame;

use serde::de::DeserializeOwned;

use crate::error::{DsmError, Result};

/// Parses a scene description from TOML text; `what` names the source in messages.
///
/// Unknown keys and values of the wrong type are rejected with the key's name
/// (a long offending value is echoed only as a short prefix, [`crate::limits::echo`]);
/// call the description's `validate()` afterwards for range checks.
pub fn from_toml_str<T: DeserializeOwned>(text: &str, what: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| {
        let msg = crate::limits::echo_lines(e.to_string().trim_end());
        DsmError::invalid(format!("{what}: {msg}"))
    })
}

/// Reads and parses a scene description from a TOML file (see [`from_toml_str`]).
pub fn from_toml_file<T: DeserializeOwned>(path: &std::path::Path) -> Result<T> {
    let text =
        std::fs::read_to_string(path).map_err(|e| DsmError::io("read scene file", path, e))?;
    from_toml_str(&text, &path.display().to_string())
}

/// A `validate()` failure: `key` must satisfy `rule`, got `value`.
pub fn bad_value(key: &str, rule: &str, value: impl std::fmt::Display) -> DsmError {
    let value = crate::limits::echo(&value.to_string());
    DsmError::invalid(format!("scene key `{key}` must be {rule} (got {value})"))
}

/// A `validate()` check: `value` must be finite and `> 0`, else [`bad_value`] naming `key`.
pub fn require_positive(key: &str, value: f64) -> Result<()> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(bad_value(key, "a finite number > 0", value))
    }
}
