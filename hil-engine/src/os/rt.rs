//! Real-time scheduling for `run.mode = "realtime"`: with `run.rt_priority`
//! set (1-99; 0, the default, keeps normal scheduling) the plant's loop
//! thread and the main thread of the `hil controller` process ask Linux for
//! `SCHED_FIFO`, as a HIL rig on a PREEMPT_RT host with isolated cores
//! would. A FIFO thread is not preempted by ordinary processes. It is off by
//! default because on this project's 2-core VM it did not help, and it needs
//! `run.wait = "sleep"` (the config refuses it with spinning): two FIFO
//! threads that spin starve the normal-priority kernel worker that moves a
//! PTY's bytes and run into the kernel's real-time throttling
//! (`/proc/sys/kernel/sched_rt_runtime_us`, 95 %), which stalls them for
//! milliseconds. Without the privilege (CAP_SYS_NICE or an rtprio limit) the
//! run goes on at normal priority and says so on stderr; the plant's
//! scheduling is in `summary.json` (`realtime.scheduling`), the controller
//! process's in its `controller.log`.
//!
//! Also here: `run.cpu` ([`Pin`]: the loop and the controller process on
//! one CPU, best one prepared by `hil rt-host`), `run.nice` ([`Nice`]), and
//! what the rest of the machine did meanwhile ([`MachineLoad`]).

use serde_json::{json, Value};

/// The scheduling the calling thread ended up with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Sched {
    /// `SCHED_FIFO` at this priority.
    Fifo(i32),
    /// Normal scheduling, and why (not asked for, or refused).
    Normal(String),
}

impl Sched {
    /// The summary's `realtime.scheduling` object.
    pub fn json(&self) -> Value {
        match self {
            Sched::Fifo(p) => json!({"policy": "SCHED_FIFO", "priority": p}),
            Sched::Normal(why) => json!({"policy": "SCHED_OTHER", "reason": why}),
        }
    }
}

/// Asks for `SCHED_FIFO` at `priority` for the calling thread (0: don't ask).
pub fn request_fifo(priority: u8) -> Sched {
    if priority == 0 {
        return Sched::Normal("run.rt_priority = 0".into());
    }
    match sys::set_fifo(i32::from(priority)) {
        Ok(()) => Sched::Fifo(i32::from(priority)),
        Err(e) => Sched::Normal(format!("SCHED_FIFO {priority} refused: {e}")),
    }
}

/// Returns the calling thread to normal scheduling (`SCHED_OTHER`; after
/// the loop: the summary and plots need no priority). A failure leaves the
/// policy as it was, which is harmless here.
pub fn leave() {
    let _ = sys::set_normal();
}

/// Returns the thread to normal scheduling when dropped, if it got FIFO.
pub struct Restore(bool);

impl Restore {
    /// A guard for the scheduling `s` just entered.
    pub fn after(s: &Sched) -> Self {
        Self(matches!(s, Sched::Fifo(_)))
    }
}

impl Drop for Restore {
    fn drop(&mut self) {
        if self.0 {
            leave();
        }
    }
}

/// Requests FIFO scheduling (`priority` 0: normal scheduling, not asked).
pub fn enter(priority: u8) -> Sched {
    request_fifo(priority)
}

impl Sched {
    /// What to tell the user when FIFO was asked for and refused.
    pub fn refusal(&self, asked: u8) -> Option<String> {
        match self {
            Sched::Normal(why) if asked > 0 => Some(format!(
                "{why}; running at normal priority (deadline misses likely on a busy machine; grant CAP_SYS_NICE or an rtprio limit, or set run.rt_priority = 0 to silence this)"
            )),
            _ => None,
        }
    }
}

/// Pins the calling thread to `run.cpu` for the loop and lets it run where
/// it could before when dropped (threads started after the loop, such as
/// the plot pool, must not inherit the pin).
pub struct Pin(Option<Vec<usize>>);

