//! What every edm binary (`edm-disturbance`, `edm-sim`, `edm-planner`, `edm`) does at start
//! and exit, written once: logging to stderr filtered by `RUST_LOG`, the command-line options
//! that choose the iceoryx2 domain, releasing that domain, and the error exit (the error's
//! whole context chain, once, on stderr).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use edm_ipc::IpcSettings;

/// Which iceoryx2 domain to use (see `configs/iceoryx2.toml`): options over the environment
/// (`EDM_IPC_PREFIX`, `EDM_IPC_ROOT`, `EDM_IPC_CONFIG`) over the built-in config.
#[derive(Debug, Clone, Default, Args)]
pub struct IpcDomainArgs {
    /// iceoryx2 file prefix (isolates /dev/shm); default from EDM_IPC_PREFIX or the built-in
    /// config.
    #[arg(long)]
    pub ipc_prefix: Option<String>,
    /// iceoryx2 root path; default from EDM_IPC_ROOT or the built-in config.
    #[arg(long)]
    pub ipc_root: Option<PathBuf>,
}

impl IpcDomainArgs {
    /// The iceoryx2 settings: built-in config, then the environment, then these options.
    pub fn settings(&self) -> anyhow::Result<IpcSettings> {
        let mut builder = IpcSettings::builder()
            .env_overrides()
            .context("iceoryx2 settings from the environment")?;
        if let Some(p) = &self.ipc_prefix {
            builder = builder.prefix(p.clone());
        }
        if let Some(r) = &self.ipc_root {
            builder = builder.root_path(r.clone());
        }
        builder.build().context("iceoryx2 settings")
    }
}

/// After the process dropped its node: the last process of a domain removes iceoryx2's node
/// counter, so nothing stays in /dev/shm. A failure is logged at debug level only (another
/// process may still be using the domain).
pub fn release_domain(settings: &IpcSettings) {
    if let Err(e) = edm_ipc::release_domain_if_unused(settings) {
        tracing::debug!("releasing the iceoryx2 domain: {}", error_chain(&e));
    }
}

/// Logs to stderr with `RUST_LOG`'s filter, or `default_level` (e.g. "info") without one.
pub fn init_logging(default_level: &str) {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default_level)),
        )
        .with_writer(std::io::stderr)
        .init();
}

/// An error and its causes on one line, `what failed: why: why`, each once (what the exit
/// prints; for logs and messages that carry an error outside an `anyhow` chain).
pub fn error_chain(error: &(dyn std::error::Error + 'static)) -> String {
    let mut line = error.to_string();
    let mut cause = error.source();
    while let Some(c) = cause {
        line.push_str(": ");
        line.push_str(&c.to_string());
        cause = c.source();
    }
    line
}

/// The exit of a binary named `program`: success, or the error with its context chain
/// printed once on stderr (`program: error: …`, one line) and exit code 1.
pub fn exit_code(program: &str, result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{program}: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_options_override_the_environment_and_the_built_in_config() {
        let args = IpcDomainArgs {
            ipc_prefix: Some("edmproc_".into()),
            ipc_root: Some(PathBuf::from("/tmp/edm-process-test/")),
        };
        let s = args.settings().expect("valid settings");
        assert_eq!(s.prefix(), "edmproc_");
        assert_eq!(
            s.root_path(),
            std::path::Path::new("/tmp/edm-process-test/")
        );
        let default = IpcDomainArgs::default()
            .settings()
            .expect("built-in settings");
        assert_ne!(default.prefix(), "edmproc_");
    }

    #[derive(Debug, thiserror::Error)]
    #[error("outer")]
    struct Outer(#[source] std::io::Error);

    #[test]
    fn the_chain_names_each_cause_once() {
        let e = Outer(std::io::Error::other("inner"));
        assert_eq!(error_chain(&e), "outer: inner");
        let anyhow_line = format!(
            "{:#}",
            anyhow::Error::new(Outer(std::io::Error::other("inner")))
        );
        assert_eq!(
            error_chain(&e),
            anyhow_line,
            "the same line as the exit prints"
        );
    }

    #[test]
    fn a_bad_prefix_is_an_error_not_a_panic() {
        let args = IpcDomainArgs {
            ipc_prefix: Some("has/a/slash".into()),
            ipc_root: None,
        };
        assert!(args.settings().is_err());
    }
}
