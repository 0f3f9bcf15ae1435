//! `hil controller`: the leg controllers' side of a bus, serving frames
//! until the plant goes quiet or the link closes.

use crate::error::HilError;
use crate::host::ControllerHost;
use crate::transport::Port;
use protocol::{Message, TickTracker, PLANT};
use std::time::{Duration, Instant};

/// Why serving ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ServeEnd {
    /// No frame from the plant for the idle timeout after traffic had started.
    PlantQuiet,
    /// The link closed (the plant went away).
    Closed(String),
}

/// Serves frames: every received frame goes to the nodes; their replies go
/// back in one send per received burst. Waits up to `first_timeout` for the
/// plant's first frame and `idle_timeout` between frames after that.
pub fn serve(
    port: &mut dyn Port,
    host: &mut ControllerHost,
    first_timeout: Duration,
    idle_timeout: Duration,
) -> Result<ServeEnd, HilError> {
    let mut frames = Vec::new();
    let mut replies = Vec::new();
    let mut ticks = TickTracker::new();
    let mut last_rx = Instant::now();
    let mut started = false;
    loop {
        frames.clear();
        let wait = if started { idle_timeout } else { first_timeout };
        if let Err(e) = port.recv(Instant::now() + Duration::from_millis(100), &mut frames) {
            return Ok(ServeEnd::Closed(e.to_string()));
        }
        if frames.is_empty() {
            if last_rx.elapsed() > wait {
                if started {
                    return Ok(ServeEnd::PlantQuiet);
                }
                return Err(HilError::RunFailed(format!(
                    "no frame from the plant within {:.1} s on {}",
                    wait.as_secs_f64(),
                    port.info().iface
                )));
            }
            continue;
        }
        started = true;
        last_rx = Instant::now();
        replies.clear();
        for f in &frames {
            if let Ok((PLANT, Message::Sync(s))) = Message::parse_addressed(f) {
                ticks.on_sync(s.tick_low);
            }
            host.handle(f, |r| replies.push(r));
        }
        if !replies.is_empty() {
            let tick = ticks.tick().unwrap_or(0);
            if let Err(e) = port.send(tick, &replies) {
                return Ok(ServeEnd::Closed(e.to_string()));
            }
        }
    }
}
