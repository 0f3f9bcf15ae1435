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
    /// Moves every received byte to `sink` and acknowledges the receive
    /// interrupt (the body of the receive interrupt handler).
    fn drain_rx(&mut self, sink: &mut dyn FnMut(u8));
    /// Sends `bytes`, waiting while the transmitter is full.
    fn write_all(&mut self, bytes: &[u8]);
}
