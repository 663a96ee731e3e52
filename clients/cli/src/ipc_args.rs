//! Options shared by the commands that talk to a running pipeline.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use edm_ipc::IpcSettings;

/// Which pipeline to talk to.
#[derive(Debug, Clone, Args)]
pub(crate) struct PipelineArgs {
    /// Namespace of the pipeline's topics (edm/<prefix>/…), as given to the services.
    #[arg(long, default_value = "default")]
    pub prefix: String,
    /// iceoryx2 file prefix (default from EDM_IPC_PREFIX or the built-in config).
    #[arg(long)]
    pub ipc_prefix: Option<String>,
    /// iceoryx2 root path (default from EDM_IPC_ROOT or the built-in config).
    #[arg(long)]
    pub ipc_root: Option<PathBuf>,
}

impl PipelineArgs {
    /// The iceoryx2 settings: built-in config, environment, then these options.
    pub(crate) fn settings(&self) -> anyhow::Result<IpcSettings> {
        let mut builder = IpcSettings::builder().env_overrides()?;
        if let Some(p) = &self.ipc_prefix {
            builder = builder.prefix(p.clone());
        }
        if let Some(r) = &self.ipc_root {
            builder = builder.root_path(r.clone());
        }
        builder.build().context("iceoryx2 settings")
    }
}

/// After the command dropped its node: the last process of a domain removes iceoryx2's node
/// counter, so nothing stays in /dev/shm.
pub(crate) fn release(settings: &IpcSettings) {
    if let Err(e) = edm_ipc::release_domain_if_unused(settings) {
        tracing::debug!("releasing the iceoryx2 domain: {e}");
    }
}
