//! The services `edm bench latency` starts itself: pinned to a CPU before they run, stopped
//! (SIGTERM, then waited for) when dropped.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::Context;

/// A started service; stopped on drop.
#[derive(Debug)]
pub(crate) struct Service {
    name: String,
    child: Child,
}

impl Service {
    /// Starts `path args…` with stdout discarded and stderr in `log`, on `cpu` if given (the
    /// affinity is set in the child before `exec`, so every thread it starts inherits it).
    pub(crate) fn start(
        path: &Path,
        args: &[&str],
        env: &[(&str, &str)],
        cpu: Option<usize>,
        log: &Path,
    ) -> anyhow::Result<Service> {
        let mut command = Command::new(path);
        command
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(log)?)
            .env("RUST_LOG", "warn");
        for (k, v) in env {
            command.env(k, v);
        }
        if let Some(cpu) = cpu {
            use std::os::unix::process::CommandExt;
            // SAFETY: the closure runs in the forked child before exec and calls only
            // sched_setaffinity (async-signal-safe) on a stack-local CPU set.
            unsafe {
                command.pre_exec(move || pin_current(cpu).map_err(std::io::Error::other));
            }
        }
        let child = command
            .spawn()
            .with_context(|| format!("starting {}", path.display()))?;
        Ok(Service {
            name: path.display().to_string(),
            child,
        })
    }

    /// Whether it has exited (its status then).
    pub(crate) fn exited(&mut self) -> Option<std::process::ExitStatus> {
        self.child.try_wait().ok().flatten()
    }
}

impl Drop for Service {
    fn drop(&mut self) {
        // SAFETY: kill(2) on our own child.
        unsafe {
            libc::kill(self.child.id() as i32, libc::SIGTERM);
        }
        let deadline = Instant::now() + Duration::from_secs(5);
        loop {
            match self.child.try_wait() {
                Ok(Some(_)) => break,
                Ok(None) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(10))
                }
                _ => {
                    eprintln!("{} did not stop; killing it", self.name);
                    let _ = self.child.kill();
                    let _ = self.child.wait();
                    break;
                }
            }
        }
    }
}

/// Pins the calling thread (and what it starts later) to `cpu`.
pub(crate) fn pin_current(cpu: usize) -> Result<(), String> {
    if cpu >= libc::CPU_SETSIZE as usize {
        return Err(format!("CPU {cpu} is out of range"));
    }
    // SAFETY: a zeroed cpu_set_t is the empty set; CPU_SET writes inside it (cpu checked
    // above); sched_setaffinity reads it for the calling thread (pid 0).
    let rc = unsafe {
        let mut set: libc::cpu_set_t = core::mem::zeroed();
        libc::CPU_SET(cpu, &mut set);
        libc::sched_setaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), &set)
    };
    if rc == 0 {
        Ok(())
    } else {
        Err(format!(
            "pinning to CPU {cpu}: {}",
            std::io::Error::last_os_error()
        ))
    }
}

/// A binary next to this `edm` (the workspace's target directory).
pub(crate) fn sibling(name: &str) -> anyhow::Result<PathBuf> {
    let exe = std::env::current_exe().context("locating edm")?;
    let path = exe
        .parent()
        .map(|d| d.join(name))
        .unwrap_or_else(|| PathBuf::from(name));
    anyhow::ensure!(
        path.exists(),
        "{} not found next to edm: build it first (cargo build --release --bin {name})",
        path.display()
    );
    Ok(path)
}
