//! CPU affinity: which CPUs a thread or process may run on
//! (`sched_getaffinity`/`sched_setaffinity`), and the CPU-mask text of
//! `/sys` (comma-separated 32-bit hex groups, highest first: `3`, `ff,ffffffff`)
//! and of `/proc/PID/status` lists (`0-1,4`).

/// The highest CPU number + 1 a mask here can hold (glibc's `CPU_SETSIZE`).
pub const MAX_CPUS: usize = 1024;

/// A sorted, deduplicated list of CPU numbers below [`MAX_CPUS`].
pub type Cpus = Vec<usize>;

/// A thread or process id as the kernel takes it (0: the calling thread).
pub type Pid = i32;

pub use sys::{current, get, set};

/// Linux: `sched_getaffinity`, `sched_setaffinity`, `sched_getcpu`.
#[cfg(target_os = "linux")]
mod sys {
    use super::{Cpus, Pid, MAX_CPUS};
    use std::io;

    /// The CPUs thread or process `pid` may run on (0: the calling thread).
    pub fn get(pid: Pid) -> io::Result<Cpus> {
        // SAFETY: `cpu_set_t` is a plain array of integers: all-zero is the
        // empty set, a valid value.
        let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
        // SAFETY: the pointer and size describe the live local `set`, which the
        // kernel writes within that size only; no other memory is touched.
        let rc = unsafe {
            libc::sched_getaffinity(pid, std::mem::size_of::<libc::cpu_set_t>(), &mut set)
        };
        if rc != 0 {
            return Err(io::Error::last_os_error());
        }
        // SAFETY: every index is below MAX_CPUS = CPU_SETSIZE, the set's size.
        Ok((0..MAX_CPUS)
            .filter(|&c| unsafe { libc::CPU_ISSET(c, &set) })
            .collect())
    }

    /// Lets thread or process `pid` (0: the calling thread) run on `cpus` only.
    pub fn set(pid: Pid, cpus: &[usize]) -> io::Result<()> {
        if let Some(c) = cpus.iter().find(|&&c| c >= MAX_CPUS) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("CPU {c} is beyond {MAX_CPUS}"),
            ));
        }
        // SAFETY: as in `get`: the all-zero set is valid.
        let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
        for &c in cpus {
            // SAFETY: `c < MAX_CPUS` (checked above), inside the set.
            unsafe { libc::CPU_SET(c, &mut set) };
        }
        // SAFETY: the pointer and size describe the live local `set`, which the
        // kernel only reads.
        let rc =
            unsafe { libc::sched_setaffinity(pid, std::mem::size_of::<libc::cpu_set_t>(), &set) };
        if rc != 0 {
            return Err(io::Error::last_os_error());
        }
        Ok(())
    }

    /// The CPU the calling thread runs on now (None if unknown).
    pub fn current() -> Option<usize> {
        // SAFETY: sound: sched_getcpu takes no arguments and only returns a
        // number (-1 on failure).
        let c = unsafe { libc::sched_getcpu() };
        usize::try_from(c).ok()
    }
}

/// Other hosts: no CPU affinity (every call says so; `current` is unknown).
#[cfg(not(target_os = "linux"))]
mod sys {
    use super::{Cpus, Pid};
    use std::io;

    fn unsupported() -> io::Error {
        io::Error::new(
            io::ErrorKind::Unsupported,
            format!(
                "CPU affinity needs Linux (this host is {})",
                std::env::consts::OS
            ),
        )
    }

    /// Unsupported here.
    pub fn get(_pid: Pid) -> io::Result<Cpus> {
        Err(unsupported())
    }

    /// Unsupported here.
    pub fn set(_pid: Pid, _cpus: &[usize]) -> io::Result<()> {
        Err(unsupported())
    }

    /// Unknown here.
    pub fn current() -> Option<usize> {
        None
    }
}

/// Whether the calling thread may run on `cpu`; the error names the CPUs
/// it may use.
pub fn check(cpu: usize) -> Result<(), String> {
    let allowed = get(0).map_err(|e| format!("reading this thread's CPUs: {e}"))?;
    match allowed.contains(&cpu) {
        true => Ok(()),
        false => Err(format!(
            "CPU {cpu} is not one this process may run on (CPUs {})",
            list(&allowed)
        )),
    }
}

/// Pins the calling thread to `cpu`; the error names the CPUs it may use.
pub fn pin_current(cpu: usize) -> Result<(), String> {
    check(cpu)?;
    set(0, &[cpu]).map_err(|e| format!("pinning to CPU {cpu}: {e}"))
}

