//! What the operating system offers a run: CPU affinity, scheduling and
//! nice values, `/proc`, and the preparation of a CPU for real time. Linux
//! calls live here; other hosts get a clear refusal.

pub mod affinity;
pub mod procfs;
pub mod rt;
pub mod rt_host;
