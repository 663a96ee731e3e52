//! What a recording says about the run beside its messages: the model (its text and the
//! SHA-256 of it), the disturbance service's configuration, versions, the command line and
//! the clock mapping. Stored as one MCAP metadata record named [`METADATA_NAME`].

use std::collections::BTreeMap;
use std::path::Path;

use edm_disturbance::ServiceConfig;
use edm_model::Model;
use sha2::{Digest, Sha256};

/// The name of the metadata record.
pub const METADATA_NAME: &str = "edm";
/// Version of the recording's layout (channels, keys, metadata).
pub const RECORDING_FORMAT: &str = "1";

/// Why the recorded model or configuration could not be used.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    #[error("reading {path}")]
    Read {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("model {spec:?} is neither a file nor a built-in model")]
    UnknownModel { spec: String },
    #[error("model {name:?} of the recording")]
    Model {
        name: String,
        #[source]
        source: edm_model::ModelError,
    },
    #[error("service configuration of the recording")]
    Config(#[source] edm_disturbance::config::ConfigError),
    #[error("the recording has no {0} (record with --model / --config, or give it to the check)")]
    Absent(&'static str),
}

/// The text of a model as the service loaded it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelSource {
    /// What `--model` said (a path or a built-in name).
    pub spec: String,
    /// `toml` or `urdf`.
    pub format: String,
    pub text: String,
}

impl ModelSource {
    /// The model `spec` names: a `.toml`/`.urdf` file if one exists there, else a built-in
    /// model (the same rule as `edm_model::builtin::resolve`).
    pub fn resolve(spec: &str) -> Result<ModelSource, SourceError> {
        let path = Path::new(spec);
        if path.exists() {
            let text = std::fs::read_to_string(path).map_err(|source| SourceError::Read {
                path: spec.to_owned(),
                source,
            })?;
            let format = match path.extension().and_then(|e| e.to_str()) {
                Some("urdf") | Some("xml") => "urdf",
                _ => "toml",
            };
            return Ok(ModelSource {
                spec: spec.to_owned(),
                format: format.to_owned(),
                text,
            });
        }
        edm_model::builtin::text(spec)
            .map(|t| ModelSource {
                spec: spec.to_owned(),
                format: "toml".to_owned(),
                text: t.to_owned(),
            })
            .ok_or_else(|| SourceError::UnknownModel {
                spec: spec.to_owned(),
            })
    }

    /// SHA-256 of the text, lowercase hex.
    pub fn sha256(&self) -> String {
        sha256_hex(self.text.as_bytes())
    }

    /// The model built from the text.
    pub fn load(&self) -> Result<Model, SourceError> {
        let file = format!("<recorded model {}>", self.spec);
        let built = match self.format.as_str() {
            "urdf" => edm_model::load_urdf_str(&self.text, &file),
            _ => edm_model::load_toml_str(&self.text, &file),
        };
        built.map(|b| b.model).map_err(|source| SourceError::Model {
            name: self.spec.clone(),
            source,
        })
    }
}

/// The text of the service's configuration.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigSource {
    /// The file, or `built-in`.
    pub source: String,
    pub text: String,
}

impl ConfigSource {
    /// The file `path`, or the service's built-in default when `None`.
    pub fn resolve(path: Option<&Path>) -> Result<ConfigSource, SourceError> {
        match path {
            None => Ok(ConfigSource {
                source: "built-in".to_owned(),
                text: edm_disturbance::config::DEFAULT_CONFIG.to_owned(),
            }),
            Some(p) => Ok(ConfigSource {
                source: p.display().to_string(),
                text: std::fs::read_to_string(p).map_err(|source| SourceError::Read {
                    path: p.display().to_string(),
                    source,
                })?,
            }),
        }
    }

