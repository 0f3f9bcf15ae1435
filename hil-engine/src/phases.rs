//! Where a lockstep walk's time goes (`hil bench`): the loop's wall time split by phase,
//! measured in the run itself by reading the clock where each phase ends (one read a
//! phase, about 25 ns; off unless asked for, when no clock is read).

use std::time::{Duration, Instant};

/// The phases of a tick, in the loop's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// `Plant::step` over the control period, the held torques, the outputs of the row.
    Plant,
    /// The link: sending the tick's frames and reading the commands. In-process the
    /// controllers run inside it ([`Times::controllers`] tells their part).
    Link,
    /// The plant's Sync and Sensor frames, the commands' decode and checks (`PlantNode`).
    Frames,
    /// The row's plan (the planner and the IK of every leg), the statistics, the health
    /// checks, the progress.
    Bookkeeping,
    /// The row's cells handed to `ticks.csv` and `run.mcap` and the rows' hash (and the
    /// text of a batch the loop formats when the writer thread is behind).
    Rows,
    /// `bus.log`'s candump text.
    BusLog,
    /// `plant.csv`'s rows (`run.plant_log`).
    PlantLog,
}

impl Phase {
    /// Every phase, in [`Phase`]'s order.
    pub const ALL: [Phase; 7] = [
        Phase::Plant,
        Phase::Link,
        Phase::Frames,
        Phase::Bookkeeping,
        Phase::Rows,
        Phase::BusLog,
        Phase::PlantLog,
    ];

    /// The phase's key in `hil bench --json`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Plant => "plant",
            Phase::Link => "link",
            Phase::Frames => "frames",
            Phase::Bookkeeping => "bookkeeping",
            Phase::Rows => "rows",
            Phase::BusLog => "bus_log",
            Phase::PlantLog => "plant_log",
        }
    }
}

/// The clock of the phases: [`Clock::lap`] books the time since the last lap to a phase.
#[derive(Debug, Clone, Default)]
pub struct Clock {
    last: Option<Instant>,
    first: Option<Instant>,
    spent: [Duration; Phase::ALL.len()],
}

impl Clock {
    /// A clock that reads the time (`on`) or does nothing.
    pub fn new(on: bool) -> Self {
        let now = on.then(Instant::now);
        Self {
            last: now,
            first: now,
            spent: Default::default(),
        }
    }

    /// Books the time since the last lap to `p`.
    #[inline]
    pub fn lap(&mut self, p: Phase) {
        if let Some(last) = self.last {
            let now = Instant::now();
            self.spent[p as usize] += now - last;
            self.last = Some(now);
        }
    }

    /// The times so far (`None` when off).
    pub fn times(&self) -> Option<Times> {
        let first = self.first?;
        Some(Times {
            wall: self.last.map_or(Duration::ZERO, |l| l - first),
            spent: self.spent,
            controllers: Duration::ZERO,
            csv_writer: Duration::ZERO,
            mcap_writer: Duration::ZERO,
        })
    }
}

/// A walk's time by phase.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Times {
    /// From the first tick's start to the last tick's end.
    pub wall: Duration,
    /// Each [`Phase`]'s share of `wall`.
    pub spent: [Duration; Phase::ALL.len()],
    /// Of [`Phase::Link`]: the in-process controllers' own work on the tick's Sync frame
    /// (their tick: planner, IK, the law, the force cascade, the Command frame); zero over
    /// a link whose controllers run elsewhere.
    pub controllers: Duration,
    /// Busy time of the `ticks.csv` writer thread (text, hash, file) on its own core.
    pub csv_writer: Duration,
    /// Busy time of the `run.mcap` writer thread on its own core.
    pub mcap_writer: Duration,
}

impl Times {
    /// The time booked to `p`.
    pub fn of(&self, p: Phase) -> Duration {
        self.spent[p as usize]
    }
}
