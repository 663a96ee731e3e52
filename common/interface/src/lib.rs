//! The pipeline's interface for processes in other languages, generated from the code.
//!
//! [`interface`] assembles the [`Interface`] document — every topic and RPC service with
//! its QoS, event service and headers, every payload's fields (offsets and sizes from the
//! types, see `edm_msgs::describe`), the code tables, the iceoryx2 settings and the rules a
//! client must follow. [`to_json`], [`to_markdown`] and [`to_c_header`] render it; the
//! committed copies are `docs/interface.json`, `docs/INTERFACE.md` and
//! `clients/c/edm_msgs.h` (tests fail when they are stale: [`REGENERATE`]).

mod assemble;
mod c_header;
mod markdown;
pub mod model;
mod rules;
mod schema;

pub use assemble::{NAMESPACE, interface};
pub use c_header::to_c_header;
pub use markdown::to_markdown;
pub use model::Interface;
pub use schema::json_schema;

/// Version of the document's structure.
pub const FORMAT_VERSION: u32 = 1;

/// The command that rewrites the committed files (run from the repository root).
pub const REGENERATE: &str = "cargo run -p edm-cli -- interface --write .";

/// Default topic namespace of the services' `--prefix`.
pub const DEFAULT_NAMESPACE: &str = "default";

/// `subscriber_max_borrowed_samples` every stream is created with: `edm_ipc::stream`'s
/// builder value itself (`tests/live_qos.rs` reads it back from a live service).
pub const STREAM_MAX_BORROWED_SAMPLES: usize = edm_ipc::SUBSCRIBER_MAX_BORROWED_SAMPLES;
/// Safe overflow of every stream (as above).
pub const STREAM_SAFE_OVERFLOW: bool = edm_ipc::SAFE_OVERFLOW;

/// Committed outputs, relative to the repository root.
pub const JSON_PATH: &str = "docs/interface.json";
pub const MARKDOWN_PATH: &str = "docs/INTERFACE.md";
pub const C_HEADER_PATH: &str = "clients/c/edm_msgs.h";

/// Why the interface could not be built or rendered.
#[derive(Debug, thiserror::Error)]
pub enum InterfaceError {
    #[error("loading the embedded iceoryx2 config")]
    Ipc(#[from] edm_ipc::ConfigError),
    #[error("loading the disturbance service's built-in config")]
    Service(#[from] edm_disturbance::config::ConfigError),
    #[error("writing the JSON")]
    Json(#[from] serde_json::Error),
}

/// The document as pretty JSON (ends in a newline).
pub fn to_json(doc: &Interface) -> Result<String, InterfaceError> {
    let mut text = serde_json::to_string_pretty(doc)?;
    text.push('\n');
    Ok(text)
}

/// Parses a document written by [`to_json`].
pub fn from_json(text: &str) -> Result<Interface, InterfaceError> {
    Ok(serde_json::from_str(text)?)
}

/// The three committed files: (path relative to the repository root, contents).
pub fn committed_files(doc: &Interface) -> Result<[(&'static str, String); 3], InterfaceError> {
    Ok([
        (JSON_PATH, to_json(doc)?),
        (MARKDOWN_PATH, to_markdown(doc)),
        (C_HEADER_PATH, to_c_header(doc)),
    ])
}
