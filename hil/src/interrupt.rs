//! Ctrl-C (SIGINT, SIGTERM): a flag the run and sweep loops read at every
//! tick or point; they stop there with complete logs.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

fn cell() -> &'static Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| Arc::new(AtomicBool::new(false)))
}

/// Installs the handler (once; a failure leaves the default, which ends
/// the process at once).
pub fn install() {
    let flag = cell().clone();
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
}

/// The flag the handler sets.
pub fn flag() -> Arc<AtomicBool> {
    cell().clone()
}
