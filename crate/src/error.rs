//! One error type for everything input can cause. Each variant says which input was wrong (a place in a file,
//! a file, a setting's path, a sample, a command-line flag) and the message says what was found and what was
//! expected. The CLI, the page and the wasm API all show its `Display`.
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
    /// A sample handed to the tracker in memory (the streaming API, or samples from arrays).
    Sample {
        /// 0-based index of the sample.
        index: usize,
        /// Its time, s, when that is a number.
        time_s: Option<f64>,
        /// The value that is wrong: `time_s`, `accel_in_body_mps2`, `gyro_in_body_radps` or `toe_heel_m`.
        field: String,
        /// What.
        message: String,
    },
    /// A command-line flag.
    Flag {
        /// The flag, e.g. `--start`.
        flag: String,
        /// What.
        message: String,
    },
    /// The filter's estimate stopped being a number: the data do not fit the settings (often a unit).
    Diverged {
        /// 0-based index of the first sample whose estimate is not finite.
        index: usize,
        /// Its time, s.
        time_s: f64,
    },
}

impl Error {
    /// The input the error is about, as the message starts: `file:line:column`, `file`, `setting name`,
    /// `sample 5`, `--flag`, or `the filter`.
    pub fn input(&self) -> String {
        match self {
            Error::Parse { at, .. } => at.to_string(),
            Error::File { file, .. } => file.clone(),
            Error::Setting { name, .. } => format!("setting `{name}`"),
            Error::Sample { index, .. } => format!("sample {index}"),
            Error::Flag { flag, .. } => flag.clone(),
            Error::Diverged { .. } => "the filter".into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Parse { at, message } => write!(f, "{at}: {message}"),
            Error::File { file, message } => write!(f, "{file}: {message}"),
            Error::Setting { name, message } => write!(f, "setting `{name}`: {message}"),
            Error::Sample {
                index,
                time_s,
                field,
                message,
            } => match time_s {
                Some(t) => write!(f, "sample {index} (t = {t} s), `{field}`: {message}"),
                None => write!(f, "sample {index}, `{field}`: {message}"),
            },
            Error::Flag { flag, message } => write!(f, "{flag}: {message}"),
            Error::Diverged { index, time_s } => write!(
                f,
                "the filter diverged at sample {index} (t = {time_s} s); check the units of the data"
            ),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_error_names_its_input_first() {
        let errors = [
            Error::Parse {
                at: Location {
                    file: "walk.csv".into(),
                    line: 3,
                    column: Some(2),
                },
                message: "bad".into(),
            },
            Error::File {
                file: "walk.csv".into(),
                message: "empty".into(),
            },
            setting("ekf.max_dt_s", "must be positive"),
            Error::Sample {
                index: 5,
                time_s: Some(0.025),
                field: "gyro_in_body_radps".into(),
                message: "not a finite number".into(),
            },
            Error::Flag {
                flag: "--start".into(),
                message: "expected x_m,y_m,heading_deg".into(),
            },
            Error::Diverged {
                index: 7,
                time_s: 0.5,
            },
        ];
        let want = [
            "walk.csv:3:2: bad",
            "walk.csv: empty",
            "setting `ekf.max_dt_s`: must be positive",
            "sample 5 (t = 0.025 s), `gyro_in_body_radps`: not a finite number",
            "--start: expected x_m,y_m,heading_deg",
            "the filter diverged at sample 7 (t = 0.5 s); check the units of the data",
        ];
        for (e, w) in errors.iter().zip(want) {
            assert_eq!(e.to_string(), w);
            assert!(w.starts_with(&e.input()), "{w} / {}", e.input());
        }
    }
}
