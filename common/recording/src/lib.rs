//! Recordings of a pipeline in MCAP (<https://mcap.dev>), which Foxglove and the `mcap`
//! tools open.
//!
//! - [`codec`]: messages as JSON with unit-carrying keys, driven by the message
//!   descriptions (`edm_msgs::describe`, the interface document's source);
//! - [`schema`]: the JSON Schema of each channel (the interface document's, keys renamed);
//! - [`metadata`]: the metadata record (model text and SHA-256, service configuration,
//!   versions, command line, clock offset);
//! - [`writer`] / [`reader`]: one channel per topic, zstd chunks, index, statistics;
//! - [`check`]: the bit-for-bit replay check through the disturbance service's cycle;
//! - [`gaps`]: samples missed, counted from sequence numbers.
//!
//! Times in a recording are wall-clock nanoseconds since the Unix epoch: `log_time` when the
//! recorder received a message, `publish_time` the message's own `CLOCK_MONOTONIC` stamp
//! plus the clock offset measured at the start (see [`metadata::RecordingMetadata`]).

pub mod check;
pub mod codec;
pub mod gaps;
pub mod metadata;
pub mod reader;
pub mod schema;
pub mod writer;

pub use check::{CheckError, CheckReport, Difference, check};
pub use codec::{Codec, DecodeError};
pub use metadata::{ConfigSource, ModelSource, RecordingMetadata, SourceError};
pub use reader::{Recording, Stamped};
pub use writer::{RecordingWriter, WriteSummary};

/// Why a recording could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    #[error("{path}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: MCAP")]
    Mcap {
        path: String,
        #[source]
        source: mcap::McapError,
    },
    #[error("{path}: no summary section (the recording was not finished)")]
    NoSummary { path: String },
    #[error("{path}: a message on {topic} is not JSON")]
    Json {
        path: String,
        topic: String,
        #[source]
        source: serde_json::Error,
    },
    #[error("{path}")]
    Decode {
        path: String,
        #[source]
        source: DecodeError,
    },
}
