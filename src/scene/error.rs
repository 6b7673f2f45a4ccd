//! Why a scene could not be read or is not valid: [`SceneError`], and the constructor of
//! its `Invalid` case that the loader and the validation share.

use super::builtin::built_in_names;

/// Why a scene could not be read or is not valid.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file could not be read.
    #[error("cannot read scene file {path}: {source}")]
    Read {
        /// The file that was asked for.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The text is not valid TOML or does not match the scene schema.
    #[error("invalid scene {origin}: {message}")]
    Parse {
        /// Where the text came from (a path or a built-in name).
        origin: String,
        /// The parser's message, which names the key and line.
        message: String,
    },
    /// A value is outside its valid range.
    #[error("invalid scene value: `{key}` = {value} ({expected})")]
    Invalid {
        /// The key, with its table, e.g. `left.density`.
        key: String,
        /// The value that was given.
        value: String,
        /// The valid range.
        expected: String,
    },
    /// Neither a built-in scene name nor an existing file.
    #[error("unknown scene `{0}`: not a built-in scene ({built_in}) and no such file", built_in = built_in_names())]
    Unknown(String),
}

pub(super) fn invalid(key: &str, value: impl std::fmt::Display, expected: &str) -> SceneError {
    SceneError::Invalid {
        key: key.to_string(),
        value: readable(value.to_string()),
        expected: expected.to_string(),
    }
}

/// A number whose plain form is long (`1e300` has 301 digits) in scientific form.
fn readable(value: String) -> String {
    match value.parse::<f64>() {
        Ok(x) if value.len() > 24 && x.is_finite() => format!("{x:e}"),
        _ => value,
    }
}