impl Pin {
    /// Pins to `cpu` (None: leaves the thread as it is); the error names
    /// `run.cpu` and the CPUs this process may use.
    pub fn to(cpu: Option<usize>) -> Result<Self, crate::HilError> {
        let Some(cpu) = cpu else {
            return Ok(Self(None));
        };
        let before = crate::os::affinity::get(0).ok();
        crate::os::affinity::pin_current(cpu)
            .map_err(|e| crate::HilError::BadInput(format!("run.cpu = {cpu}: {e}")))?;
        Ok(Self(before))
    }

    /// The summary's `realtime.cpu` object: the pinned CPU (null: not
    /// pinned) and where the unbound kernel workers may run (`hil rt-host`),
    /// read now (call it when the loop starts).
    pub fn json(cpu: Option<usize>) -> Value {
        json!({
            "pinned": cpu,
            "unbound_workers": crate::os::rt_host::unbound_mask().map(|c| crate::os::affinity::list(&c)),
        })
    }
}

impl Drop for Pin {
    fn drop(&mut self) {
        if let Some(before) = &self.0 {
            // A failure leaves the thread pinned, which only slows the
            // plots afterwards.
            let _ = crate::os::affinity::set(0, before);
        }
    }
}

/// Sets the calling thread's nice value for the loop (`run.nice`) and puts
/// the old one back when dropped. On Linux, `setpriority(PRIO_PROCESS, 0)`
/// sets the calling thread's own value.
pub struct Nice(Option<i32>);

impl Nice {
    /// Sets nice `n` (0 with the default 0: nothing is changed); the error
    /// names `run.nice` (a negative value needs CAP_SYS_NICE).
    pub fn set(n: i8) -> Result<Self, crate::HilError> {
        if n == 0 {
            return Ok(Self(None));
        }
        // The value before, from `/proc/thread-self/stat` (getpriority's
        // -1 is ambiguous without errno).
        let before = crate::os::procfs::Stat::read("thread-self")
            .and_then(|st| st.field(crate::os::procfs::field::NICE));
        if let Err(e) = sys::set_nice(i32::from(n)) {
            let why = match e.kind() {
                std::io::ErrorKind::PermissionDenied => {
                    " (a value below the current one needs CAP_SYS_NICE or an RLIMIT_NICE)"
                }
                _ => "",
            };
            return Err(crate::HilError::BadInput(format!(
                "run.nice = {n}: refused: {e}{why}"
            )));
        }
        // Unknown before (no /proc): back to 0, the default, afterwards.
        Ok(Self(Some(before.unwrap_or(0))))
    }
}

impl Drop for Nice {
    fn drop(&mut self) {
        if let Some(before) = self.0 {
            // Raising the value back may be refused without privilege; the
            // thread then stays nicer, harmless.
            let _ = sys::set_nice(before);
        }
    }
}

/// Now on `CLOCK_MONOTONIC` [s] (the clock of `Instant` and of kernel
/// traces taken with `perf ... -k CLOCK_MONOTONIC`; off Linux, seconds
/// since this process first asked).
pub fn monotonic_s() -> f64 {
    sys::monotonic_s()
}

/// What the rest of the machine did to a real-time run: time the hypervisor
/// took from this VM's CPUs (`steal` in `/proc/stat`), the load average when
/// the run started, and the CPU time other processes and kernel threads used
/// meanwhile (on this project's VM, `kdamond.0` takes 2-4 ms at a time). A
/// stall no process of the run could prevent shows up here.
#[derive(Debug, Clone)]
pub struct MachineLoad {
    steal_ticks: Option<u64>,
    load_1m: Option<f64>,
    others: Vec<Proc>,
}

/// A process's CPU time so far: pid, start time [clock ticks since boot]
/// (with the pid, it names one process: pids are reused), name, user +
/// system time [clock ticks].
#[derive(Debug, Clone)]
struct Proc {
    pid: u32,
    start: u64,
    name: String,
    ticks: u64,
}

