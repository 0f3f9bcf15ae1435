//! Progress bars on stderr (indicatif) for runs and sweeps, fed by the
//! libraries' progress callbacks.

use hil_engine::run::Progress;
use indicatif::{ProgressBar, ProgressStyle};
use std::sync::{Arc, Mutex};

static BAR: Mutex<Option<ProgressBar>> = Mutex::new(None);

fn start(template: &str) -> ProgressBar {
    let bar = ProgressBar::new(0);
    if let Ok(style) = ProgressStyle::with_template(template) {
        bar.set_style(style.progress_chars("=> "));
    }
    if let Ok(mut b) = BAR.lock() {
        *b = Some(bar.clone());
    }
    bar
}

/// A bar over a run's ticks.
pub fn ticks() -> Progress {
    let bar = start("{spinner} walking [{bar:40}] {pos}/{len} ticks, {elapsed} (eta {eta})");
    Arc::new(move |done, total| {
        bar.set_length(u64::from(total));
        bar.set_position(u64::from(done));
    })
}

/// A bar over a sweep's points.
pub fn points() -> hil_report::sweep::exec::Progress {
    let bar = start("{spinner} sweep [{bar:40}] {pos}/{len} points, {elapsed} (eta {eta})");
    Arc::new(move |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
}

/// Removes the bar (before a command prints its results).
pub fn clear() {
    if let Ok(mut b) = BAR.lock() {
        if let Some(bar) = b.take() {
            bar.finish_and_clear();
        }
    }
}
