//! Writing a recording: one MCAP channel per topic (JSON messages, the topic's JSON Schema),
//! zstd-compressed chunks, the index and statistics in the summary, the metadata record.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use edm_msgs::Topic;

use crate::RecordingError;
use crate::codec::{Codec, describe_topic};
use crate::metadata::{METADATA_NAME, RecordingMetadata};
use crate::schema::{recording_schema, schema_name};

/// The MCAP profile of a recording (none of the well-known ones applies).
pub const PROFILE: &str = "edm";

/// The zstd level of the chunks: 1, the fastest positive level (zstd's default, 3, took
/// about half the writer's CPU time in `perf` at 1 kHz: `BENCHMARKS.md` §7).
pub const COMPRESSION_LEVEL: u32 = 1;

#[derive(Debug)]
struct Channel {
    id: u16,
    codec: Codec,
    sequence: u32,
}

/// An open recording.
pub struct RecordingWriter {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    channels: Vec<(Topic, Channel)>,
    json: Vec<u8>,
    messages: u64,
}

impl std::fmt::Debug for RecordingWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecordingWriter")
            .field("path", &self.path)
            .field("messages", &self.messages)
            .finish_non_exhaustive()
    }
}

/// What a finished recording holds.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct WriteSummary {
    /// Messages per topic, in the order the channels were added.
    pub messages: Vec<(Topic, u64)>,
    /// File size (bytes).
    pub bytes: u64,
}

impl RecordingWriter {
    /// Creates `path` with a channel for each of `topics` (stream topics; RPC services have
    /// no channel) and the metadata record.
    pub fn create(
        path: &Path,
        topics: &[Topic],
        metadata: &RecordingMetadata,
    ) -> Result<RecordingWriter, RecordingError> {
        let mcap_error = |source| RecordingError::Mcap {
            path: path.display().to_string(),
            source,
        };
        let file = File::create(path).map_err(|source| RecordingError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(COMPRESSION_LEVEL)
            // Compression in the writing thread itself: the mcap crate's default starts one
            // zstd worker per CPU at the caller's creation-time priority, which would compete
            // with a real-time loop on a small machine whatever class the writer runs at.
            .compression_threads(0)
            .profile(PROFILE)
            .library(concat!("edm-recording ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(mcap_error)?;
        let mut channels = Vec::new();
        for &topic in topics {
            let Some(desc) = describe_topic(topic) else {
                continue;
            };
            let schema = recording_schema(&desc);
            let schema_id = writer
                .add_schema(
                    schema_name(&desc),
                    "jsonschema",
                    schema.to_string().as_bytes(),
                )
                .map_err(mcap_error)?;
            let meta = BTreeMap::from([
                ("type".to_owned(), desc.name.to_owned()),
                ("prefix".to_owned(), metadata.prefix.clone()),
            ]);
            let id = writer
                .add_channel(schema_id, topic.suffix(), "json", &meta)
                .map_err(mcap_error)?;
            channels.push((
                topic,
                Channel {
                    id,
                    codec: Codec::new(desc),
                    sequence: 0,
                },
            ));
        }
        writer
            .write_metadata(&mcap::records::Metadata {
                name: METADATA_NAME.to_owned(),
                metadata: metadata.to_map(),
            })
            .map_err(mcap_error)?;
        Ok(RecordingWriter {
            path: path.to_owned(),
            writer,
            channels,
            json: Vec::with_capacity(16 * 1024),
            messages: 0,
        })
    }

    /// Writes one message of `topic` (its payload bytes) received at wall-clock
    /// `log_time_ns`, stamped `publish_time_ns` (wall clock). A topic without a channel is
    /// ignored.
    pub fn write(
        &mut self,
        topic: Topic,
        log_time_ns: u64,
        publish_time_ns: u64,
        payload: &[u8],
    ) -> Result<(), RecordingError> {
        let Some((_, channel)) = self.channels.iter_mut().find(|(t, _)| *t == topic) else {
            return Ok(());
        };
        self.json.clear();
        channel.codec.encode_into(payload, &mut self.json);
        channel.sequence = channel.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: channel.id,
            sequence: channel.sequence,
            log_time: log_time_ns,
            publish_time: publish_time_ns,
        };
        self.writer
            .write_to_known_channel(&header, &self.json)
            .map_err(|source| RecordingError::Mcap {
                path: self.path.display().to_string(),
                source,
            })?;
        self.messages += 1;
        Ok(())
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// Writes the last chunk, the summary (index, statistics) and the footer.
    pub fn finish(mut self) -> Result<WriteSummary, RecordingError> {
        let path = self.path.display().to_string();
        self.writer
            .finish()
            .map_err(|source| RecordingError::Mcap {
                path: path.clone(),
                source,
            })?;
        let messages = self
            .channels
            .iter()
            .map(|(t, c)| (*t, u64::from(c.sequence)))
            .collect();
        drop(self.writer);
        let bytes = std::fs::metadata(&self.path)
            .map(|m| m.len())
            .map_err(|source| RecordingError::Io { path, source })?;
        Ok(WriteSummary { messages, bytes })
    }
}
