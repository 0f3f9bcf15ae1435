//! `hil rt-host`: prepares one CPU of this machine for real-time runs, as
//! the host of a HIL rig is prepared, and undoes it.
//!
//! A real-time run pinned to CPU `c` (`run.cpu = c`: the plant's loop and
//! the controller process share it) is disturbed by two kinds of kernel
//! work, measured on this project's 2-vCPU VM (`perf sched timehist`,
//! workqueue trace events):
//! - kernel threads free to run anywhere, `kdamond.0` above all (2-4 ms at
//!   a time). `--apply` lets them run on the other CPUs only.
//! - the unbound workqueue pool, which moves a PTY's bytes
//!   (`flush_to_ldisc`, once per write) and writes the logs back to disk.
//!   On a VM whose idle vCPUs halt, waking another vCPU for each of the
//!   PTY's writes costs 50-100 us, so by default (`--workers on-cpu`) the
//!   pool is put on CPU `c` with the run. On bare metal, where a wake-up is
//!   cheap, `--workers off-cpu` keeps it away from `c`, the usual isolation.
//!
//! Nothing is changed without `--apply`, which first writes what it will
//! change and the values before to a record (`--state`, default
//! `/run/hil-rt-host.json`); `--restore` puts them back and removes it.
//! Per-CPU kernel threads (`ksoftirqd/c`, `kworker/c:*`) cannot move and
//! are left alone; user processes are left alone. It needs root.

use crate::error::HilError;
use crate::os::affinity::{self, Cpus};
use serde_json::{json, Value};
use std::path::Path;

/// The unbound workqueue CPU mask.
pub const UNBOUND_MASK: &str = "/sys/devices/virtual/workqueue/cpumask";

/// `PF_KTHREAD` of `/proc/PID/stat`'s flags: a kernel thread.
const PF_KTHREAD: u64 = 0x0020_0000;
/// `PF_NO_SETAFFINITY`: the kernel manages its CPUs (unbound kworkers).
const PF_NO_SETAFFINITY: u64 = 0x0400_0000;
/// Linux's "no such process" errno.
const ESRCH: i32 = 3;

/// A process or kernel thread as `/proc` shows it.
#[derive(Debug, Clone)]
pub struct Task {
    /// Its pid.
    pub pid: i32,
    /// Its name (`comm`).
    pub name: String,
    /// Its start time [clock ticks since boot]; with the pid it names one
    /// task (pids are reused).
    pub start: u64,
    /// Its `/proc/PID/stat` flags (`PF_*`).
    pub flags: u64,
    /// The CPUs it may run on.
    pub allowed: Cpus,
}

/// One kernel thread to move: its pid, name, CPUs before and after.
#[derive(Debug, Clone, PartialEq)]
pub struct Move {
    /// Its pid.
    pub pid: i32,
    /// Its name.
    pub name: String,
    /// Its start time, checked again before a restore (pids are reused).
    pub start: u64,
    /// The CPUs before.
    pub from: Cpus,
    /// The CPUs after.
    pub to: Cpus,
}

/// What `--apply` changes.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The prepared CPU.
    pub cpu: usize,
    /// The unbound workqueue mask before and after (None: no such file).
    pub unbound: Option<(Cpus, Cpus)>,
    /// The kernel threads moved off `cpu`.
    pub moves: Vec<Move>,
    /// Kernel threads left on `cpu` (per-CPU, or managed by the kernel).
    pub left: usize,
}