    /// The configuration parsed from the text (a relative wheel file is looked for beside
    /// the original file if it still exists, else among the built-in wheel files).
    pub fn load(&self) -> Result<ServiceConfig, SourceError> {
        let base = Path::new(&self.source)
            .parent()
            .filter(|d| self.source != "built-in" && d.exists());
        ServiceConfig::parse(&self.text, &self.source, base).map_err(SourceError::Config)
    }
}

/// SHA-256 of `bytes`, lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Everything the metadata record holds.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RecordingMetadata {
    /// The recorder's command line.
    pub command_line: String,
    /// The topic prefix of the pipeline.
    pub prefix: String,
    /// `CLOCK_REALTIME − CLOCK_MONOTONIC` measured at the start (ns): a stamp plus this is
    /// its wall-clock time.
    pub clock_offset_ns: i128,
    pub model: Option<ModelSource>,
    pub config: Option<ConfigSource>,
    /// The service's model-info answer as JSON, if it answered.
    pub model_info_json: Option<String>,
}

impl RecordingMetadata {
    /// The record's key-value pairs.
    pub fn to_map(&self) -> BTreeMap<String, String> {
        let mut m = BTreeMap::new();
        let mut put = |k: &str, v: String| {
            m.insert(k.to_owned(), v);
        };
        put("format", RECORDING_FORMAT.to_owned());
        put("recorder_version", env!("CARGO_PKG_VERSION").to_owned());
        put(
            "message_versions",
            edm_msgs::describe::stream_messages()
                .iter()
                .map(|d| d.type_name)
                .collect::<Vec<_>>()
                .join(","),
        );
        put("command_line", self.command_line.clone());
        put("prefix", self.prefix.clone());
        put("clock_offset_ns", self.clock_offset_ns.to_string());
        if let Some(model) = &self.model {
            put("model.spec", model.spec.clone());
            put("model.format", model.format.clone());
            put("model.sha256", model.sha256());
            put("model.text", model.text.clone());
        }
        if let Some(config) = &self.config {
            put("config.source", config.source.clone());
            put("config.sha256", sha256_hex(config.text.as_bytes()));
            put("config.text", config.text.clone());
        }
        if let Some(info) = &self.model_info_json {
            put("service.model_info", info.clone());
        }
        m
    }

    /// The metadata back from the record's pairs (unknown keys ignored).
    pub fn from_map(m: &BTreeMap<String, String>) -> RecordingMetadata {
        let get = |k: &str| m.get(k).cloned();
        RecordingMetadata {
            command_line: get("command_line").unwrap_or_default(),
            prefix: get("prefix").unwrap_or_default(),
            clock_offset_ns: get("clock_offset_ns")
                .and_then(|v| v.parse().ok())
                .unwrap_or(0),
            model: get("model.text").map(|text| ModelSource {
                spec: get("model.spec").unwrap_or_default(),
                format: get("model.format").unwrap_or_else(|| "toml".to_owned()),
                text,
            }),
            config: get("config.text").map(|text| ConfigSource {
                source: get("config.source").unwrap_or_else(|| "built-in".to_owned()),
                text,
            }),
            model_info_json: get("service.model_info"),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn sha256_of_known_text() {
        // FIPS 180-2 test vector.
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn metadata_round_trips_and_sources_load() {
        let meta = RecordingMetadata {
            command_line: "edm record x".into(),
            prefix: "p".into(),
            clock_offset_ns: -5,
            model: Some(ModelSource::resolve("table2_three_link").unwrap()),
            config: Some(ConfigSource::resolve(None).unwrap()),
            model_info_json: Some("{}".into()),
        };
        let map = meta.to_map();
        assert_eq!(map["model.sha256"].len(), 64);
        assert_eq!(RecordingMetadata::from_map(&map), meta);
        assert_eq!(meta.model.unwrap().load().unwrap().dof(), 3);
        assert_eq!(meta.config.unwrap().load().unwrap().wheels.len(), 4);
        assert!(matches!(
            ModelSource::resolve("no_such_model"),
            Err(SourceError::UnknownModel { .. })
        ));
    }
}
