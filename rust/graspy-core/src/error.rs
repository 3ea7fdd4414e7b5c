//! The one error type of the core.
//!
//! Every variant maps to one Python exception class in the binding crate
//! (`GraspyError` > `MeshError` | `HandError` | `InputError`), and the CLI maps those
//! classes to exit status 2. Messages are written to be shown to a user as they are: one line,
//! naming the file (when there is one) and the problem.

use std::path::PathBuf;

/// Convenience alias used throughout the core.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in the core.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be opened or read (missing, a directory, no permission, ...).
    #[error("{}: cannot read file: {reason}", path.display())]
    Io { path: PathBuf, reason: String, cause: IoCause },

    /// The file's extension names no mesh format graspy reads.
    #[error("{}: unknown mesh format '{ext}' (graspy reads .obj, .stl and .ply)", path.display())]
    UnknownFormat { path: PathBuf, ext: String },

    /// The file is not a valid file of its format (garbage, truncated, malformed).
    #[error("{}: not a valid {format} file: {reason}", path.display())]
    Parse { path: PathBuf, format: &'static str, reason: String },

    /// The file parsed, but holds no usable triangles.
    #[error("{}: the mesh is empty: {reason}", path.display())]
    Empty { path: PathBuf, reason: String },

    /// Some coordinates are NaN or infinite.
    #[error("{}: {count} vertex coordinate(s) are NaN or infinite (first at vertex {first})", path.display())]
    NonFinite { path: PathBuf, count: usize, first: usize },

    /// The input holds more than graspy's limits allow (vertices, faces, bytes: `mesh::io::Limits`).
    #[error("{}: too large: {reason}", path.display())]
    TooLarge { path: PathBuf, reason: String },

    /// The mesh encloses no volume (flat, a single sheet, or collapsed), so no mass properties exist.
    #[error("{}: the mesh has zero volume ({reason})", path.display())]
    ZeroVolume { path: PathBuf, reason: String },

    /// A hand description (preset name, TOML or JSON file) is invalid.
    #[error("{source_name}: invalid hand description: {reason}")]
    Hand { source_name: String, reason: String },

    /// A numeric argument is out of range or malformed (NaN density, negative size, ...).
    #[error("{0}")]
    InvalidArgument(String),

    /// The call was stopped early by [`crate::cancel::request`] (Ctrl-C); it has no result.
    #[error("interrupted")]
    Cancelled,
}

impl Error {
    /// Which Python exception family this error belongs to; the binding crate switches on it.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Io { .. }
            | Error::UnknownFormat { .. }
            | Error::Parse { .. }
            | Error::Empty { .. }
            | Error::NonFinite { .. }
            | Error::TooLarge { .. }
            | Error::ZeroVolume { .. } => ErrorKind::Mesh,
            Error::Hand { .. } => ErrorKind::Hand,
            Error::InvalidArgument(_) => ErrorKind::Input,
            Error::Cancelled => ErrorKind::Cancelled,
        }
    }
}

/// Why a file could not be read, where the binding raises a subclass of Python's own
/// `FileNotFoundError` or `PermissionError` for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IoCause {
    NotFound,
    PermissionDenied,
    Other,
}

impl Error {
    /// The cause of an [`Error::Io`]; None for every other error.
    pub fn io_cause(&self) -> Option<IoCause> {
        match self {
            Error::Io { cause, .. } => Some(*cause),
            _ => None,
        }
    }
}

/// Error families, one per Python exception class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    Mesh,
    Hand,
    Input,
    /// Not an error of the input: the binding raises `KeyboardInterrupt`.
    Cancelled,
}

/// Text from a parser (which may quote the input) made fit for a one-line message: each run of
/// whitespace becomes one space and any other control character its escape (`\u{1b}`), so
/// that an input can neither break the line nor send escape sequences to a terminal; and text
/// over [`ONE_LINE_MAX`] characters keeps its start and its end (where parsers put the reason,
/// after the quoted line), so that a 400 KB line of TOML is not echoed whole.
pub fn one_line(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(4 * ONE_LINE_MAX));
    for word in text.split_whitespace() {
        if !out.is_empty() {
            out.push(' ');
        }
        for c in word.chars() {
            if c.is_control() {
                out.extend(c.escape_default());
            } else {
                out.push(c);
            }
        }
    }
    let count = out.chars().count();
    if count <= ONE_LINE_MAX {
        return out;
    }
    let keep = (ONE_LINE_MAX - 5) / 2;
    let head: String = out.chars().take(keep).collect();
    let tail: String = out.chars().skip(count - keep).collect();
    format!("{head} ... {tail}")
}

/// The longest text [`one_line`] passes on whole, in characters.
pub const ONE_LINE_MAX: usize = 400;

/// Rejects NaN, infinite and non-positive values of a named parameter.
pub fn require_positive(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidArgument(format!("{name} must be a positive finite number, got {value}")))
    }
}

/// Options of type `T` (a struct whose every field has a default, with
/// `#[serde(default, deny_unknown_fields)]`) from a JSON-like object of some of its keys, as a
/// caller gives them (a Python dict, a run file's table). An unknown key, a value of the wrong
/// type and anything but an object are errors that name `what` and the key:
/// `"analysis options: 'top_reachable': invalid type: string \"no\", expected a boolean"`.
pub fn options_from_value<T: serde::de::DeserializeOwned>(what: &str, value: serde_json::Value) -> Result<T> {
    let serde_json::Value::Object(map) = value else {
        return Err(Error::InvalidArgument(format!(
            "{what} must be a mapping of option names to values, got {}",
            one_line(&value.to_string())
        )));
    };
    match serde_json::from_value::<T>(serde_json::Value::Object(map.clone())) {
        Ok(options) => Ok(options),
        Err(whole) => {
            // serde names an unknown key but not the key of a value of the wrong type: each key
            // alone finds it (every other field keeps its default).
            for (key, v) in map {
                let one = serde_json::Value::Object([(key.clone(), v)].into_iter().collect());
                if let Err(e) = serde_json::from_value::<T>(one) {
                    return Err(Error::InvalidArgument(one_line(&format!("{what}: '{key}': {e}"))));
                }
            }
            Err(Error::InvalidArgument(one_line(&format!("{what}: {whole}"))))
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn one_line_escapes_what_would_break_a_line_or_drive_a_terminal() {
        assert_eq!(super::one_line("unknown field `a\n\n b`\tat line 1"), "unknown field `a b` at line 1");
        assert_eq!(super::one_line("name \u{1b}[31mred\u{7}"), "name \\u{1b}[31mred\\u{7}");
        let long = super::one_line(&format!("at line 1: {} ^ recursion limit", "[".repeat(100_000)));
        assert!(long.chars().count() <= super::ONE_LINE_MAX);
        assert!(long.starts_with("at line 1: [[[") && long.ends_with("[[[ ^ recursion limit") && long.contains(" ... "), "{long}");
    }
}
