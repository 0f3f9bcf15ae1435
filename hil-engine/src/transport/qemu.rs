//! `--transport qemu`: the leg controllers' firmware on an emulated
//! processor (`qemu.machine`, see [`super::firmware::MACHINES`]: the
//! Cortex-M4F `mps2-an386` by default), its UART a unix socket that carries
//! the same serial framing as a PTY (the one [`SerialLink`] implementation).
//!
//! Sequence: find or build the machine's image (`HIL_FIRMWARE`, see
//! [`super::firmware`]), bind a listening unix socket, start the machine's
//! emulator (`HIL_QEMU` overrides the program) with
//! `-serial unix:PATH` and `-icount shift=0,align=off,sleep=off`, accept its
//! connection, run the walk, then [`Port::firmware`] sends the report
//! request (an empty batch with tick `u32::MAX`), waits for the emulator to
//! print its figures and exit, and reads them from its output (qemu.log).
//! Every wait has a timeout; a dead or silent emulator is reported with the
//! tail of its output, and the emulator is killed when the port is dropped.

use super::firmware::{self, FirmwareFigures, ImageSizes, QemuMachine};
use super::serial::SerialLink;
use super::{LinkError, Port, PortInfo};
use protocol::serial::{encode, Batch, MAX_WIRE};
use protocol::CanFrame;
use std::cell::RefCell;
use std::io::Write;
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::rc::Rc;
use std::time::{Duration, Instant};

/// How to install machine `m`'s emulator on Debian/Ubuntu.
pub fn install_command(m: &QemuMachine) -> String {
    format!("apt-get install -y --no-install-recommends {}", m.package)
}
/// Longest wait for the emulator to connect to the socket.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(20);
/// Longest wait for the report and the emulator's exit after the request.
pub const REPORT_TIMEOUT: Duration = Duration::from_secs(30);
/// The tick of the report request (the firmware's `REPORT_REQUEST_TICK`).
pub const REPORT_REQUEST_TICK: u32 = u32::MAX;

/// The plant's end of a link to the firmware running in QEMU.
pub struct QemuPort {
    link: SerialLink,
    emu: Rc<RefCell<Emulator>>,
}

/// The running emulator: its process, a second handle on its UART for the
/// report request, its output, and the image it runs.
struct Emulator {
    control: UnixStream,
    child: Child,
    log: PathBuf,
    image: PathBuf,
    sizes: ImageSizes,
    machine: &'static QemuMachine,
    figures: Option<Result<FirmwareFigures, String>>,
}

/// After the walk: the firmware's own figures (instruction counts, image
/// sizes, stack), asked of the emulator over its UART; asking ends the
/// emulator's run.
pub struct FirmwareHandle(Rc<RefCell<Emulator>>);

impl FirmwareHandle {
    /// The figures (asked for once; later calls return the same).
    pub fn figures(&self) -> Result<FirmwareFigures, String> {
        let mut e = self.0.borrow_mut();
        if e.figures.is_none() {
            let f = e.collect();
            e.figures = Some(f);
        }
        e.figures
            .clone()
            .unwrap_or_else(|| Err("no figures".into()))
    }
}

/// Machine `m`'s command line for `image` with its UART on `serial` (a QEMU
/// chardev: `unix:PATH` for the lockstep link, `null` for the self-test).
pub fn qemu_command(m: &QemuMachine, image: &Path, serial: &str) -> Command {
    let program = std::env::var_os("HIL_QEMU").unwrap_or_else(|| m.program.into());
    let mut cmd = Command::new(program);
    cmd.args(["-machine", m.name, "-cpu", m.cpu])
        .args(m.args)
        .args(["-display", "none", "-monitor", "none"])
        .arg("-serial")
        .arg(serial)
        .args(["-semihosting-config", "enable=on,target=native"])
        .args(["-icount", "shift=0,align=off,sleep=off"])
        .arg("-kernel")
        .arg(image);
    cmd
}

/// Starts `cmd` with stdin closed and stdout/stderr into `log`; a missing
/// program is reported with its install command (`install`).
pub fn spawn_logged(mut cmd: Command, log: &Path, install: &str) -> Result<Child, String> {
    let file = std::fs::File::create(log).map_err(|e| format!("{}: {e}", log.display()))?;
    let err = file
        .try_clone()
        .map_err(|e| format!("{}: {e}", log.display()))?;
    cmd.stdin(Stdio::null())
        .stdout(Stdio::from(file))
        .stderr(Stdio::from(err))
        .spawn()
        .map_err(|e| {
            let prog = cmd.get_program().to_string_lossy().into_owned();
            if e.kind() == std::io::ErrorKind::NotFound {
                format!("{prog} not found: install QEMU with `{install}` (or ./dev setup, or set HIL_QEMU)")
            } else {
                format!("starting {prog}: {e}")
            }
        })
}

/// A socket path short enough for `sun_path` (108 bytes) and unique to this port.
fn socket_path() -> PathBuf {
    use std::sync::atomic::{AtomicU32, Ordering};
    static N: AtomicU32 = AtomicU32::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!("hil-qemu-{}-{n}.sock", std::process::id()))
}

impl QemuPort {
    /// Finds or builds the image (`firmware`, `qemu.firmware`) for machine
    /// `m` and starts the emulator; `out` gets qemu.log.
    pub fn open(
        m: &'static QemuMachine,
        firmware: Option<&Path>,
        out: &Path,
    ) -> Result<Self, LinkError> {
        let image = firmware::lockstep_image(firmware, m).map_err(LinkError::Unavailable)?;
        Self::start(m, &image, &out.join("qemu.log"))
    }

