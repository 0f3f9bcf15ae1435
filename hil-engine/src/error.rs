//! The engine's errors: what is wrong with a configuration
//! ([`ConfigError`]: the key, the value, what is allowed) and what went
//! wrong with a run ([`HilError`], with its exit status).

use std::fmt;
use std::path::PathBuf;

/// What went wrong, sorted by who must act: the user (bad input) or the run.
#[derive(Debug)]
pub enum HilError {
    /// The configuration is wrong: the key, the value, what is allowed (exit status 2).
    Config(ConfigError),
    /// A flag or file the user gave is wrong, or this machine lacks what
    /// the run needs (exit status 2); nothing ran.
    BadInput(String),
    /// The run started and then failed: divergence, transport loss, timeout (exit status 1).
    RunFailed(String),
    /// An I/O error while writing or reading logs (exit status 1).
    Io(String, std::io::Error),
    /// The run went through, but a leg faulted, a command was missing or a
    /// sensor value was out of range, and faults were not expected (exit
    /// status 3); the logs are complete.
    Faulted(String),
    /// Stopped by the user (Ctrl-C; exit status 130); the logs up to there
    /// are complete.
    Stopped(String),
}

impl HilError {
    /// The process exit status for this error: 2 for bad input, 3 for a
    /// faulted run, 130 for a stopped one, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            HilError::BadInput(_) | HilError::Config(_) => 2,
            HilError::RunFailed(_) | HilError::Io(..) => 1,
            HilError::Faulted(_) => 3,
            HilError::Stopped(_) => 130,
        }
    }

    /// Wraps an I/O error with the path or action it concerns.
    pub fn io(what: impl Into<String>, e: std::io::Error) -> Self {
        HilError::Io(what.into(), e)
    }
}

impl fmt::Display for HilError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HilError::BadInput(m) => write!(f, "bad input: {m}"),
            HilError::Config(e) => write!(f, "bad input: {e}"),
            HilError::RunFailed(m) => write!(f, "run failed: {m}"),
            HilError::Io(w, e) => write!(f, "{w}: {e}"),
            HilError::Faulted(m) => write!(f, "run faulted: {m}"),
            HilError::Stopped(m) => write!(f, "stopped: {m}"),
        }
    }
}

impl std::error::Error for HilError {}

impl From<ConfigError> for HilError {
    fn from(e: ConfigError) -> Self {
        HilError::Config(e)
    }
}

/// A configuration the tool cannot run.
#[derive(Debug, Clone, PartialEq)]
pub enum ConfigError {
    /// A config file cannot be read, or is not TOML.
    File {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// An override (`--set SECTION.KEY=VALUE`, `--fault KEY=VALUE`) that is
    /// not one.
    Override {
        /// The flag that gave it.
        flag: String,
        /// The text given.
        text: String,
        /// What is wrong.
        reason: String,
    },
    /// A section given as something other than a table.
    NotASection {
        /// The section.
        section: String,
        /// What was found (a TOML type name).
        found: String,
    },
    /// A `[scenario]` section: a scenario file given as a configuration.
    ScenarioFile,
    /// A section nobody reads.
    UnknownSection {
        /// The section.
        section: String,
        /// The known section closest to it.
        suggestion: Option<String>,
        /// Every known section.
        known: Vec<String>,
    },
    /// A key its section does not have.
    UnknownKey {
        /// The section.
        section: String,
        /// The key.
        key: String,
        /// The known key of the section closest to it.
        suggestion: Option<String>,
        /// Every key of the section.
        known: Vec<String>,
    },
    /// A value its key does not allow.
    Value {
        /// `section.key` (or `section.key[i]`).
        key: String,
        /// The value as given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// Keys that contradict each other, or the run they are for.
    Conflict {
        /// The key to change.
        key: String,
        /// Why.
        reason: String,
    },
}

impl ConfigError {
    /// A value error.
    pub fn value(
        key: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self::Value {
            key: key.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// A conflict.
    pub fn conflict(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Conflict {
            key: key.into(),
            reason: reason.into(),
        }
    }

    /// The `section.key` the error is about, if one key.
    pub fn key(&self) -> Option<String> {
        match self {
            Self::UnknownKey { section, key, .. } => Some(format!("{section}.{key}")),
            Self::Value { key, .. } | Self::Conflict { key, .. } => {
                // `controller.kp[0]` is about `controller.kp`.
                Some(key.split('[').next().unwrap_or(key).to_string())
            }
            _ => None,
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let suggest = |s: &Option<String>| match s {
            Some(s) => format!(" (did you mean {s}?)"),
            None => String::new(),
        };
        match self {
            Self::File { path, reason } => write!(f, "{}: {reason}", path.display()),
            Self::Override { flag, text, reason } => write!(f, "{flag} {text:?}: {reason}"),
            Self::NotASection { section, found } => {
                write!(
                    f,
                    "`{section}` must be a section ([{section}]), found {found}"
                )
            }
            Self::ScenarioFile => f.write_str(
                "a [scenario] section: this is a scenario file; run it with `hil test FILE` (which also checks its expectations); --config takes a configuration without [scenario]",
            ),
            Self::UnknownSection {
                section,
                suggestion,
                known,
            } => write!(
                f,
                "unknown section [{section}]{}; the sections are {}",
                suggest(&suggestion.as_ref().map(|s| format!("[{s}]"))),
                known.join(", ")
            ),
            Self::UnknownKey {
                section,
                key,
                suggestion,
                known,
            } => write!(
                f,
                "{section}.{key}: unknown key{}; the keys of [{section}] are {}",
                suggest(&suggestion.as_ref().map(|s| format!("{section}.{s}"))),
                known.join(", ")
            ),
            Self::Value {
                key,
                value,
                allowed,
            } => write!(f, "{key} = {value}: allowed {allowed}"),
            Self::Conflict { key, reason } => write!(f, "{key}: {reason}"),
        }
    }
}

impl std::error::Error for ConfigError {}

impl From<plant::ConfigError> for ConfigError {
    fn from(e: plant::ConfigError) -> Self {
        use plant::ConfigError as P;
        match e {
            P::UnknownKey { key } => {
                let (section, k) = key.split_once('.').unwrap_or(("", key.as_str()));
                let known: Vec<&str> = plant::config::KEYS
                    .iter()
                    .filter(|p| p.section == section)
                    .map(|p| p.name)
                    .collect();
                Self::UnknownKey {
                    section: section.to_string(),
                    key: k.to_string(),
                    suggestion: crate::spell::closest(k, known.iter().copied()).map(str::to_string),
                    known: known.iter().map(|s| s.to_string()).collect(),
                }
            }
            P::Invalid {
                key,
                value,
                allowed,
            } => Self::Value {
                key,
                value,
                allowed,
            },
            P::UnknownSoil { name, known } => Self::Value {
                key: "plant.soil".into(),
                value: format!("{name:?}"),
                allowed: format!("a soil of Table II or [[soil]]: {}", known.join(", ")),
            },
        }
    }
}
