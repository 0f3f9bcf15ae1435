//! The source identity of the program writing a run's files: its version,
//! and the git commit and dirty flag of the checkout it was built from (set
//! by the program at start from what its build found; `hil` does).

use serde::{Deserialize, Serialize};
use std::fmt;
use std::sync::OnceLock;

/// Which sources built the program.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Source {
    /// The program and its crate version (`hil 0.1.0`).
    pub version: String,
    /// The git commit it was built from; `None` when not built from a checkout.
    pub git_commit: Option<String>,
    /// Tracked files differed from that commit when it was built.
    pub git_dirty: Option<bool>,
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.version)?;
        match (&self.git_commit, self.git_dirty) {
            (Some(c), Some(true)) => write!(f, " (git {c}, with uncommitted changes)"),
            (Some(c), _) => write!(f, " (git {c})"),
            (None, _) => f.write_str(" (not built from a git checkout)"),
        }
    }
}

static SOURCE: OnceLock<Source> = OnceLock::new();

/// Sets the identity for this process (the first call wins).
pub fn set(s: Source) {
    let _ = SOURCE.set(s);
}

/// The identity set by [`set`], or this library's crate version alone.
pub fn get() -> &'static Source {
    SOURCE.get_or_init(|| Source {
        version: concat!("hil-engine ", env!("CARGO_PKG_VERSION")).into(),
        git_commit: None,
        git_dirty: None,
    })
}
