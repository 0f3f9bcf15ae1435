//! A port whose other end is a child process (`hil controller`) that this
//! process started: the child's death is reported with its output, and the
//! child is stopped when the port is dropped.

use super::{LinkError, Port, PortInfo};
use protocol::CanFrame;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::Instant;

/// A port plus the child process serving its other end.
pub struct SpawnedPort {
    inner: Box<dyn Port>,
    child: Child,
    log: PathBuf,
}

impl SpawnedPort {
    /// Starts `cmd` with stdout and stderr into `log` and wraps `inner`.
    pub fn start(inner: Box<dyn Port>, mut cmd: Command, log: PathBuf) -> Result<Self, LinkError> {
        let file = std::fs::File::create(&log)
            .map_err(|e| LinkError::Io(format!("creating {}: {e}", log.display())))?;
        let err = file
            .try_clone()
            .map_err(|e| LinkError::Io(format!("{}: {e}", log.display())))?;
        let child = cmd
            .stdin(Stdio::null())
            .stdout(Stdio::from(file))
            .stderr(Stdio::from(err))
            .spawn()
            .map_err(|e| LinkError::Io(format!("starting {:?}: {e}", cmd.get_program())))?;
        Ok(Self { inner, child, log })
    }

    fn dead(&mut self) -> Option<LinkError> {
        match self.child.try_wait() {
            Ok(Some(status)) => {
                let out = std::fs::read_to_string(&self.log).unwrap_or_default();
                let tail: Vec<&str> = out.lines().rev().take(20).collect();
                let tail: Vec<&str> = tail.into_iter().rev().collect();
                Some(LinkError::Closed(format!(
                    "the controller process exited ({status}); its last output ({}):\n{}",
                    self.log.display(),
                    tail.join("\n")
                )))
            }
            _ => None,
        }
    }
}

impl Port for SpawnedPort {
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        if let Some(e) = self.dead() {
            return Err(e);
        }
        self.inner.send(tick, frames)
    }

    fn recv(&mut self, deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        let before = out.len();
        let r = self.inner.recv(deadline, out);
        if out.len() == before {
            if let Some(e) = self.dead() {
                return Err(e);
            }
        }
        r
    }

    fn info(&self) -> PortInfo<'_> {
        self.inner.info()
    }
}

impl Drop for SpawnedPort {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
