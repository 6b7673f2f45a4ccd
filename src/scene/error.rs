//! Why a scene could not be read or is not valid: [`SceneError`], and the constructor of
//! its `Invalid` case that the loader and the validation share.

use super::builtin::{built_in_names, BUILT_IN};

/// "; did you mean `sod-matched`?" for `sod-mached`, or nothing.
fn scene_hint(name: &str) -> String {
    let names: Vec<&str> = BUILT_IN.iter().map(|(name, _)| *name).collect();
    crate::did_you_mean_text(name, &names)
}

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
    /// A key that is not a scene key, with the keys it was probably meant to be.
    #[error(
        "unknown scene key `{key}` in {origin}{hint} (sph1d keys lists them)",
        hint = super::schema::hint(key)
    )]
    UnknownKey {
        /// The key, with its table.
        key: String,
        /// Where it was given: a scene file, a built-in name, or a `KEY=VALUE`.
        origin: String,
    },
    /// A `KEY=VALUE` that cannot be applied to the scene as it is: a key of another form
    /// of initial state, or a region without its number.
    #[error("`{item}`: {problem}")]
    Override {
        /// The `KEY=VALUE`.
        item: String,
        /// Why, and what to give instead.
        problem: String,
    },
    /// Neither a built-in scene name nor an existing file.
    #[error(
        "unknown scene `{0}`: not a built-in scene and no such file{hint} (the built-in \
         scenes: {built_in})",
        hint = scene_hint(.0),
        built_in = built_in_names()
    )]
    Unknown(String),
}

pub(super) fn invalid(key: &str, value: impl std::fmt::Display, expected: &str) -> SceneError {
    SceneError::Invalid {
        key: key.to_string(),
        value: readable(value.to_string()),
        expected: expected.to_string(),
    }
}

/// A value as given, but a number not a whole one in shortest form ([`crate::Shortest`]):
/// `1e-15`, not `0.000000000000001`, and `1e300`, not 301 digits.
fn readable(value: String) -> String {
    if value.trim().parse::<i128>().is_ok() {
        return value;
    }
    match value.trim().parse::<f64>() {
        Ok(x) => crate::Shortest(x).to_string(),
        Err(_) => value,
    }
}