/// The plan for `cpu` given the online CPUs, the unbound mask and the tasks.
pub fn plan(
    cpu: usize,
    online: &[usize],
    unbound: Option<Cpus>,
    tasks: &[Task],
    on_cpu: bool,
) -> Result<Plan, String> {
    if !online.contains(&cpu) {
        return Err(format!(
            "--cpu {cpu}: not an online CPU (online: {})",
            affinity::list(online)
        ));
    }
    let others: Cpus = online.iter().copied().filter(|&c| c != cpu).collect();
    if others.is_empty() {
        return Err(format!(
            "--cpu {cpu}: this machine has one CPU; preparing it needs another for the rest of the system"
        ));
    }
    let mut moves = Vec::new();
    let mut left = 0;
    for t in tasks.iter().filter(|t| t.flags & PF_KTHREAD != 0) {
        if !t.allowed.contains(&cpu) {
            continue;
        }
        let to: Cpus = t.allowed.iter().copied().filter(|&c| c != cpu).collect();
        if t.flags & PF_NO_SETAFFINITY != 0 || to.is_empty() {
            left += 1;
            continue;
        }
        moves.push(Move {
            pid: t.pid,
            name: t.name.clone(),
            start: t.start,
            from: t.allowed.clone(),
            to,
        });
    }
    let unbound = unbound.map(|from| (from, if on_cpu { vec![cpu] } else { others.clone() }));
    Ok(Plan {
        cpu,
        unbound,
        moves,
        left,
    })
}

/// Every process of `/proc` (threads of user processes are not listed:
/// only kernel threads are moved, and each is its own process).
pub fn tasks() -> Vec<Task> {
    use crate::os::procfs::{field, Stat};
    crate::os::procfs::pids()
        .into_iter()
        .filter_map(|pid| {
            let pid = i32::try_from(pid).ok()?;
            let st = Stat::read(&pid.to_string())?;
            Some(Task {
                pid,
                start: st.field(field::STARTTIME)?,
                flags: st.field(field::FLAGS)?,
                allowed: affinity::get(pid).ok()?,
                name: st.name,
            })
        })
        .collect()
}

/// The online CPUs (`/sys/devices/system/cpu/online`).
pub fn online() -> Result<Cpus, String> {
    let p = "/sys/devices/system/cpu/online";
    let s = std::fs::read_to_string(p).map_err(|e| format!("reading {p}: {e}"))?;
    affinity::parse_list(&s).map_err(|e| format!("{p}: {e}"))
}

/// The unbound workqueue mask, if this kernel has the file.
pub fn unbound_mask() -> Option<Cpus> {
    affinity::parse_mask(&std::fs::read_to_string(UNBOUND_MASK).ok()?).ok()
}

fn write_unbound(cpus: &[usize]) -> Result<(), String> {
    std::fs::write(UNBOUND_MASK, affinity::format_mask(cpus))
        .map_err(|e| format!("writing {UNBOUND_MASK} = {}: {e}", affinity::list(cpus)))
}

/// The record `--restore` reads.
fn record(p: &Plan) -> Value {
    json!({
        "cpu": p.cpu,
        "unbound_before": p.unbound.as_ref().map(|(f, _)| affinity::list(f)),
        "moved": p.moves.iter().map(|m| json!({
            "pid": m.pid, "name": m.name, "start": m.start, "before": affinity::list(&m.from),
        })).collect::<Vec<_>>(),
    })
}

/// Applies `p`, after writing its record to `state`; the problems met
/// (threads that refused or ended meanwhile are skipped, not fatal).
pub fn apply(p: &Plan, state: &Path) -> Result<Vec<String>, HilError> {
    let text = serde_json::to_string_pretty(&record(p)).unwrap_or_default();
    // create_new: an earlier --apply's record is never overwritten.
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(state)
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::AlreadyExists => HilError::BadInput(format!(
                "{}: an earlier --apply is still in place; run `hil rt-host --restore` first",
                state.display()
            )),
            _ => HilError::io(format!("writing the record {}", state.display()), e),
        })?;
    use std::io::Write as _;
    f.write_all((text + "\n").as_bytes())
        .and_then(|()| f.sync_all())
        .map_err(|e| HilError::io(format!("writing the record {}", state.display()), e))?;
    let mut problems = Vec::new();
    if let Some((_, to)) = &p.unbound {
        if let Err(e) = write_unbound(to) {
            problems.push(e);
        }
    }
    for m in &p.moves {
        if let Err(e) = affinity::set(m.pid, &m.to) {
            // A thread that exited meanwhile (ESRCH) has nothing to move.
            if e.raw_os_error() != Some(ESRCH) {
                problems.push(format!("{} ({}): {e}", m.name, m.pid));
            }
        }
    }
    Ok(problems)
}