/// Moves the calling thread off `cpu` now, if it may run elsewhere, and then
/// lets it run wherever it could before. A new thread starts on its parent's
/// CPU; on a VM whose idle vCPUs halt, the scheduler took up to 30 ms to
/// move the `ticks.csv` writer to the idle one, the two threads taking turns
/// on one CPU meanwhile. Failures leave the thread where it is.
pub fn start_off(cpu: usize) {
    let Ok(all) = get(0) else {
        return;
    };
    let others: Cpus = all.iter().copied().filter(|&c| c != cpu).collect();
    if others.is_empty() || !all.contains(&cpu) {
        return;
    }
    // Setting the mask migrates the thread at once; restoring it does not
    // move it back.
    if set(0, &others).is_ok() {
        let _ = set(0, &all);
    }
}

/// Parses a `/sys` CPU mask (`3`, `ff,ffffffff`; a trailing newline is allowed).
pub fn parse_mask(s: &str) -> Result<Cpus, String> {
    let groups: Vec<&str> = s.trim().split(',').collect();
    let mut cpus = Vec::new();
    for (i, g) in groups.iter().rev().enumerate() {
        let bits = u32::from_str_radix(g, 16)
            .map_err(|_| format!("{:?} is not a CPU mask (hex groups of 32 bits)", s.trim()))?;
        for b in 0..32 {
            if bits >> b & 1 == 1 {
                cpus.push(i * 32 + b);
            }
        }
    }
    Ok(cpus)
}

/// Formats `cpus` as a `/sys` CPU mask (the inverse of [`parse_mask`]).
pub fn format_mask(cpus: &[usize]) -> String {
    let top = cpus.iter().max().map_or(0, |&c| c / 32);
    let mut groups = vec![0u32; top + 1];
    for &c in cpus {
        groups[c / 32] |= 1 << (c % 32);
    }
    let mut s: Vec<String> = groups.iter().rev().map(|g| format!("{g:08x}")).collect();
    // The highest group without leading zeros, as the kernel prints it.
    s[0] = format!("{:x}", groups[top]);
    s.join(",")
}

/// Parses a CPU list (`0-1,4`, as in `Cpus_allowed_list`).
pub fn parse_list(s: &str) -> Result<Cpus, String> {
    let bad = || format!("{:?} is not a CPU list (like 0-3,6)", s.trim());
    let mut cpus = Vec::new();
    for part in s.trim().split(',').filter(|p| !p.is_empty()) {
        let (a, b) = part.split_once('-').unwrap_or((part, part));
        let (a, b): (usize, usize) = (a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?);
        if a > b || b >= MAX_CPUS {
            return Err(bad());
        }
        cpus.extend(a..=b);
    }
    cpus.sort_unstable();
    cpus.dedup();
    Ok(cpus)
}

/// Formats `cpus` as a CPU list (`0-1,4`).
pub fn list(cpus: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < cpus.len() {
        let mut j = i;
        while j + 1 < cpus.len() && cpus[j + 1] == cpus[j] + 1 {
            j += 1;
        }
        out.push(match j > i {
            true => format!("{}-{}", cpus[i], cpus[j]),
            false => cpus[i].to_string(),
        });
        i = j + 1;
    }
    out.join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masks_round_trip_and_match_the_kernel_text() {
        assert_eq!(parse_mask("3\n").unwrap(), vec![0, 1]);
        assert_eq!(format_mask(&[1]), "2");
        assert_eq!(format_mask(&[0, 1]), "3");
        assert_eq!(format_mask(&[0, 33]), "2,00000001");
        assert_eq!(parse_mask("2,00000001").unwrap(), vec![0, 33]);
        assert!(parse_mask("xyz").unwrap_err().contains("not a CPU mask"));
    }

    #[test]
    fn lists_round_trip() {
        assert_eq!(parse_list("0-1,4\n").unwrap(), vec![0, 1, 4]);
        assert_eq!(list(&[0, 1, 2, 5, 7, 8]), "0-2,5,7-8");
        assert!(parse_list("3-1").is_err());
        assert!(parse_list("a").is_err());
    }

    #[test]
    fn this_thread_can_be_pinned_and_unpinned() {
        // On a thread of its own, so the test harness keeps its CPUs.
        std::thread::spawn(|| {
            let all = get(0).unwrap();
            assert!(!all.is_empty());
            let last = *all.last().unwrap();
            pin_current(last).unwrap();
            assert_eq!(get(0).unwrap(), vec![last]);
            set(0, &all).unwrap();
            if all.len() > 1 {
                start_off(all[0]);
                assert_ne!(current(), Some(all[0]));
                assert_eq!(get(0).unwrap(), all, "the mask is restored");
            }
            pin_current(last).unwrap();
            let e = pin_current(MAX_CPUS - 1).unwrap_err();
            assert!(e.contains("not one this process may run on"), "{e}");
            set(0, &all).unwrap();
            assert_eq!(get(0).unwrap(), all);
        })
        .join()
        .unwrap();
    }
}
