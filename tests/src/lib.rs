//! Harness for end-to-end tests: each test gets its own iceoryx2 domain (prefix and root
//! path) and its own topic prefix, starts the real binaries in it, talks to them over
//! shared memory, and leaves nothing behind — children are killed and the domain's files
//! removed when the [`Pipeline`] drops, also when the test fails.
#![allow(clippy::unwrap_used)] // a harness for tests: failing loudly is the point

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use edm_ipc::testing::TestDomain;
use edm_ipc::{IpcNode, IpcSettings};

/// Binaries built (brought up to date) by this test process.
static BUILD_LOCK: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Path of a workspace binary in the profile this test was built with. The first call per
/// binary and test process runs `cargo build` for it (a no-op when it is up to date): when
/// only this package is tested, cargo does not rebuild the other packages' binaries, and a
/// stale binary would test old code.
pub fn binary(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    // target/<profile>/deps/<test>-<hash>
    let profile_dir = exe.parent().and_then(Path::parent).unwrap().to_path_buf();
    let path = profile_dir.join(name);
    let mut built = BUILD_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    if !built.contains(&name.to_owned()) {
        let release = profile_dir.file_name().is_some_and(|p| p == "release");
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(workspace_root())
            .args(["build", "--bin", name]);
        if release {
            cmd.arg("--release");
        }
        let status = cmd.status().unwrap();
        assert!(status.success(), "building {name} failed");
        built.push(name.to_owned());
    }
    path
}

/// A started binary.
#[derive(Debug)]
pub struct Process {
    pub name: String,
    child: Option<Child>,
    stdout_path: PathBuf,
    stderr_path: PathBuf,
}

impl Process {
    pub fn pid(&self) -> i32 {
        self.child.as_ref().map_or(0, |c| c.id() as i32)
    }

    /// Sends a signal (SIGTERM, SIGKILL, …).
    pub fn signal(&self, signal: i32) {
        // SAFETY: kill(2) on our own child's pid.
        unsafe {
            libc::kill(self.pid(), signal);
        }
    }

    /// Waits for the process to exit; returns its exit code (None: killed by a signal).
    pub fn wait(&mut self, timeout: Duration) -> Option<i32> {
        let child = self.child.as_mut().unwrap();
        let start = Instant::now();
        loop {
            if let Some(status) = child.try_wait().unwrap() {
                return status.code();
            }
            assert!(
                start.elapsed() < timeout,
                "{} did not exit within {timeout:?}; stderr:\n{}",
                self.name,
                self.stderr()
            );
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// True while the process runs.
    pub fn running(&mut self) -> bool {
        self.child
            .as_mut()
            .is_some_and(|c| c.try_wait().unwrap().is_none())
    }

    /// What it wrote to stdout so far.
    pub fn stdout(&self) -> String {
        std::fs::read_to_string(&self.stdout_path).unwrap_or_default()
    }

    /// What it wrote to stderr so far.
    pub fn stderr(&self) -> String {
        std::fs::read_to_string(&self.stderr_path).unwrap_or_default()
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take()
            && child.try_wait().ok().flatten().is_none()
        {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// An isolated pipeline: a domain, a topic prefix, the processes started in it.
#[derive(Debug)]
pub struct Pipeline {
    pub prefix: String,
    // Field order = drop order: processes first, then the domain's files.
    processes: Vec<Process>,
    log_dir: PathBuf,
    domain: TestDomain,
}

impl Pipeline {
    /// A fresh pipeline; `name` makes the topic prefix and the log directory readable.
    pub fn new(name: &str) -> Pipeline {
        let domain = TestDomain::new().unwrap();
        let log_dir = domain.settings().root_path().join("logs");
        std::fs::create_dir_all(&log_dir).unwrap();
        Pipeline {
            prefix: format!("{name}-{}", std::process::id()),
            processes: Vec::new(),
            log_dir,
            domain,
        }
    }

    pub fn settings(&self) -> &IpcSettings {
        self.domain.settings()
    }

    /// A node of this test in the pipeline's domain.
    pub fn node(&self, name: &str) -> IpcNode {
        IpcNode::create(name, self.settings()).unwrap()
    }

    /// Starts a workspace binary in this domain with `args` (stdout and stderr kept in files
    /// of the domain, for [`Process::stdout`] and failure messages). Returns its index for
    /// [`Pipeline::process`].
    pub fn spawn(&mut self, bin: &str, args: &[&str]) -> usize {
        let path = binary(bin);
        self.spawn_exe(bin, &path, args)
    }

    /// [`Pipeline::spawn`] of an executable outside this workspace (e.g. `edm-link`, built in
    /// its own workspace: its tests pass `env!("CARGO_BIN_EXE_edm-link")`), named `bin`.
    pub fn spawn_exe(&mut self, bin: &str, path: &Path, args: &[&str]) -> usize {
        let n = self.processes.len();
        let stdout_path = self.log_dir.join(format!("{n}-{bin}.stdout"));
        let stderr_path = self.log_dir.join(format!("{n}-{bin}.stderr"));
        let mut cmd = Command::new(path);
        cmd.args(args)
            .stdin(Stdio::null())
            .stdout(std::fs::File::create(&stdout_path).unwrap())
            .stderr(std::fs::File::create(&stderr_path).unwrap())
            .env("RUST_LOG", "info");
        for (k, v) in self.domain.env() {
            cmd.env(k, v);
        }
        let child = cmd
            .spawn()
            .unwrap_or_else(|e| panic!("starting {}: {e}", path.display()));
        self.processes.push(Process {
            name: bin.to_owned(),
            child: Some(child),
            stdout_path,
            stderr_path,
        });
        n
    }

    pub fn process(&mut self, index: usize) -> &mut Process {
        &mut self.processes[index]
    }

    /// The domain's files now (without iceoryx2's node counter).
    pub fn leftovers(&self) -> edm_ipc::IpcFiles {
        self.domain.leftovers().unwrap()
    }

    /// Every file of the domain now, node counter included.
    pub fn all_files(&self) -> edm_ipc::IpcFiles {
        self.settings().list_files().unwrap()
    }
}

/// iceoryx2 0.10's remnant of a node two processes cleaned at once, or one SIGKILLed while it
/// was being created: node files without details (no process named), seen as an `undefined`
/// or a `dead` node that no dead-node cleanup removes again; `edm cleanup` does
/// (RELIABILITY.md).
pub fn is_detailless_remnant(node: &edm_ipc::NodeInfo) -> bool {
    node.pid.is_none()
        && matches!(
            node.liveness,
            edm_ipc::NodeLiveness::Undefined | edm_ipc::NodeLiveness::Dead
        )
}

/// Polls `condition` every 5 ms until it holds or `timeout` passes; returns whether it held.
pub fn wait_until(timeout: Duration, mut condition: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < timeout {
        if condition() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    condition()
}
