//! [`ConfigError`] and [`Location`]: what went wrong in a configuration file, and where.

use std::path::PathBuf;

/// A position in a configuration file (1-based line and column).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file, as given by the user.
    pub path: PathBuf,
    /// Line, starting at 1.
    pub line: usize,
    /// Column, starting at 1.
    pub column: usize,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.path.display(), self.line, self.column)
    }
}

/// A configuration problem. Every variant says where it is and what was expected.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error, in the message (not also a `source`, which `{:#}` would print again).
        error: std::io::Error,
    },
    /// The text is not valid TOML.
    #[error("{location}: TOML syntax error: {message}")]
    Syntax {
        /// Where.
        location: Location,
        /// The parser's message.
        message: String,
    },
    /// A key is unknown, missing, of the wrong type or out of range.
    #[error("{location}: `{key}`: {message}")]
    Key {
        /// Where.
        location: Location,
        /// Dotted key path, e.g. `kinematic.sim_time`.
        key: String,
        /// What was expected and what was found.
        message: String,
    },
    /// A stage names a plugin nobody registered.
    #[error("{}: `{}`: unknown plugin \"{}\"; known {} plugins: {}", .0.location, .0.key, .0.name, .0.stage, .0.known.join(", "))]
    UnknownPlugin(Box<UnknownPlugin>),
    /// A file the configuration refers to is missing or unusable.
    #[error("{location}: `{key}`: {message}")]
    File {
        /// Where the reference is.
        location: Location,
        /// Dotted key path.
        key: String,
        /// What is wrong with the file.
        message: String,
    },
}

impl ConfigError {
    /// Where the problem is, when it has a position in a file.
    pub fn location(&self) -> Option<&Location> {
        match self {
            ConfigError::Io { .. } => None,
            ConfigError::Syntax { location, .. }
            | ConfigError::Key { location, .. }
            | ConfigError::File { location, .. } => Some(location),
            ConfigError::UnknownPlugin(u) => Some(&u.location),
        }
    }
}

/// The details of [`ConfigError::UnknownPlugin`].
#[derive(Debug)]
pub struct UnknownPlugin {
    /// Where.
    pub location: Location,
    /// Dotted key path, e.g. `forecaster.plugin`.
    pub key: String,
    /// The stage table.
    pub stage: String,
    /// The name that was asked for.
    pub name: String,
    /// The names that exist.
    pub known: Vec<String>,
}

/// A number as a validation message shows it: as written for ordinary magnitudes, in
/// scientific notation when huge or tiny (`1e300`, not three hundred digits).
pub fn show_value(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod show_value_tests {
    use super::show_value;

    #[test]
    fn huge_and_tiny_numbers_are_short() {
        assert_eq!(show_value(1e300), "1e300");
        assert_eq!(show_value(-1e-300), "-1e-300");
        assert_eq!(show_value(0.5), "0.5");
        assert_eq!(show_value(-1.0), "-1");
        assert_eq!(show_value(0.0), "0");
        assert_eq!(show_value(f64::NAN), "NaN");
        assert_eq!(show_value(f64::INFINITY), "inf");
    }
}