/// Processes listed in `realtime.machine.other_cpu_ms` (the busiest).
const OTHERS_LISTED: usize = 5;

impl MachineLoad {
    /// Reads the counters at the start of a run (empty off Linux).
    pub fn start() -> Self {
        Self {
            steal_ticks: steal_ticks(),
            load_1m: std::fs::read_to_string("/proc/loadavg")
                .ok()
                .and_then(|s| s.split_whitespace().next()?.parse().ok()),
            others: other_cpu_ticks(),
        }
    }

    /// The summary's `realtime.machine` object: steal over the run [ms], the
    /// 1-minute load average at its start, and the CPU time [ms] of the
    /// busiest other processes during the run (null where unknown).
    pub fn json(&self) -> Value {
        let hz = sys::clock_ticks_per_s();
        let ms = |ticks: u64| hz.map(|hz| ticks as f64 * 1e3 / hz);
        let steal_ms = match (self.steal_ticks, steal_ticks()) {
            (Some(a), Some(b)) => ms(b.saturating_sub(a)),
            _ => None,
        };
        // By pid and start time, not name: a kernel worker's name carries
        // the work it does at the moment.
        let mut used: Vec<(String, u64)> = other_cpu_ticks()
            .into_iter()
            .filter_map(|p| {
                let before = self
                    .others
                    .iter()
                    .find(|o| o.pid == p.pid && o.start == p.start);
                let d = p.ticks.saturating_sub(before.map_or(0, |o| o.ticks));
                (d > 0).then(|| (format!("{} ({})", p.name, p.pid), d))
            })
            .collect();
        used.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        let others: serde_json::Map<String, Value> = used
            .into_iter()
            .take(OTHERS_LISTED)
            .map(|(n, d)| (n, json!(ms(d))))
            .collect();
        json!({
            "steal_ms": steal_ms,
            "load_1m_at_start": self.load_1m,
            "other_cpu_ms": others,
        })
    }
}

/// The CPU time of every process but this one and its children (the run's
/// own controller process), from `/proc`.
fn other_cpu_ticks() -> Vec<Proc> {
    use crate::os::procfs::{field, Stat};
    let me = std::process::id();
    crate::os::procfs::pids()
        .into_iter()
        .filter_map(|pid| {
            let st = Stat::read(&pid.to_string())?;
            let ppid: u32 = st.field(field::PPID)?;
            if pid == me || ppid == me {
                return None;
            }
            Some(Proc {
                pid,
                start: st.field(field::STARTTIME)?,
                ticks: st.field::<u64>(field::UTIME)? + st.field::<u64>(field::STIME)?,
                name: st.name,
            })
        })
        .collect()
}

/// The `steal` column of the `cpu` line of `/proc/stat` [clock ticks].
fn steal_ticks() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let cpu = stat.lines().next()?.strip_prefix("cpu ")?;
    cpu.split_whitespace().nth(7)?.parse().ok()
}

