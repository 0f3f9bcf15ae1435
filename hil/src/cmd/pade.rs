//! `hil pade --alpha A --order N`: the Pade coefficients of (1 - z^-1)^alpha.

use hil_engine::HilError;

/// Flags of `hil pade`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// Fractional order alpha in (0, 1).
    #[arg(long)]
    pub alpha: f64,
    /// Approximant order N (numerator and denominator degree), 1..=8.
    #[arg(long, default_value_t = 4)]
    pub order: usize,
}

/// Prints the coefficients as JSON.
pub fn run(a: &Args) -> Result<(), HilError> {
    let t = controller::pade::pade(a.alpha, a.order)
        .map_err(|e| HilError::BadInput(format!("--alpha/--order: {e}")))?;
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    crate::say!("{{\"a\": [{}], \"b\": [{}]}}", list(t.a()), list(t.b()));
    Ok(())
}
