//! Prints the [N/N] Pade coefficients of (1 - z^-1)^alpha (eq. 16) as JSON.
//!
//! `cargo run -p controller --example pade -- --alpha 0.5 --order 4`
//! prints `{"a": [...], "b": [...]}` in f64 at full (round-trip) precision.
//! Bad or missing flags print a message to stderr and exit with status 2.

use controller::pade::{pade, MAX_ORDER};
use std::process::ExitCode;

const USAGE: &str = "usage: pade --alpha A --order N   (0 < A < 1, 1 <= N <= 16)";

fn parse(args: &[String]) -> Result<(f64, usize), String> {
    let (mut alpha, mut order) = (None, None);
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        match flag.as_str() {
            "--alpha" => {
                alpha = Some(
                    value
                        .parse::<f64>()
                        .map_err(|_| format!("--alpha: not a number: {value:?}"))?,
                )
            }
            "--order" => {
                order = Some(
                    value
                        .parse::<usize>()
                        .map_err(|_| format!("--order: not a whole number: {value:?}"))?,
                )
            }
            other => return Err(format!("unknown flag {other:?}")),
        }
    }
    Ok((
        alpha.ok_or("missing --alpha")?,
        order.ok_or("missing --order")?,
    ))
}

fn json_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (alpha, order) = match parse(&args) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("pade: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match pade(alpha, order) {
        Ok(t) => {
            println!(
                "{{\"a\": {}, \"b\": {}}}",
                json_list(t.a()),
                json_list(t.b())
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("pade: {e} (orders 1..={MAX_ORDER})\n{USAGE}");
            ExitCode::from(2)
        }
    }
}
