//! Making the domain's config iceoryx2's *global* config, for the one place iceoryx2 0.10
//! falls back to it.
//!
//! A node that was SIGKILLed while it was being created, or while another process cleaned it
//! up, can be left without its details file. iceoryx2 0.10 still lists it (dead), but
//! `DeadNodeView::remove_stale_resources` then cleans it with `Config::global_config()`
//! instead of the node's own config (`node/mod.rs`: `if let Some(d) = self.details() { d.config() }
//! else { Config::global_config() }`): the default domain (`iox2_`, `/tmp/iceoryx2/`), where
//! the node does not exist. The cleanup fails every time and the dead node's files stay for
//! ever (the fault-injection test found 42 such nodes after ten minutes). With this process's
//! domain as the global config, the same cleanup finds and removes them.
//!
//! iceoryx2 sets its global config once per process and only from a file: the domain's
//! config is written to a private temporary file, loaded, and the file removed. The first
//! domain of a process wins (a process of this project joins one domain; tests that open
//! several get the first one's).

use iceoryx2::config::Config;
use iceoryx2::prelude::{FilePath, SemanticString};

use crate::settings::IpcSettings;

/// Why the domain's config could not become the global one.
#[derive(Debug, thiserror::Error)]
pub enum GlobalConfigError {
    /// The config could not be written as TOML.
    #[error("writing the iceoryx2 config as TOML")]
    Serialize(#[source] toml::ser::Error),
    /// The temporary file could not be written or removed.
    #[error("temporary iceoryx2 config file {path}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// iceoryx2 refused the file.
    #[error("iceoryx2 did not load its global config from {path}: {reason}")]
    Load {
        /// The file.
        path: std::path::PathBuf,
        /// iceoryx2's reason.
        reason: String,
    },
}

/// [`adopt_as_global_config`] once per process (later calls do nothing); a failure is logged,
/// not returned: it only costs the cleanup of detail-less dead nodes.
pub fn adopt_once(settings: &IpcSettings) {
    static ADOPTED: std::sync::OnceLock<()> = std::sync::OnceLock::new();
    ADOPTED.get_or_init(|| match adopt_as_global_config(settings) {
        Ok(true) => {}
        Ok(false) => tracing::debug!(
            "iceoryx2's global config was set up before this domain's ({}): dead nodes without \
             details are cleaned in that one",
            settings.prefix()
        ),
        Err(e) => tracing::warn!("dead nodes without details cannot be cleaned: {e}"),
    });
}

/// Makes `settings`' config iceoryx2's global config if no global config was set up yet in
/// this process. Returns whether the global config is now this domain's.
pub fn adopt_as_global_config(settings: &IpcSettings) -> Result<bool, GlobalConfigError> {
    static SEQUENCE: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let text = toml::to_string(settings.config()).map_err(GlobalConfigError::Serialize)?;
    let n = SEQUENCE.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = std::env::temp_dir().join(format!(
        "edm-iceoryx2-global-{}-{n}.toml",
        std::process::id()
    ));
    let io = |source| GlobalConfigError::Io {
        path: path.clone(),
        source,
    };
    write_private(&path, text.as_bytes()).map_err(io)?;
    let loaded = FilePath::new(path.as_os_str().as_encoded_bytes())
        .map_err(|e| format!("{e:?}"))
        .and_then(|file| {
            Config::setup_global_config_from_file(&file).map_err(|e| format!("{e:?}"))
        });
    let removed = std::fs::remove_file(&path);
    let global = loaded.map_err(|reason| GlobalConfigError::Load {
        path: path.clone(),
        reason,
    })?;
    removed.map_err(io)?;
    Ok(global == settings.config())
}

/// Writes `bytes` to a new file only the owner can read.
fn write_private(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    use std::os::unix::fs::OpenOptionsExt;
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(path)?;
    file.write_all(bytes)
}
