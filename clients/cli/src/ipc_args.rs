//! Options shared by the commands that talk to a running pipeline: the services' own
//! [`edm_service::PipelineArgs`] (`--prefix`, `--ipc-prefix`, `--ipc-root`).

use edm_ipc::IpcSettings;
pub(crate) use edm_service::PipelineArgs;

/// After the command dropped its node: the last process of a domain removes iceoryx2's node
/// counter, so nothing stays in /dev/shm.
pub(crate) fn release(settings: &IpcSettings) {
    edm_process::release_domain(settings);
}