    /// The handle that asks for the firmware's figures after the walk.
    pub fn firmware_handle(&self) -> FirmwareHandle {
        FirmwareHandle(self.emu.clone())
    }

    /// Starts machine `m`'s emulator on `image` and waits for its UART to connect.
    pub fn start(m: &'static QemuMachine, image: &Path, log: &Path) -> Result<Self, LinkError> {
        let sizes = firmware::image_sizes(image).map_err(LinkError::Io)?;
        let sock = socket_path();
        let _ = std::fs::remove_file(&sock);
        let listener = UnixListener::bind(&sock)
            .map_err(|e| LinkError::Io(format!("binding {}: {e}", sock.display())))?;
        let child = spawn_logged(
            qemu_command(m, image, &format!("unix:{}", sock.display())),
            log,
            &install_command(m),
        );
        let accepted = child.and_then(|mut child| match accept(&listener, &mut child, log) {
            Ok(s) => Ok((child, s)),
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                Err(e)
            }
        });
        let _ = std::fs::remove_file(&sock);
        let (child, stream) = accepted.map_err(LinkError::Io)?;
        let io = |e: std::io::Error| LinkError::Io(format!("qemu uart socket: {e}"));
        stream.set_nonblocking(false).map_err(io)?;
        stream
            .set_write_timeout(Some(Duration::from_secs(5)))
            .map_err(io)?;
        let control = stream.try_clone().map_err(io)?;
        Ok(Self {
            link: SerialLink::over(Box::new(stream), "qemu uart0"),
            emu: Rc::new(RefCell::new(Emulator {
                control,
                child,
                log: log.to_path_buf(),
                image: image.to_path_buf(),
                sizes,
                machine: m,
                figures: None,
            })),
        })
    }
}

impl Emulator {
    fn dead(&mut self) -> Option<LinkError> {
        match self.child.try_wait() {
            Ok(Some(status)) => Some(LinkError::Closed(format!(
                "qemu exited ({status}); its last output ({}):\n{}",
                self.log.display(),
                log_tail(&self.log)
            ))),
            _ => None,
        }
    }

    /// Asks for the report, waits for the emulator to exit, parses its output.
    fn collect(&mut self) -> Result<FirmwareFigures, String> {
        let mut wire = [0u8; MAX_WIRE];
        let request = Batch {
            tick: REPORT_REQUEST_TICK,
            frames: heapless::Vec::new(),
        };
        let n = encode(&request, &mut wire).map_err(|e| format!("encoding the request: {e:?}"))?;
        self.control
            .write_all(&wire[..n])
            .map_err(|e| format!("sending the report request: {e}"))?;
        let deadline = Instant::now() + REPORT_TIMEOUT;
        let status = loop {
            match self.child.try_wait() {
                Ok(Some(s)) => break s,
                Ok(None) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(10))
                }
                Ok(None) => {
                    let _ = self.child.kill();
                    let _ = self.child.wait();
                    return Err(format!(
                        "qemu did not exit within {:.0} s of the report request; its last output:\n{}",
                        REPORT_TIMEOUT.as_secs_f64(),
                        log_tail(&self.log)
                    ));
                }
                Err(e) => return Err(format!("waiting for qemu: {e}")),
            }
        };
        // Lossy: the firmware's defmt log frames (binary) share its stdout.
        let output =
            String::from_utf8_lossy(&std::fs::read(&self.log).unwrap_or_default()).into_owned();
        if !status.success() {
            return Err(format!(
                "qemu exited ({status}); its last output:\n{}",
                firmware::tail(&output, 20)
            ));
        }
        firmware::parse_report(&output, &self.image, self.sizes, self.machine)
    }
}

fn accept(listener: &UnixListener, child: &mut Child, log: &Path) -> Result<UnixStream, String> {
    listener
        .set_nonblocking(true)
        .map_err(|e| format!("unix socket: {e}"))?;
    let deadline = Instant::now() + CONNECT_TIMEOUT;
    loop {
        match listener.accept() {
            Ok((s, _)) => return Ok(s),
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(e) => return Err(format!("accepting qemu's connection: {e}")),
        }
        if let Ok(Some(status)) = child.try_wait() {
            return Err(format!(
                "qemu exited ({status}) before connecting its UART; its output ({}):\n{}",
                log.display(),
                log_tail(log)
            ));
        }
        if Instant::now() >= deadline {
            return Err(format!(
                "qemu did not connect its UART within {:.0} s; its output ({}):\n{}",
                CONNECT_TIMEOUT.as_secs_f64(),
                log.display(),
                log_tail(log)
            ));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn log_tail(log: &Path) -> String {
    firmware::tail(
        &String::from_utf8_lossy(&std::fs::read(log).unwrap_or_default()),
        20,
    )
}

impl Port for QemuPort {
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        if let Some(e) = self.emu.borrow_mut().dead() {
            return Err(e);
        }
        self.link.send(tick, frames)
    }

    fn recv(&mut self, deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        let before = out.len();
        let r = self.link.recv(deadline, out);
        if r.is_err() {
            // A closed socket usually means the emulator is exiting: give it
            // a moment, so the error carries its output.
            let until = Instant::now() + Duration::from_secs(1);
            while self
                .emu
                .borrow_mut()
                .child
                .try_wait()
                .ok()
                .flatten()
                .is_none()
                && Instant::now() < until
            {
                std::thread::sleep(Duration::from_millis(10));
            }
        }
        if r.is_err() || out.len() == before {
            if let Some(e) = self.emu.borrow_mut().dead() {
                return Err(e);
            }
        }
        r
    }

    fn info(&self) -> PortInfo<'_> {
        self.link.info()
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
