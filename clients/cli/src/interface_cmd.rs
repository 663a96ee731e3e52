//! `edm interface`: the pipeline's interface for clients in other languages, generated from
//! the code (JSON, markdown, C header), or `--write ROOT` to refresh the committed copies.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum InterfaceFormat {
    /// The machine-readable description (docs/interface.json).
    Json,
    /// The document for humans (docs/INTERFACE.md).
    Markdown,
    /// A C11 header with structs, capacities, codes and layout asserts (clients/c/edm_msgs.h).
    CHeader,
}

#[derive(Debug, Args)]
pub(crate) struct InterfaceArgs {
    /// What to print on stdout.
    #[arg(long, value_enum, default_value_t = InterfaceFormat::Markdown)]
    format: InterfaceFormat,
    /// Instead of printing, write docs/interface.json, docs/INTERFACE.md and
    /// clients/c/edm_msgs.h below this repository root.
    #[arg(long, value_name = "ROOT")]
    write: Option<PathBuf>,
}

pub(crate) fn run(args: InterfaceArgs) -> anyhow::Result<()> {
    let doc = edm_interface::interface().context("building the interface description")?;
    if let Some(root) = &args.write {
        anyhow::ensure!(
            root.join("Cargo.toml").is_file(),
            "--write {}: not a repository root (no Cargo.toml there)",
            root.display()
        );
        for (relative, text) in edm_interface::committed_files(&doc)? {
            let path = root.join(relative);
            if let Some(dir) = path.parent() {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
            }
            std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
            println!("wrote {}", path.display());
        }
        // The Python client's module is generated from the JSON by Python itself.
        println!(
            "now regenerate the Python client from it: cd {} && PYTHONPATH=clients/python/src \
             python -m edm_client.generate docs/interface.json (in a virtual environment with \
             iceoryx2, e.g. the tests' target/venv)",
            root.display()
        );
        return Ok(());
    }
    let text = match args.format {
        InterfaceFormat::Json => edm_interface::to_json(&doc)?,
        InterfaceFormat::Markdown => edm_interface::to_markdown(&doc),
        InterfaceFormat::CHeader => edm_interface::to_c_header(&doc),
    };
    std::io::stdout()
        .lock()
        .write_all(text.as_bytes())
        .context("writing to stdout")?;
    Ok(())
}
