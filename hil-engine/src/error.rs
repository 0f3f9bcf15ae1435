//! The one error type of the host program, and its exit status.

use std::fmt;

/// What went wrong, sorted by who must act: the user (bad input) or the run.
#[derive(Debug)]
pub enum HilError {
    /// The configuration is wrong: the key, the value, what is allowed (exit status 2).
    Config(crate::config::ConfigError),
    /// A flag or file the user gave is wrong, or this machine lacks what
    /// the run needs (exit status 2); nothing ran.
    BadInput(String),
    /// The run started and then failed: divergence, transport loss, timeout (exit status 1).
    RunFailed(String),
    /// An I/O error while writing or reading logs (exit status 1).
    Io(String, std::io::Error),
}

impl HilError {
    /// The process exit status for this error: 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            HilError::BadInput(_) | HilError::Config(_) => 2,
            HilError::RunFailed(_) | HilError::Io(..) => 1,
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
        }
    }
}

impl std::error::Error for HilError {}

impl From<crate::config::ConfigError> for HilError {
    fn from(e: crate::config::ConfigError) -> Self {
        HilError::Config(e)
    }
}
