//! `hil`: the command line over the `hil-engine` and `hil-report` libraries:
//! flags, commands, printing and Ctrl-C. No run logic lives here.

/// `println!` for what a command reports: a closed stdout (`hil run | head
/// -1`) is not an error, and must not turn a finished run into a panic.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($t)*);
    }};
}
pub(crate) use say;

mod cli;
mod cmd;
mod interrupt;
mod progress;

use clap::{CommandFactory, FromArgMatches};

/// This build's source identity (hil/build.rs).
fn source() -> hil_engine::source::Source {
    hil_engine::source::Source {
        version: concat!("hil ", env!("CARGO_PKG_VERSION")).into(),
        git_commit: option_env!("HIL_GIT_COMMIT").map(str::to_string),
        git_dirty: option_env!("HIL_GIT_DIRTY").map(|d| d == "true"),
    }
}

fn main() {
    let src = source();
    // `hil --version` names the build's source too (the binary's one string).
    let version: &'static str = Box::leak(
        src.to_string()
            .trim_start_matches("hil ")
            .to_string()
            .into_boxed_str(),
    );
    hil_engine::source::set(src);
    let matches = cli::Cli::command().version(version).get_matches();
    let cli = cli::Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    interrupt::install();
    if let Err(e) = cli::run(cli) {
        progress::clear();
        eprintln!("hil: {e}");
        std::process::exit(e.exit_code());
    }
}