/// The operating system's side: Linux calls here, a clear refusal elsewhere.
#[cfg(target_os = "linux")]
mod sys {
    /// Sets the calling thread's policy and priority (`pthread_setschedparam`,
    /// which glibc and musl both implement; musl's `sched_setscheduler` is a
    /// stub that always fails).
    fn set_policy(policy: libc::c_int, priority: libc::c_int) -> std::io::Result<()> {
        // SAFETY: `sched_param` is a plain C struct of integers (on musl also
        // `timespec`s, likewise integers): the all-zero bytes are a valid value.
        let mut param: libc::sched_param = unsafe { std::mem::zeroed() };
        param.sched_priority = priority;
        // SAFETY: `pthread_self()` is always a valid handle of the calling
        // thread; the pointer points to a live, initialised local for the whole
        // call, which only reads it. No other memory of this process is touched,
        // so no Rust invariant can break.
        let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), policy, &param) };
        match rc {
            0 => Ok(()),
            e => Err(std::io::Error::from_raw_os_error(e)),
        }
    }

    pub(super) fn set_fifo(priority: i32) -> std::io::Result<()> {
        set_policy(libc::SCHED_FIFO, priority)
    }

    pub(super) fn set_normal() -> std::io::Result<()> {
        set_policy(libc::SCHED_OTHER, 0)
    }

    /// The calling thread's nice value (on Linux `setpriority(PRIO_PROCESS,
    /// 0)` sets the calling thread's own value).
    pub(super) fn set_nice(n: i32) -> std::io::Result<()> {
        // SAFETY: sound: setpriority takes three integers and no pointers.
        let rc = unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, n) };
        match rc {
            0 => Ok(()),
            _ => Err(std::io::Error::last_os_error()),
        }
    }

    pub(super) fn monotonic_s() -> f64 {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: the pointer is to a live local timespec that clock_gettime
        // only writes; CLOCK_MONOTONIC is always available on Linux.
        unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
        ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
    }

    /// The kernel's clock tick of `/proc` times [1/s].
    pub(super) fn clock_ticks_per_s() -> Option<f64> {
        // SAFETY: sound: sysconf only reads a constant of the C library; it
        // takes no pointers and has no preconditions.
        let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
        (hz > 0).then_some(hz as f64)
    }
}

#[cfg(not(target_os = "linux"))]
mod sys {
    fn unsupported(what: &str) -> std::io::Error {
        std::io::Error::new(
            std::io::ErrorKind::Unsupported,
            format!("{what} needs Linux (this host is {})", std::env::consts::OS),
        )
    }

    pub(super) fn set_fifo(_priority: i32) -> std::io::Result<()> {
        Err(unsupported("SCHED_FIFO"))
    }

    pub(super) fn set_normal() -> std::io::Result<()> {
        Ok(())
    }

    pub(super) fn set_nice(_n: i32) -> std::io::Result<()> {
        Err(unsupported("run.nice"))
    }

    pub(super) fn monotonic_s() -> f64 {
        static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
        START
            .get_or_init(std::time::Instant::now)
            .elapsed()
            .as_secs_f64()
    }

    pub(super) fn clock_ticks_per_s() -> Option<f64> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn priority_zero_does_not_ask() {
        assert_eq!(request_fifo(0), Sched::Normal("run.rt_priority = 0".into()));
    }

    #[test]
    fn a_request_is_granted_or_refused_with_the_reason() {
        // On a thread of its own, so the test harness keeps normal scheduling.
        let s = std::thread::spawn(|| request_fifo(10)).join().unwrap();
        match &s {
            Sched::Fifo(p) => assert_eq!(*p, 10),
            Sched::Normal(why) => assert!(why.contains("refused"), "{why}"),
        }
        assert!(s.json()["policy"].is_string());
    }

    #[test]
    fn nice_is_set_for_the_loop_and_a_bad_value_names_the_key() {
        let nice = || {
            let st = crate::os::procfs::Stat::read("thread-self").unwrap();
            st.field::<i32>(crate::os::procfs::field::NICE).unwrap()
        };
        std::thread::spawn(move || {
            // 19, the highest: any process may raise its own value to it.
            let before = nice();
            {
                let _n = Nice::set(19).unwrap();
                assert_eq!(nice(), 19);
            }
            // Back down only with privilege (CI runs as root).
            assert!(nice() == before || nice() == 19, "{}", nice());
            let e = Nice::set(-20).map(|_| ()).map_err(|e| e.to_string());
            if let Err(e) = e {
                assert!(e.contains("run.nice = -20"), "{e}");
            }
        })
        .join()
        .unwrap();
    }

    #[test]
    fn machine_load_reads_steal_and_load_on_linux() {
        let m = MachineLoad::start();
        let j = m.json();
        if cfg!(target_os = "linux") {
            assert!(j["steal_ms"].as_f64().is_some_and(|v| v >= 0.0), "{j}");
            assert!(
                j["load_1m_at_start"].as_f64().is_some_and(|v| v >= 0.0),
                "{j}"
            );
        }
    }
}
