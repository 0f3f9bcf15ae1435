//! A sweep as a real Slurm job array on this machine: the test starts its own
//! `munged`, `slurmctld` and `slurmd` (localhost only, every file in one
//! temporary folder, free ports), submits contrib/slurm/submit.sh's 2-task
//! array of `hil sweep --shard auto` and its `afterok` merge, and checks the
//! merged table equals the unsharded sweep's byte for byte. The daemons are
//! stopped when the test ends, passed or failed (a Drop guard).

use std::fs::File;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const INSTALL: &str = "run ./dev setup (installs slurm-wlm munge)";

/// 2 x 2 points of 0.25 s.
const GRID: [&str; 6] = [
    "--set-grid",
    "controller.kp[0]=[1000,1500]",
    "--set-grid",
    "locomotion.duty_factor=[0.5,0.6]",
    "--duration",
    "0.25",
];

/// A program of slurm-wlm or munge: on PATH or in /usr/sbin (not on a
/// non-root user's PATH).
fn tool(name: &str) -> PathBuf {
    testkit::on_path(&[name])
        .or_else(|| {
            ["/usr/sbin", "/usr/bin"]
                .iter()
                .map(|d| Path::new(d).join(name))
                .find(|p| p.is_file())
        })
        .unwrap_or_else(|| panic!("{name} was not found: {INSTALL}"))
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A TCP port free now on localhost (the kernel's choice, so two runs of
/// the suite do not collide).
fn free_port() -> u16 {
    let l = TcpListener::bind("127.0.0.1:0").expect("binding a free port");
    l.local_addr().expect("its address").port()
}

/// The daemons, stopped on drop; the folder is removed unless the test failed.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    /// munged, slurmctld, slurmd, in start order.
    daemons: Vec<(&'static str, Child)>,
    jobs: Vec<String>,
}

impl Cluster {
    fn log(&self, name: &str) -> String {
        std::fs::read_to_string(self.dir.join("log").join(name)).unwrap_or_default()
    }

    /// Every log and job output, for a failure message.
    fn logs(&self) -> String {
        let mut all = String::new();
        let mut files: Vec<PathBuf> = ["log", "."]
            .iter()
            .flat_map(|d| std::fs::read_dir(self.dir.join(d)).into_iter().flatten())
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.extension()
                    .is_some_and(|e| e == "log" || e == "out" || e == "err")
            })
            .collect();
        files.sort();
        for f in files {
            let t = std::fs::read_to_string(&f).unwrap_or_default();
            let tail: Vec<&str> = t.lines().rev().take(40).collect();
            all += &format!("\n--- {} (last 40 lines)\n", f.display());
            for l in tail.iter().rev() {
                all += l;
                all.push('\n');
            }
        }
        all
    }

    fn client(&self, name: &str) -> Command {
        let mut c = Command::new(tool(name));
        c.env("SLURM_CONF", &self.conf).current_dir(&self.dir);
        c
    }

    fn start(&mut self, name: &'static str, cmd: &mut Command) {
        let out = File::create(self.dir.join("log").join(format!("{name}.out"))).unwrap();
        let err = out.try_clone().unwrap();
        let child = cmd
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err)
            .spawn()
            .unwrap_or_else(|e| panic!("starting {name}: {e} ({INSTALL})"));
        self.daemons.push((name, child));
    }

    /// Waits until `ready` holds, or panics after `limit` with the logs.
    fn wait(&mut self, what: &str, limit: Duration, mut ready: impl FnMut(&Self) -> bool) {
        let t0 = Instant::now();
        while !ready(self) {
            let exited = self
                .daemons
                .iter_mut()
                .find_map(|(name, c)| c.try_wait().ok().flatten().map(|st| (*name, st)));
            if let Some((name, st)) = exited {
                panic!(
                    "{name} exited ({st}) while waiting for {what}{}",
                    self.logs()
                );
            }
            assert!(
                t0.elapsed() < limit,
                "{what}: not within {limit:?}{}",
                self.logs()
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    /// `scontrol show job -o ID`: the state of each of its jobs (one per array task).
    fn states(&self, id: &str) -> Vec<(String, String)> {
        let o = self
            .client("scontrol")
            .args(["show", "job", "-o", id])
            .output()
            .expect("scontrol runs");
        let field = |line: &str, k: &str| {
            line.split_whitespace()
                .find_map(|w| w.strip_prefix(k))
                .unwrap_or("?")
                .to_string()
        };
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .filter(|l| l.contains("JobState="))
            .map(|l| (field(l, "JobState="), field(l, "Reason=")))
            .collect()
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for j in &self.jobs {
            let _ = self
                .client("scancel")
                .arg(j)
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status();
        }
        // Stop in reverse order: SIGTERM (they clean up), then SIGKILL after 10 s.
        for (_, c) in self.daemons.iter_mut().rev() {
            let _ = Command::new("kill")
                .args(["-TERM", &c.id().to_string()])
                .status();
            let t0 = Instant::now();
            while matches!(c.try_wait(), Ok(None)) && t0.elapsed() < Duration::from_secs(10) {
                std::thread::sleep(Duration::from_millis(50));
            }
            let _ = c.kill();
            let _ = c.wait();
        }
        if std::thread::panicking() {
            eprintln!("slurm test: its folder is kept: {}", self.dir.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// Starts munged, slurmctld and slurmd in a fresh folder (under the system's
/// temporary folder: MUNGE's socket path must stay short).
fn cluster() -> Cluster {
    let uid = Command::new("id").arg("-u").output().expect("id runs");
    assert_eq!(
        String::from_utf8_lossy(&uid.stdout).trim(),
        "0",
        "the Slurm test starts slurmd, which runs jobs as their user: it needs root (CI runs as root)"
    );
    let node = Command::new(tool("slurmd"))
        .arg("-C")
        .output()
        .unwrap_or_else(|e| panic!("slurmd -C: {e} ({INSTALL})"));
    let node = String::from_utf8_lossy(&node.stdout)
        .lines()
        .next()
        .filter(|l| l.starts_with("NodeName="))
        .unwrap_or_else(|| panic!("slurmd -C printed no NodeName line: {}", text(&node)))
        .to_string();
    let host = node
        .split_whitespace()
        .next()
        .and_then(|w| w.strip_prefix("NodeName="))
        .unwrap()
        .to_string();
    let dir = std::env::temp_dir().join(format!("hil-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for d in ["munge", "state", "spool", "log"] {
        std::fs::create_dir_all(dir.join(d)).unwrap();
    }
    let mut c = Cluster {
        conf: dir.join("slurm.conf"),
        dir: dir.clone(),
        daemons: Vec::new(),
        jobs: Vec::new(),
    };
    let key = dir.join("munge/munge.key");
    let o = Command::new(tool("mungekey"))
        .args(["--create", "--bits", "1024", "--keyfile"])
        .arg(&key)
        .output()
        .unwrap_or_else(|e| panic!("mungekey: {e} ({INSTALL})"));
    assert!(o.status.success(), "mungekey: {}", text(&o));
    let socket = dir.join("munge/munge.socket");
    let p = |s: &str| dir.join(s).display().to_string();
    // --force: munged refuses a key or socket folder it finds too open (a
    // temporary folder) unless forced; nothing else reaches it.
    c.start(
        "munged",
        Command::new(tool("munged"))
            .args(["--foreground", "--force"])
            .arg(format!("--socket={}", socket.display()))
            .arg(format!("--key-file={}", key.display()))
            .arg(format!("--pid-file={}", p("munge/munged.pid")))
            .arg(format!("--seed-file={}", p("munge/munged.seed")))
            .arg(format!("--log-file={}", p("log/munged.log"))),
    );
    c.wait("munged's socket", Duration::from_secs(20), |_| {
        socket.exists()
    });
    let (ctld_port, d_port) = (free_port(), free_port());
    let conf = format!(
        "# Generated by hil/tests/slurm.rs: one node, this machine, localhost only.
ClusterName=hiltest
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={d_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={socket}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
StateSaveLocation={state}
SlurmdSpoolDir={spool}
SlurmctldPidFile={ctld_pid}
SlurmdPidFile={d_pid}
SlurmctldLogFile={ctld_log}
SlurmdLogFile={d_log}
{node} NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=hil Nodes={host} Default=YES MaxTime=10 State=UP
",
        socket = socket.display(),
        state = p("state"),
        spool = p("spool"),
        ctld_pid = p("slurmctld.pid"),
        d_pid = p("slurmd.pid"),
        ctld_log = p("log/slurmctld.log"),
        d_log = p("log/slurmd.log"),
    );
    // slurmd -C also prints UpTime=..., which is not a node parameter.
    let conf: String = conf
        .lines()
        .map(|l| {
            l.split_whitespace()
                .filter(|w| !w.starts_with("UpTime="))
                .collect::<Vec<_>>()
                .join(" ")
                + "\n"
        })
        .collect();
    std::fs::write(&c.conf, conf).unwrap();
    let conf_path = c.conf.clone();
    c.start(
        "slurmctld",
        Command::new(tool("slurmctld"))
            .args(["-D", "-i", "-f"])
            .arg(&conf_path),
    );
    c.start(
        "slurmd",
        Command::new(tool("slurmd"))
            .args(["-D", "-f"])
            .arg(&conf_path),
    );
    c.wait("the node to be idle", Duration::from_secs(60), |c| {
        c.client("sinfo")
            .args(["-h", "-o", "%t"])
            .output()
            .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "idle")
    });
    c
}

fn hil_ok(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_hil"))
        .args(args)
        .output()
        .expect("the hil binary runs");
    assert!(o.status.success(), "hil {args:?}: {}", text(&o));
    text(&o)
}

#[test]
fn a_two_task_array_and_its_merge_equal_the_unsharded_sweep() {
    let t0 = Instant::now();
    let mut c = cluster();
    eprintln!(
        "slurm test: daemons up in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    let whole = c.dir.join("whole");
    let array = c.dir.join("array");
    let mut args = vec!["sweep", "--quiet", "--out", whole.to_str().unwrap()];
    args.extend_from_slice(&GRID);
    hil_ok(&args);

    let submit = Path::new(env!("CARGO_MANIFEST_DIR")).join("../contrib/slurm/submit.sh");
    let o = c
        .client("bash")
        .arg(&submit)
        .arg("2")
        .arg(&array)
        .args(GRID)
        .env("HIL", env!("CARGO_BIN_EXE_hil"))
        // A Kubernetes index of the machine running the suite would reach the
        // jobs and (rightly) disagree with Slurm's.
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .expect("bash runs");
    assert!(o.status.success(), "submit.sh: {}{}", text(&o), c.logs());
    let ids: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .split_whitespace()
        .map(str::to_string)
        .collect();
    assert_eq!(ids.len(), 2, "submit.sh printed {:?}", text(&o));
    c.jobs = ids.clone();
    let (array_job, merge_job) = (ids[0].clone(), ids[1].clone());

    let mut last = Vec::new();
    c.wait("the merge job to end", Duration::from_secs(180), |c| {
        last = c.states(&merge_job);
        let stuck = last
            .iter()
            .any(|(s, r)| s == "PENDING" && r.contains("DependencyNeverSatisfied"));
        let ended = last.iter().all(|(s, _)| {
            !matches!(
                s.as_str(),
                "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING"
            )
        });
        stuck || (!last.is_empty() && ended)
    });
    let tasks = c.states(&array_job);
    assert_eq!(
        tasks.len(),
        2,
        "the array has 2 tasks: {tasks:?}{}",
        c.logs()
    );
    assert!(
        tasks.iter().all(|(s, _)| s == "COMPLETED") && last.iter().all(|(s, _)| s == "COMPLETED"),
        "array {tasks:?}, merge {last:?}{}",
        c.logs()
    );
    for i in 0..2 {
        let t = array.join(format!("shard-{i}-of-2")).join("sweep.csv");
        let rows = std::fs::read_to_string(&t)
            .unwrap_or_else(|e| panic!("{}: {e}{}", t.display(), c.logs()))
            .lines()
            .count();
        assert_eq!(rows, 3, "{}: header and 2 rows", t.display());
    }
    let merged = std::fs::read(array.join("sweep.csv")).expect("the merge wrote sweep.csv");
    let direct = std::fs::read(whole.join("sweep.csv")).unwrap();
    assert_eq!(
        String::from_utf8_lossy(&merged),
        String::from_utf8_lossy(&direct),
        "the merged table equals the unsharded one"
    );
    assert_eq!(merged, direct);
    assert!(c.log("slurmd.log").contains("started"), "{}", c.logs());
    eprintln!("slurm test: {:.1} s in all", t0.elapsed().as_secs_f64());
}
