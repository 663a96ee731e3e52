//! The command-line options every process of a pipeline shares, and a binary's model.

use anyhow::Context;
use clap::Args;
use edm_ipc::IpcSettings;
use edm_model::Model;
use edm_process::IpcDomainArgs;

/// The topic namespace (`edm/<prefix>/…`) when none is given.
pub const DEFAULT_PREFIX: &str = "default";

/// Which pipeline to join or talk to: its topic namespace and its iceoryx2 domain.
#[derive(Debug, Clone, Args)]
pub struct PipelineArgs {
    /// Namespace of the pipeline's topics (edm/<prefix>/…); every process of one pipeline
    /// uses the same.
    #[arg(long, default_value = DEFAULT_PREFIX)]
    pub prefix: String,
    #[command(flatten)]
    pub ipc: IpcDomainArgs,
}

impl PipelineArgs {
    /// The iceoryx2 settings: built-in config, environment, then these options.
    pub fn settings(&self) -> anyhow::Result<IpcSettings> {
        self.ipc.settings()
    }

    /// One line for the start-up log: the topic prefix and the iceoryx2 domain.
    pub fn describe(&self, settings: &IpcSettings) -> String {
        format!(
            "prefix {}, iceoryx2 {:?} prefix {} root {}",
            self.prefix,
            settings.source(),
            settings.prefix(),
            settings.root_path().display()
        )
    }

    /// Logs the start-up line of a model-serving process: the model and the pipeline.
    pub fn log_model_and_domain(&self, model: &Model, settings: &IpcSettings) {
        tracing::info!(
            "model {} ({} joints), {}",
            model.name(),
            model.dof(),
            self.describe(settings)
        );
    }
}

/// A binary's `--model` (a .toml or .urdf file, or a built-in name), its warnings logged.
pub fn load_model(spec: &str) -> anyhow::Result<Model> {
    let loaded = edm_model::builtin::resolve(spec).context("loading the model")?;
    for w in &loaded.warnings {
        tracing::warn!("{w}");
    }
    Ok(loaded.model)
}
