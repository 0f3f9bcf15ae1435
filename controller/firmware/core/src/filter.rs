//! Acceptance filters: which identifiers a controller serving some legs
//! must receive, from the identifier plan (`protocol::id::acceptance`, which
//! derives them from `pack`, so they follow any change of the plan). A CAN
//! driver programs them into its hardware through [`AcceptanceFilters`];
//! [`Filters::passes`] applies the same entries in software (the RX path
//! checks every frame again, so a controller with too few filter banks, or
//! none, still hands the engine only its frames).

use protocol::id::{self, Acceptance};

/// Most distinct entries: five per leg, the tick frame and the plant's
/// heartbeat shared, for up to [`MAX_LEGS_PER_CONTROLLER`] legs.
pub const MAX_ENTRIES: usize = 3 * MAX_LEGS_PER_CONTROLLER + 2;

/// Most legs one controller serves (the QEMU image serves six).
pub const MAX_LEGS_PER_CONTROLLER: usize = 6;

/// The filter entries of a set of legs.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Filters {
    entries: heapless::Vec<Acceptance, MAX_ENTRIES>,
}

/// Why a set of filters could not be made or programmed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FilterError {
    /// The leg is not a leg node number (1..=`protocol::MAX_LEGS`).
    BadLeg(u8),
    /// More legs than [`MAX_LEGS_PER_CONTROLLER`].
    TooManyLegs,
    /// The hardware has room for `have` entries, `need` were asked.
    NoRoom {
        /// Entries asked for.
        need: usize,
        /// Entries the hardware holds.
        have: usize,
    },
}

impl Filters {
    /// The entries every leg of `legs` needs, each once.
    pub fn for_legs(legs: &[u8]) -> Result<Self, FilterError> {
        if legs.len() > MAX_LEGS_PER_CONTROLLER {
            return Err(FilterError::TooManyLegs);
        }
        let mut entries = heapless::Vec::new();
        for &leg in legs {
            let mut any = false;
            for a in id::acceptance(leg) {
                any = true;
                if !entries.contains(&a) {
                    entries.push(a).map_err(|_| FilterError::TooManyLegs)?;
                }
            }
            if !any {
                return Err(FilterError::BadLeg(leg));
            }
        }
        Ok(Self { entries })
    }

    /// The entries, plant broadcasts first (identifier plan order per leg).
    pub fn entries(&self) -> &[Acceptance] {
        &self.entries
    }

    /// True when identifier `id` passes one of the entries.
    #[inline]
    pub fn passes(&self, id: u16) -> bool {
        self.entries.iter().any(|a| a.passes(id))
    }
}

/// A CAN controller whose hardware acceptance filters can be programmed.
pub trait AcceptanceFilters {
    /// Programs the controller to pass the frames of `entries` (standard
    /// identifiers) into its receive FIFO and to reject every other frame.
    fn set_filters(&mut self, entries: &[Acceptance]) -> Result<(), FilterError>;
}

/// True for the tick frame (the plant's `Sync`), from the identifier plan.
#[inline]
pub fn is_tick_frame(raw_id: u16) -> bool {
    id::pack(protocol::Function::Sync, protocol::PLANT).is_ok_and(|t| t == raw_id)
}

/// True for the plant's Heartbeat (it carries the whole tick).
#[inline]
pub fn is_plant_heartbeat(raw_id: u16) -> bool {
    id::pack(protocol::Function::Heartbeat, protocol::PLANT).is_ok_and(|t| t == raw_id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_entries_appear_once() {
        let one = Filters::for_legs(&[1]).unwrap();
        assert_eq!(one.entries().len(), 5);
        let six = Filters::for_legs(&[1, 2, 3, 4, 5, 6]).unwrap();
        assert_eq!(six.entries().len(), 2 + 3 * 6);
        assert_eq!(Filters::for_legs(&[0]), Err(FilterError::BadLeg(0)));
        assert_eq!(
            Filters::for_legs(&[1, 2, 3, 4, 5, 6, 7]),
            Err(FilterError::TooManyLegs)
        );
    }

    #[test]
    fn tick_frame_is_the_plants_sync() {
        let sync = id::pack(protocol::Function::Sync, protocol::PLANT).unwrap();
        assert!(is_tick_frame(sync));
        assert_eq!(
            (0..=0x7FFu16).filter(|&i| is_tick_frame(i)).count(),
            1,
            "one tick frame"
        );
    }
}