/// Undoes the `--apply` recorded in `state`, then removes the record.
pub fn restore(state: &Path) -> Result<Vec<String>, HilError> {
    let text = std::fs::read_to_string(state).map_err(|e| {
        HilError::io(
            format!("reading the record {} (was --apply run?)", state.display()),
            e,
        )
    })?;
    let bad = |what: &str| HilError::BadInput(format!("{}: {what}", state.display()));
    let r: Value = serde_json::from_str(&text).map_err(|e| bad(&format!("not JSON: {e}")))?;
    let cpus_of = |v: &str| match affinity::parse_list(v) {
        Ok(c) if !c.is_empty() => Ok(c),
        Ok(_) => Err(bad(&format!("{v:?}: an empty CPU list"))),
        Err(e) => Err(bad(&e)),
    };
    // Everything is read and checked before anything is changed.
    let unbound = match r["unbound_before"].as_str() {
        Some(before) => Some(cpus_of(before)?),
        None => None,
    };
    let mut moves = Vec::new();
    for m in r["moved"].as_array().map_or(&[][..], |v| v) {
        let (Some(pid), Some(name), Some(start), Some(before)) = (
            m["pid"]
                .as_i64()
                .and_then(|p| i32::try_from(p).ok())
                .filter(|&p| p > 0),
            m["name"].as_str(),
            m["start"].as_u64(),
            m["before"].as_str(),
        ) else {
            return Err(bad(&format!(
                "a moved entry without a positive pid, name, start, before: {m}"
            )));
        };
        moves.push((pid, name.to_string(), start, cpus_of(before)?));
    }
    let mut problems = Vec::new();
    if let Some(cpus) = unbound {
        if let Err(e) = write_unbound(&cpus) {
            problems.push(e);
        }
    }
    let now: Vec<Task> = tasks();
    for (pid, name, start, cpus) in moves {
        // Ended meanwhile: its pid is gone or another task's now.
        if !now.iter().any(|t| t.pid == pid && t.start == start) {
            continue;
        }
        if let Err(e) = affinity::set(pid, &cpus) {
            problems.push(format!("{name} ({pid}): {e}"));
        }
    }
    if !problems.is_empty() {
        // Kept, so that --restore can be tried again (as root, say).
        problems.push(format!("the record {} is kept", state.display()));
        return Ok(problems);
    }
    std::fs::remove_file(state)
        .map_err(|e| HilError::io(format!("removing {}", state.display()), e))?;
    Ok(problems)
}

