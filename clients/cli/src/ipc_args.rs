//! Options shared by the commands that talk to a running pipeline.

use clap::Args;
use edm_ipc::IpcSettings;
use edm_process::IpcDomainArgs;

/// Which pipeline to talk to.
#[derive(Debug, Clone, Args)]
pub(crate) struct PipelineArgs {
    /// Namespace of the pipeline's topics (edm/<prefix>/…), as given to the services.
    #[arg(long, default_value = "default")]
    pub prefix: String,
    #[command(flatten)]
    pub ipc: IpcDomainArgs,
}

impl PipelineArgs {
    /// The iceoryx2 settings: built-in config, environment, then these options.
    pub(crate) fn settings(&self) -> anyhow::Result<IpcSettings> {
        self.ipc.settings()
    }
}

/// After the command dropped its node: the last process of a domain removes iceoryx2's node
/// counter, so nothing stays in /dev/shm.
pub(crate) fn release(settings: &IpcSettings) {
    edm_process::release_domain(settings);
}
