//! Reading a recording back: its metadata and its messages, as JSON or as payloads.

use std::collections::BTreeMap;
use std::path::Path;

use edm_bus::Message;
use edm_msgs::Topic;
use serde_json::Value;

use crate::RecordingError;
use crate::codec::Codec;
use crate::metadata::{METADATA_NAME, RecordingMetadata};

/// A message of a recording with its times (wall clock, ns since the Unix epoch).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stamped<T> {
    pub log_time_ns: u64,
    pub publish_time_ns: u64,
    pub value: T,
}

/// A recording in memory.
#[derive(Debug)]
pub struct Recording {
    path: String,
    data: Vec<u8>,
    metadata: RecordingMetadata,
}

impl Recording {
    /// Reads `path` (the whole file) and its metadata record.
    pub fn open(path: &Path) -> Result<Recording, RecordingError> {
        let name = path.display().to_string();
        let data = std::fs::read(path).map_err(|source| RecordingError::Io {
            path: name.clone(),
            source,
        })?;
        let mcap_error = |source| RecordingError::Mcap {
            path: name.clone(),
            source,
        };
        let summary = mcap::read::Summary::read(&data)
            .map_err(mcap_error)?
            .ok_or_else(|| RecordingError::NoSummary { path: name.clone() })?;
        let mut map = BTreeMap::new();
        for index in summary
            .metadata_indexes
            .iter()
            .filter(|i| i.name == METADATA_NAME)
        {
            map = mcap::read::metadata(&data, index)
                .map_err(mcap_error)?
                .metadata;
        }
        Ok(Recording {
            metadata: RecordingMetadata::from_map(&map),
            path: name,
            data,
        })
    }

    pub fn metadata(&self) -> &RecordingMetadata {
        &self.metadata
    }

    /// The file it was read from.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Every message in file order: (topic name, log time, publish time, JSON text).
    pub fn for_each_message(
        &self,
        mut f: impl FnMut(&str, u64, u64, &[u8]) -> Result<(), RecordingError>,
    ) -> Result<(), RecordingError> {
        let stream =
            mcap::MessageStream::new(&self.data).map_err(|source| RecordingError::Mcap {
                path: self.path.clone(),
                source,
            })?;
        for message in stream {
            let m = message.map_err(|source| RecordingError::Mcap {
                path: self.path.clone(),
                source,
            })?;
            f(&m.channel.topic, m.log_time, m.publish_time, &m.data)?;
        }
        Ok(())
    }

    /// The messages of `topic` as JSON, in file order.
    pub fn json(&self, topic: Topic) -> Result<Vec<Stamped<Value>>, RecordingError> {
        let mut out = Vec::new();
        self.for_each_message(|name, log, publish, data| {
            if name == topic.suffix() {
                let value =
                    serde_json::from_slice(data).map_err(|source| RecordingError::Json {
                        path: self.path.clone(),
                        topic: name.to_owned(),
                        source,
                    })?;
                out.push(Stamped {
                    log_time_ns: log,
                    publish_time_ns: publish,
                    value,
                });
            }
            Ok(())
        })?;
        Ok(out)
    }

    /// The messages of stream type `T` as payloads, in file order.
    pub fn typed<T: Message>(&self) -> Result<Vec<Stamped<T>>, RecordingError> {
        let codec = Codec::of::<T>();
        self.json(T::TOPIC)?
            .into_iter()
            .map(|s| {
                let value =
                    codec
                        .decode::<T>(&s.value)
                        .map_err(|source| RecordingError::Decode {
                            path: self.path.clone(),
                            source,
                        })?;
                Ok(Stamped {
                    log_time_ns: s.log_time_ns,
                    publish_time_ns: s.publish_time_ns,
                    value,
                })
            })
            .collect()
    }
}
