//! Real-time scheduling for `run.mode = "realtime"`: with `run.rt_priority`
//! set (1-99; 0, the default, keeps normal scheduling) the plant's loop
//! thread and the `hil controller` process ask Linux for `SCHED_FIFO`, as a
//! HIL rig on a PREEMPT_RT host with isolated cores would. A FIFO thread is
//! not preempted by ordinary processes. It is off by default because on this
//! project's 2-core VM it did not help: the stalls that cause deadline misses
//! there come from the hypervisor, and two FIFO threads that spin
//! (`run.wait = "spin"`) run into the kernel's real-time throttling
//! (`/proc/sys/kernel/sched_rt_runtime_us`, 95 %), which stalls them for
//! milliseconds (README, measured figures). Without the privilege
//! (CAP_SYS_NICE or an rtprio limit) the run goes on at normal priority and
//! says so on stderr and in `summary.json`.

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
    let param = libc::sched_param {
        sched_priority: i32::from(priority),
    };
    // SAFETY: `sched_setscheduler` reads one `sched_param` through the
    // pointer, which points to a live, initialised local for the whole
    // call; pid 0 names the calling thread. It touches no other memory of
    // this process, so it cannot break any Rust invariant.
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Sched::Fifo(i32::from(priority))
    } else {
        let e = std::io::Error::last_os_error();
        Sched::Normal(format!("SCHED_FIFO {priority} refused: {e}"))
    }
}

/// Returns the calling thread to normal scheduling (after the loop: the
/// summary and plots need no priority).
pub fn leave() {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: as in `request_fifo`: one read of a live local through the
    // pointer, pid 0 is the calling thread. A failure leaves the policy as
    // it was, which is harmless here.
    let _ = unsafe { libc::sched_setscheduler(0, libc::SCHED_OTHER, &param) };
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

/// Requests FIFO scheduling and reports a refusal on stderr, naming `who`.
pub fn enter(priority: u8, who: &str) -> Sched {
    let s = request_fifo(priority);
    if let Sched::Normal(why) = &s {
        if priority > 0 {
            eprintln!(
                "{who}: {why}; running at normal priority (deadline misses likely on a busy machine; grant CAP_SYS_NICE or an rtprio limit, or set run.rt_priority = 0 to silence this)"
            );
        }
    }
    s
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
}
