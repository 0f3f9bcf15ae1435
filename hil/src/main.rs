//! `hil`: the command-line front end. All logic lives in the library.

use clap::Parser;

fn main() {
    let cli = hil::cli::Cli::parse();
    if let Err(e) = hil::commands::dispatch(cli) {
        eprintln!("hil: {e}");
        std::process::exit(e.exit_code());
    }
}