/// A readable account of `p`.
pub fn describe(p: &Plan) -> String {
    let mut s = format!("CPU {} for real-time runs (run.cpu = {}):\n", p.cpu, p.cpu);
    match &p.unbound {
        Some((f, t)) => {
            s += &format!(
                "  unbound kernel workers, all their work (a PTY's bytes, log writeback, ...) ({UNBOUND_MASK}): CPUs {} -> {}\n",
                affinity::list(f),
                affinity::list(t)
            )
        }
        None => s += &format!("  unbound kernel workers: {UNBOUND_MASK} absent, left alone\n"),
    }
    s += &format!(
        "  kernel threads moved off CPU {}: {}",
        p.cpu,
        p.moves.len()
    );
    let names: Vec<&str> = p.moves.iter().map(|m| m.name.as_str()).collect();
    if !names.is_empty() {
        s += &format!(" ({})", names.join(", "));
    }
    s += &format!(
        "\n  kernel threads that stay (per-CPU or kernel-managed): {}\n",
        p.left
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(pid: i32, name: &str, flags: u64, allowed: &[usize]) -> Task {
        Task {
            pid,
            name: name.into(),
            start: 100 + pid as u64,
            flags,
            allowed: allowed.to_vec(),
        }
    }

    #[test]
    fn only_movable_kernel_threads_move() {
        let tasks = [
            task(349, "kdamond.0", PF_KTHREAD, &[0, 1]),
            task(24, "ksoftirqd/1", PF_KTHREAD, &[1]),
            task(40, "kworker/u8:1", PF_KTHREAD | PF_NO_SETAFFINITY, &[0, 1]),
            task(900, "bash", 0, &[0, 1]),
            task(14, "ksoftirqd/0", PF_KTHREAD, &[0]),
        ];
        let p = plan(1, &[0, 1], Some(vec![0, 1]), &tasks, true).unwrap();
        assert_eq!(
            p.moves,
            vec![Move {
                pid: 349,
                name: "kdamond.0".into(),
                start: 449,
                from: vec![0, 1],
                to: vec![0],
            }]
        );
        assert_eq!(p.left, 2);
        assert_eq!(p.unbound, Some((vec![0, 1], vec![1])));
        let off = plan(1, &[0, 1], Some(vec![0, 1]), &tasks, false).unwrap();
        assert_eq!(off.unbound, Some((vec![0, 1], vec![0])));
        assert!(describe(&p).contains("kdamond.0"));
    }

    #[test]
    fn a_cpu_that_is_not_there_or_alone_is_refused() {
        let e = plan(3, &[0, 1], None, &[], true).unwrap_err();
        assert!(e.contains("not an online CPU (online: 0-1)"), "{e}");
        let e = plan(0, &[0], None, &[], true).unwrap_err();
        assert!(e.contains("one CPU"), "{e}");
    }

    #[test]
    fn a_second_apply_and_a_bad_record_are_refused() {
        let dir = std::env::temp_dir().join(format!("hil-rt-host-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let state = dir.join("state.json");
        std::fs::write(&state, "{}").unwrap();
        let p = plan(1, &[0, 1], None, &[], true).unwrap();
        let e = apply(&p, &state).unwrap_err().to_string();
        assert!(e.contains("still in place"), "{e}");
        std::fs::write(&state, "not json").unwrap();
        let e = restore(&state).unwrap_err().to_string();
        assert!(e.contains("not JSON"), "{e}");
        let e = restore(&dir.join("none.json")).unwrap_err().to_string();
        assert!(e.contains("was --apply run?"), "{e}");
        // Hand-edited records are refused before anything is changed.
        for (text, want) in [
            (r#"{"unbound_before": ""}"#, "an empty CPU list"),
            (r#"{"unbound_before": "x"}"#, "not a CPU list"),
            (
                r#"{"moved": [{"pid": 0, "name": "a", "start": 1, "before": "0"}]}"#,
                "positive pid",
            ),
            (
                r#"{"moved": [{"pid": 2, "name": "a", "before": "0"}]}"#,
                "start",
            ),
        ] {
            std::fs::write(&state, text).unwrap();
            let e = restore(&state).unwrap_err().to_string();
            assert!(e.contains(want), "{text}: {e}");
            assert!(state.exists(), "{text}: the record is kept");
        }
        // A moved task that ended is skipped: no task started at the last
        // clock tick there is.
        std::fs::write(
            &state,
            r#"{"moved": [{"pid": 1, "name": "init", "start": 18446744073709551615, "before": "0"}]}"#,
        )
        .unwrap();
        assert!(restore(&state).unwrap().is_empty());
        assert!(!state.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_empty_plan_applies_and_restores_through_its_record() {
        // No unbound mask and no threads: only the record is written and read.
        let dir = std::env::temp_dir().join(format!("hil-rt-host-e-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let state = dir.join("state.json");
        let p = plan(1, &[0, 1], None, &[], true).unwrap();
        assert!(apply(&p, &state).unwrap().is_empty());
        let r: Value = serde_json::from_str(&std::fs::read_to_string(&state).unwrap()).unwrap();
        assert_eq!(r["cpu"], 1);
        assert!(restore(&state).unwrap().is_empty());
        assert!(!state.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
