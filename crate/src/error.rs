//! One error type for everything input can cause. Messages name the file, line and column, or the setting.
use std::fmt;

/// Where in an input file a problem sits (1-based line and column).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// File name as given by the caller (a path, or a label such as "demo").
    pub file: String,
    /// 1-based line number.
    pub line: u64,
    /// 1-based column (field) number, when the problem is in one field.
    pub column: Option<usize>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.column {
            Some(c) => write!(f, "{}:{}:{}", self.file, self.line, c),
            None => write!(f, "{}:{}", self.file, self.line),
        }
    }
}

/// Everything that can go wrong with user input or settings.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// A problem in an input file.
    Parse {
        /// Where.
        at: Location,
        /// What.
        message: String,
    },
    /// A file-level problem with no single position (missing column, empty file).
    File {
        /// File name.
        file: String,
        /// What.
        message: String,
    },
    /// A setting out of range or inconsistent.
    Setting {
        /// Dotted setting name, e.g. `ekf.zupt_velocity_var_m2ps2`.
        name: String,
        /// What.
        message: String,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Parse { at, message } => write!(f, "{at}: {message}"),
            Error::File { file, message } => write!(f, "{file}: {message}"),
            Error::Setting { name, message } => write!(f, "setting `{name}`: {message}"),
        }
    }
}

impl std::error::Error for Error {}

/// Result with the Footpath error.
pub type Result<T> = std::result::Result<T, Error>;

/// Shorthand for a setting error.
pub(crate) fn setting(name: &str, message: impl Into<String>) -> Error {
    Error::Setting {
        name: name.to_string(),
        message: message.into(),
    }
}

/// A JSON syntax or schema error in `file`, at serde_json's line and column; `what` names the kind of file.
pub fn json_error(file: &str, what: &str, e: &serde_json::Error) -> Error {
    Error::Parse {
        at: Location {
            file: file.into(),
            line: e.line() as u64,
            column: Some(e.column()),
        },
        message: format!("{what}: {e}"),
    }
}
