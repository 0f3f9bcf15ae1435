//! The one transport factory: a [`TransportKind`] and the side of the link
//! this process is, to an open [`Link`].

use super::inproc::{InprocHandle, InprocPort};
use super::spawn::SpawnedPort;
use super::{can, serial, LinkError, Port, TransportKind};
use crate::host::ControllerHost;
use controller::node::NodeSettings;
use std::path::Path;
use std::process::Command;

/// Which end of the link this process holds.
pub enum Side<'a> {
    /// The plant's end. `start_controllers`, if given, makes the command
    /// that serves the controllers' end at the peer address it is given
    /// (`serial:/dev/pts/3`, `can:vcan0`), started as a child process whose
    /// output goes to `out/controller.log`; without it the user starts
    /// them (`hil plant`), and [`Link::peer`] says where.
    Plant {
        /// The command for the controllers' end, from its address.
        start_controllers: Option<&'a dyn Fn(&str) -> Command>,
    },
    /// The controllers' end of a bus (`hil controller`).
    Controllers,
}

/// What to open.
pub struct OpenRequest<'a> {
    /// The link.
    pub kind: &'a TransportKind,
    /// This process's end.
    pub side: Side<'a>,
    /// The legs (1-based) the controllers' end serves.
    pub legs: &'a [u8],
    /// The run's number of legs (the bus layout spreads them over `can:` interfaces).
    pub n_legs: u8,
    /// The controllers' node settings (in-process and emulated nodes).
    pub node_settings: NodeSettings,
    /// Serial links poll without blocking (real time, `run.wait = "spin"`).
    pub busy_poll: bool,
    /// The emulated machine for `qemu`.
    pub qemu_machine: &'static super::firmware::QemuMachine,
    /// The firmware image for `qemu` (None: the default lookup).
    pub qemu_firmware: Option<&'a Path>,
    /// Where the peers' logs go (`controller.log`, `qemu.log`).
    pub out: &'a Path,
    /// Whose frames a `can:` layout routes (the bus profile's).
    pub traffic: crate::bus::traffic::Traffic,
}

/// An open link and what its kind offers beyond a [`Port`].
pub struct Link {
    /// The link.
    pub port: Box<dyn Port>,
    /// The in-process controllers (fault injection's resets, `hil bench`'s timing).
    pub inproc: Option<InprocHandle>,
    /// The emulated firmware's figures after the walk.
    #[cfg(unix)]
    pub firmware: Option<super::qemu::FirmwareHandle>,
    /// The address of the other end for the user to start the controllers
    /// at (`hil plant` over a PTY or CAN), if they must.
    pub peer: Option<String>,
    /// The DBC gateway in front of the firmware (`hil run --dbc`): what it
    /// heard of the legs, merged into the summary after the walk.
    pub gateway: Option<super::gateway::GatewayHandle>,
}

impl Link {
    /// A link that is a port and nothing more.
    pub fn of(port: Box<dyn Port>) -> Self {
        Self {
            port,
            inproc: None,
            #[cfg(unix)]
            firmware: None,
            peer: None,
            gateway: None,
        }
    }
}

/// The layout of `can:IFACES` (checked when the configuration was built).
fn can_plan(req: &OpenRequest<'_>, ifaces: &[String]) -> Result<super::layout::BusPlan, LinkError> {
    super::layout::BusPlan::new(ifaces, req.n_legs)
        .map(|p| p.carrying(req.traffic))
        .map_err(LinkError::Unavailable)
}

/// Baud rate of real serial devices (a PTY ignores it).
pub const SERIAL_BAUD: u32 = 1_000_000;

/// Opens the link `req` asks for.
pub fn open(req: &OpenRequest<'_>) -> Result<Link, LinkError> {
    match &req.side {
        Side::Controllers => open_controllers(req),
        Side::Plant { start_controllers } => open_plant(req, *start_controllers),
    }
}

fn open_controllers(req: &OpenRequest<'_>) -> Result<Link, LinkError> {
    match req.kind {
        TransportKind::Serial(path) => {
            let mut link = serial::SerialLink::open(path, SERIAL_BAUD)?;
            link.set_busy_poll(req.busy_poll);
            Ok(Link::of(Box::new(link)))
        }
        TransportKind::Can(ifaces) => Ok(Link::of(Box::new(can::CanLink::open(&can_plan(
            req, ifaces,
        )?)?))),
        other => Err(LinkError::Unavailable(format!(
            "--transport {}: `hil controller` serves a bus: serial:PATH or can:IFACE",
            other.name()
        ))),
    }
}

fn open_plant(
    req: &OpenRequest<'_>,
    start: Option<&dyn Fn(&str) -> Command>,
) -> Result<Link, LinkError> {
    let (port, peer): (Box<dyn Port>, Option<String>) = match req.kind {
        TransportKind::Inproc => {
            if start.is_none() {
                return Err(LinkError::Unavailable(
                    "--transport inproc: `hil plant` needs a bus (pty, serial:PATH, can:IFACE); use `hil run` for in-process".into(),
                ));
            }
            let port = InprocPort::new(ControllerHost::new(req.legs, req.node_settings));
            let inproc = Some(port.handle());
            return Ok(Link {
                inproc,
                ..Link::of(Box::new(port))
            });
        }
        TransportKind::Pty => {
            let (mut link, slave) = serial::pty_pair()?;
            link.set_busy_poll(req.busy_poll);
            (Box::new(link), Some(format!("serial:{slave}")))
        }
        TransportKind::Serial(path) => {
            let mut link = serial::SerialLink::open(path, SERIAL_BAUD)?;
            link.set_busy_poll(req.busy_poll);
            (Box::new(link), None)
        }
        TransportKind::Can(ifaces) => (
            Box::new(can::CanLink::open(&can_plan(req, ifaces)?)?),
            Some(format!("can:{}", ifaces.join(","))),
        ),
        #[cfg(unix)]
        TransportKind::Qemu => {
            let port = super::qemu::QemuPort::open(req.qemu_machine, req.qemu_firmware, req.out)?;
            let firmware = Some(port.firmware_handle());
            return Ok(Link {
                firmware,
                ..Link::of(Box::new(port))
            });
        }
        #[cfg(not(unix))]
        TransportKind::Qemu => {
            return Err(LinkError::Unavailable(format!(
                "--transport qemu needs a unix host (the emulator's UART is a unix socket); this host is {}",
                std::env::consts::OS
            )))
        }
    };
    match (start, peer) {
        (Some(start), Some(peer)) => {
            let spawned = SpawnedPort::start(port, start(&peer), req.out.join("controller.log"))?;
            Ok(Link::of(Box::new(spawned)))
        }
        (_, peer) => Ok(Link {
            peer,
            ..Link::of(port)
        }),
    }
}
