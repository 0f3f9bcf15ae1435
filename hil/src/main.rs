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

use clap::Parser;

fn main() {
    let cli = cli::Cli::parse();
    interrupt::install();
    if let Err(e) = cli::run(cli) {
        progress::clear();
        eprintln!("hil: {e}");
        std::process::exit(e.exit_code());
    }
}
