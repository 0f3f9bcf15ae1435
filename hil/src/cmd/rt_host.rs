//! `hil rt-host`: prepare one CPU for real-time runs, or undo it.

use hil_engine::os::rt_host;
use hil_engine::HilError;
use std::path::PathBuf;

/// Flags of `hil rt-host`.
#[derive(Debug, clap::Args, Clone, Default)]
pub struct Args {
    /// The CPU to prepare for the run (`run.cpu`); default: the last online CPU.
    #[arg(long, value_name = "N")]
    pub cpu: Option<usize>,
    /// Make the changes (and write the record that --restore undoes).
    #[arg(long, conflicts_with = "restore")]
    pub apply: bool,
    /// Undo an earlier --apply from its record.
    #[arg(long)]
    pub restore: bool,
    /// Where the unbound kernel workers (a PTY's byte mover) run:
    /// on-cpu (with the run; best on a VM) | off-cpu (bare metal).
    #[arg(long, value_name = "WHERE", default_value = "on-cpu")]
    pub workers: String,
    /// The record of an --apply.
    #[arg(long, value_name = "FILE", default_value = "/run/hil-rt-host.json")]
    pub state: PathBuf,
}

/// `hil rt-host`.
pub fn run(a: &Args) -> Result<(), HilError> {
    if !cfg!(target_os = "linux") {
        return Err(HilError::BadInput(format!(
            "hil rt-host prepares a CPU of a Linux host (kernel threads, the unbound workqueue); this host is {}",
            std::env::consts::OS
        )));
    }
    if a.restore {
        let problems = rt_host::restore(&a.state)?;
        say!("restored the host from {}", a.state.display());
        return report(problems);
    }
    let on_cpu = match a.workers.as_str() {
        "on-cpu" => true,
        "off-cpu" => false,
        w => {
            return Err(HilError::BadInput(format!(
                "--workers {w:?}: expected on-cpu or off-cpu"
            )))
        }
    };
    let online = rt_host::online().map_err(HilError::RunFailed)?;
    let cpu = a.cpu.unwrap_or(*online.last().unwrap_or(&0));
    let p = rt_host::plan(
        cpu,
        &online,
        rt_host::unbound_mask(),
        &rt_host::tasks(),
        on_cpu,
    )
    .map_err(HilError::BadInput)?;
    say!("{}", rt_host::describe(&p).trim_end());
    if !a.apply {
        say!("nothing changed; --apply makes these changes, --restore undoes them");
        return Ok(());
    }
    let problems = rt_host::apply(&p, &a.state)?;
    say!(
        "applied; the values before are in {} (`hil rt-host --restore` puts them back)",
        a.state.display()
    );
    report(problems)
}

fn report(problems: Vec<String>) -> Result<(), HilError> {
    if problems.is_empty() {
        return Ok(());
    }
    Err(HilError::RunFailed(format!(
        "{} change(s) failed (root needed?): {}",
        problems.len(),
        problems.join("; ")
    )))
}
