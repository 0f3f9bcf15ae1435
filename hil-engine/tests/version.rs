//! Two ends of different protocol versions refuse each other with a clear
//! error: a plant whose legs answer its configuration with an ack of
//! another version stops before the first tick, naming both versions.

use hil_engine::transport::{Link, LinkError, LinkStats, Port, PortInfo};
use protocol::{CanFrame, Function};
use std::time::Instant;

/// Legs of another protocol version: each commit is answered with an ack
/// whose first byte (the version) is `version`.
struct OtherVersion {
    version: u8,
    queue: Vec<CanFrame>,
}

impl Port for OtherVersion {
    fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        for f in frames {
            if let Ok((Function::ConfigCommit, leg)) = protocol::id::unpack(f.raw_id()) {
                let id = protocol::id::pack(Function::ConfigAck, leg).unwrap();
                let ack = [self.version, 0, 0, 0, 0, 0];
                self.queue.push(CanFrame::new(id, &ack).unwrap());
            }
        }
        Ok(())
    }
    fn recv(&mut self, _deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        out.append(&mut self.queue);
        Ok(())
    }
    fn info(&self) -> PortInfo<'_> {
        PortInfo {
            iface: "other0",
            stats: LinkStats::default(),
            quiescent: true,
            withheld_commands: 0,
        }
    }
}

#[test]
fn legs_of_another_protocol_version_are_refused_naming_both_versions() {
    let cfg = hil_engine::config::build(toml::Table::new()).expect("default config");
    for version in [1u8, protocol::PROTOCOL_VERSION + 1] {
        let out =
            std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("version-{version}"));
        let opts = hil_engine::run::RunOptions {
            force: false,
            phases: false,
            extra_logs: Vec::new(),
            bus_profile: None,
            out,
            progress: None,
            spawn_controllers: false,
            controller_exe: None,
            stop: None,
            notify: None,
        };
        let run = hil_engine::run::run_over(&cfg, &opts, &mut |_, _| {
            Ok(Link::of(Box::new(OtherVersion {
                version,
                queue: Vec::new(),
            })))
        });
        let Err(e) = run else {
            panic!("legs of protocol version {version} were accepted")
        };
        let m = e.to_string();
        let want = format!(
            "leg 1 speaks protocol version {version}, this plant speaks {}",
            protocol::PROTOCOL_VERSION
        );
        assert!(m.contains(&want), "{m}");
        assert_eq!(e.exit_code(), 1, "{m}");
    }
}
