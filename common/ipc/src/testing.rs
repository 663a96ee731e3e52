//! Isolated iceoryx2 domains for tests (this crate's and the services'), so that tests can
//! run in parallel and leave nothing behind.

use core::sync::atomic::{AtomicU32, Ordering};
use std::path::PathBuf;

use crate::cleanup::{CleanupError, IpcFiles};
use crate::settings::{ConfigError, ENV_PREFIX, ENV_ROOT_PATH, IpcSettings};

static COUNTER: AtomicU32 = AtomicU32::new(0);

/// A unique iceoryx2 domain (prefix `edmt<pid>x<n>_`, root path
/// `<tmp>/edm-ipc/<pid>-<n>`) built from the embedded config. Dropping it removes every
/// file of the domain and the whole root directory, also when the test failed (the guard
/// is dropped during unwinding).
#[derive(Debug)]
pub struct TestDomain {
    settings: IpcSettings,
}

impl TestDomain {
    /// A fresh domain; any leftovers of an earlier process with the same pid are removed.
    pub fn new() -> Result<Self, ConfigError> {
        let pid = std::process::id();
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let root: PathBuf = std::env::temp_dir()
            .join("edm-ipc")
            .join(format!("{pid}-{n}"));
        let settings = IpcSettings::builder()
            .prefix(format!("edmt{pid}x{n}_"))
            .root_path(root)
            .build()?;
        // A recycled pid could meet files of a crashed earlier run.
        let _ = settings.remove_files();
        Ok(Self { settings })
    }

    /// The domain's settings.
    pub fn settings(&self) -> &IpcSettings {
        &self.settings
    }

    /// Environment for a child process that reads its settings with
    /// `IpcSettingsBuilder::env_overrides` (joins this domain).
    pub fn env(&self) -> [(&'static str, String); 2] {
        [
            (ENV_PREFIX, self.settings.prefix().to_owned()),
            (
                ENV_ROOT_PATH,
                self.settings.root_path().to_string_lossy().into_owned(),
            ),
        ]
    }

    /// Files of this domain that exist now, without iceoryx2's persistent node counter:
    /// empty once every node and port of the domain was dropped cleanly.
    pub fn leftovers(&self) -> Result<IpcFiles, CleanupError> {
        Ok(self.settings.list_files()?.without_node_counter())
    }
}

impl Drop for TestDomain {
    fn drop(&mut self) {
        let _ = self.settings.remove_files();
        // The root path belongs to this domain alone: also remove what the test put there.
        let _ = std::fs::remove_dir_all(self.settings.root_path());
    }
}
