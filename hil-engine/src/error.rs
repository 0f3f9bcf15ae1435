//! The one error type of the host program, and its exit status.

use std::fmt;

/// What went wrong, sorted by who must act: the user (bad input) or the run.
#[derive(Debug)]
pub enum HilError {
    /// A flag, config key or file the user gave is wrong (exit status 2).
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
            HilError::BadInput(_) => 2,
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
            HilError::RunFailed(m) => write!(f, "run failed: {m}"),
            HilError::Io(w, e) => write!(f, "{w}: {e}"),
        }
    }
}

impl std::error::Error for HilError {}
