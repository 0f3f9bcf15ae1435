//! The serial link: serial batches (`protocol::serial`: COBS, CRC-32C,
//! postcard) over a byte stream. A board's UART driver implements
//! [`ByteLink`]; the board's RX interrupt moves bytes into a ring of
//! [`RX_RING`] bytes, and its main loop decodes batches and hands each to
//! [`crate::engine::Engine::on_batch`].

/// Bytes the RX ring holds (two largest packets).
pub const RX_RING: usize = 2048;

/// A full-duplex byte link whose reception is interrupt driven.
pub trait ByteLink {
    /// Enables transmit, receive and the receive interrupt, and drops any stale byte.
    fn enable(&mut self);
    /// Acknowledges the receive interrupt and moves received bytes to
    /// `sink`, at most `max` of them (the room left in the ring): the rest
    /// stay in the UART, which holds back the sender until they are read
    /// (backpressure, never a dropped byte). Returns the bytes moved. The
    /// body of the receive interrupt handler, and of the main loop's check
    /// for held-back bytes once the ring has room again.
    fn drain_rx(&mut self, max: usize, sink: &mut dyn FnMut(u8)) -> usize;
    /// Sends `bytes`, waiting while the transmitter is full.
    fn write_all(&mut self, bytes: &[u8]);
}
