//! `hil sweep`: the paper's tuning by "testing and evaluating several
//! possible combinations of controller parameters", at scale. Any config
//! keys (lists and ranges), their cartesian product, each point a full
//! lockstep in-process run, all cores, one CSV of the summary indices,
//! resumable and shardable; `hil sweep merge` joins shards and `hil sweep
//! plot` draws heat-maps and line plots.

pub mod array;
pub mod axis;
pub mod exec;
pub mod figures;
pub mod spec;
pub mod table;

pub use axis::{Axis, KeyPath};
pub use exec::{run_sweep, SweepOptions, SweepReport};
pub use spec::{Shard, Sweep};

/// The index the end-of-sweep message ranks points by.
pub const DEFAULT_INDEX: &str = "tracking.foot_rms_m";
