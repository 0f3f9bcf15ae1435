//! `/proc/PID/stat` lines, read by field number as proc(5) numbers them.

/// One `/proc/.../stat` line: `pid (comm) state ppid ...`.
#[derive(Debug, Clone)]
pub struct Stat {
    /// The name (`comm`, field 2), which may hold spaces and parentheses.
    pub name: String,
    /// Fields 3 (state) onwards.
    rest: Vec<String>,
}

impl Stat {
    /// Parses a stat line (None if it is not one).
    pub fn parse(line: &str) -> Option<Self> {
        // comm ends at the last ") ": it may hold both itself.
        let (head, rest) = line.rsplit_once(") ")?;
        let name = head.split_once(" (")?.1.to_string();
        let rest = rest.split_whitespace().map(str::to_string).collect();
        Some(Self { name, rest })
    }

    /// Reads `/proc/<path>/stat` (`path`: a pid, or `thread-self`).
    pub fn read(path: &str) -> Option<Self> {
        Self::parse(&std::fs::read_to_string(format!("/proc/{path}/stat")).ok()?)
    }

    /// Field `n` (proc(5) numbering, 3 or more) as an integer.
    pub fn field<T: std::str::FromStr>(&self, n: usize) -> Option<T> {
        self.rest.get(n.checked_sub(3)?)?.parse().ok()
    }
}

/// The pids listed in `/proc` (empty off Linux).
pub fn pids() -> Vec<u32> {
    let Ok(dir) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    dir.filter_map(|e| e.ok()?.file_name().to_str()?.parse().ok())
        .collect()
}

/// Field numbers of proc(5) used here.
pub mod field {
    /// The parent's pid.
    pub const PPID: usize = 4;
    /// The `PF_*` flags.
    pub const FLAGS: usize = 9;
    /// User time [clock ticks].
    pub const UTIME: usize = 14;
    /// System time [clock ticks].
    pub const STIME: usize = 15;
    /// The nice value.
    pub const NICE: usize = 19;
    /// The start time [clock ticks since boot].
    pub const STARTTIME: usize = 22;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_numbered_as_proc5_numbers_them() {
        let s = Stat::parse("42 (a (b) c) S 7 42 42 0 -1 4194560 1 2 3 4 5 6 7 8 20 -3 1 0 99 0")
            .unwrap();
        assert_eq!(s.name, "a (b) c");
        assert_eq!(s.field::<u32>(field::PPID), Some(7));
        assert_eq!(s.field::<u64>(field::FLAGS), Some(4194560));
        assert_eq!(s.field::<u64>(field::UTIME), Some(5));
        assert_eq!(s.field::<i32>(field::NICE), Some(-3));
        assert_eq!(s.field::<u64>(field::STARTTIME), Some(99));
        assert_eq!(s.field::<u64>(2), None);
        assert!(Stat::parse("garbage").is_none());
        let me = Stat::read("self").unwrap();
        assert!(me.field::<u64>(field::STARTTIME).is_some());
        assert!(pids().contains(&std::process::id()));
    }
}
