//! Explicit iceoryx2 configuration: which file, which prefix, which root path.
//!
//! iceoryx2 0.10 can only *load* a [`Config`] from a file (`Config::from_file`) or fall back
//! to a global lookup (`$PWD/config/iceoryx2.toml`, `~/.config/iceoryx2/iceoryx2.toml`,
//! `/etc/iceoryx2/iceoryx2.toml`) that prints "No config file was loaded, a config with
//! default values will be used." when it finds nothing. Its `Config` is, however, a plain
//! `serde::Deserialize` type, so we parse the TOML text ourselves — from a file or from the
//! copy of `configs/iceoryx2.toml` compiled into the binary — and hand the resulting
//! `Config` to every `NodeBuilder`. The global lookup is never triggered by this crate.

use std::path::{Path, PathBuf};

use iceoryx2::config::Config;
use iceoryx2::prelude::{FileName, SemanticString};

/// The text of `configs/iceoryx2.toml`, compiled into every binary that links this crate.
pub const EMBEDDED_CONFIG_TOML: &str = include_str!("../../../configs/iceoryx2.toml");

/// Environment variable naming a config file that replaces the embedded one
/// (read only by [`IpcSettingsBuilder::env_overrides`]).
pub const ENV_CONFIG_FILE: &str = "EDM_IPC_CONFIG";
/// Environment variable overriding `global.prefix` (read only by
/// [`IpcSettingsBuilder::env_overrides`]).
pub const ENV_PREFIX: &str = "EDM_IPC_PREFIX";
/// Environment variable overriding `global.root-path` (read only by
/// [`IpcSettingsBuilder::env_overrides`]).
pub const ENV_ROOT_PATH: &str = "EDM_IPC_ROOT";

/// Longest accepted `root path + prefix`, in bytes.
///
/// iceoryx2 puts each listener's unix-datagram socket at
/// `<root><prefix><39-digit id>.event`; `sun_path` holds 108 bytes including the NUL.
pub const MAX_ROOT_AND_PREFIX_LEN: usize = 60;

/// Why iceoryx2 settings could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The config file could not be read.
    #[error("cannot read iceoryx2 config file {path}")]
    Read {
        /// The file that was asked for.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The text is not TOML, or not in iceoryx2 0.10's config format.
    #[error("iceoryx2 config {origin} is not a valid iceoryx2 0.10 config: {message}")]
    Parse {
        /// `embedded configs/iceoryx2.toml` or the file path.
        origin: String,
        /// The TOML/serde message.
        message: String,
    },
    /// The text has keys iceoryx2 0.10 does not know (serde would ignore them silently).
    #[error("iceoryx2 config {origin} has keys iceoryx2 0.10 does not know: {keys:?}")]
    UnknownKeys {
        /// `embedded configs/iceoryx2.toml` or the file path.
        origin: String,
        /// Dotted key paths, e.g. `defaults.event.max-listener`.
        keys: Vec<String>,
    },
    /// The prefix is not a valid iceoryx2 file name.
    #[error("invalid iceoryx2 prefix {prefix:?}: it must be a non-empty file name without '/'")]
    InvalidPrefix {
        /// The rejected prefix.
        prefix: String,
    },
    /// The root path is not an absolute, valid iceoryx2 path.
    #[error("invalid iceoryx2 root path {path:?}: it must be an absolute UTF-8 path")]
    InvalidRootPath {
        /// The rejected path.
        path: PathBuf,
    },
    /// Root path and prefix together are too long for iceoryx2's unix sockets.
    #[error(
        "iceoryx2 root path {root:?} + prefix {prefix:?} is {len} bytes, at most {max} fit \
         (iceoryx2 puts unix sockets there)"
    )]
    PathsTooLong {
        /// Root path.
        root: String,
        /// Prefix.
        prefix: String,
        /// Their combined length in bytes.
        len: usize,
        /// [`MAX_ROOT_AND_PREFIX_LEN`].
        max: usize,
    },
    /// An environment override is set but not valid UTF-8.
    #[error("environment variable {name} is not valid UTF-8")]
    EnvNotUnicode {
        /// The variable.
        name: &'static str,
    },
}

/// Where the iceoryx2 config text came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ConfigSource {
    /// [`EMBEDDED_CONFIG_TOML`], the copy of `configs/iceoryx2.toml` built into the binary.
    Embedded,
    /// A file given explicitly.
    File(PathBuf),
}

/// The iceoryx2 settings every node of one process uses: a validated iceoryx2 [`Config`]
/// plus where it came from.
#[derive(Debug, Clone)]
pub struct IpcSettings {
    config: Config,
    source: ConfigSource,
    prefix: String,
    root_path: PathBuf,
}

impl IpcSettings {
    /// Starts a builder (embedded config, no overrides).
    pub fn builder() -> IpcSettingsBuilder {
        IpcSettingsBuilder::default()
    }

    /// The embedded `configs/iceoryx2.toml` without overrides.
    pub fn embedded() -> Result<Self, ConfigError> {
        Self::builder().build()
    }

    /// The iceoryx2 config handed to every `NodeBuilder`.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Where the config text came from.
    pub fn source(&self) -> &ConfigSource {
        &self.source
    }

    /// `global.prefix`: every /dev/shm segment and root-path file starts with it.
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// `global.root-path`: the directory for iceoryx2's files and sockets.
    pub fn root_path(&self) -> &Path {
        &self.root_path
    }
}

/// Builds [`IpcSettings`]: an optional config file, optional prefix and root-path overrides.
#[derive(Debug, Clone, Default)]
pub struct IpcSettingsBuilder {
    file: Option<PathBuf>,
    prefix: Option<String>,
    root_path: Option<PathBuf>,
}

impl IpcSettingsBuilder {
    /// Reads the config from this file instead of the embedded copy.
    pub fn config_file(mut self, path: impl Into<PathBuf>) -> Self {
        self.file = Some(path.into());
        self
    }

    /// Overrides `global.prefix`.
    pub fn prefix(mut self, prefix: impl Into<String>) -> Self {
        self.prefix = Some(prefix.into());
        self
    }

    /// Overrides `global.root-path` (absolute).
    pub fn root_path(mut self, path: impl Into<PathBuf>) -> Self {
        self.root_path = Some(path.into());
        self
    }

    /// Applies [`ENV_CONFIG_FILE`], [`ENV_PREFIX`] and [`ENV_ROOT_PATH`] when they are set,
    /// replacing what was given before. Lets a test start service binaries in its own
    /// isolated iceoryx2 domain.
    pub fn env_overrides(mut self) -> Result<Self, ConfigError> {
        if let Some(file) = env_var(ENV_CONFIG_FILE)? {
            self.file = Some(PathBuf::from(file));
        }
        if let Some(prefix) = env_var(ENV_PREFIX)? {
            self.prefix = Some(prefix);
        }
        if let Some(root) = env_var(ENV_ROOT_PATH)? {
            self.root_path = Some(PathBuf::from(root));
        }
        Ok(self)
    }

    /// Loads, parses and validates the config and applies the overrides.
    pub fn build(self) -> Result<IpcSettings, ConfigError> {
        let (mut config, source) = match self.file {
            None => (
                parse_config(EMBEDDED_CONFIG_TOML, "embedded configs/iceoryx2.toml")?,
                ConfigSource::Embedded,
            ),
            Some(path) => {
                let text = std::fs::read_to_string(&path).map_err(|source| ConfigError::Read {
                    path: path.clone(),
                    source,
                })?;
                let config = parse_config(&text, &path.display().to_string())?;
                (config, ConfigSource::File(path))
            }
        };

        if let Some(prefix) = &self.prefix {
            config.global.prefix =
                FileName::new(prefix.as_bytes()).map_err(|_| ConfigError::InvalidPrefix {
                    prefix: prefix.clone(),
                })?;
        }
        if let Some(root) = &self.root_path {
            let invalid = || ConfigError::InvalidRootPath { path: root.clone() };
            let text = root.to_str().ok_or_else(invalid)?;
            let path = iceoryx2::prelude::Path::new(text.as_bytes()).map_err(|_| invalid())?;
            config.global.set_root_path(&path);
        }

        let prefix = config.global.prefix.to_string();
        let root = config.global.root_path().to_string();
        if prefix.is_empty() || prefix.contains('/') {
            return Err(ConfigError::InvalidPrefix { prefix });
        }
        if !root.starts_with('/') {
            return Err(ConfigError::InvalidRootPath {
                path: PathBuf::from(root),
            });
        }
        let len = root.len() + prefix.len();
        if len > MAX_ROOT_AND_PREFIX_LEN {
            return Err(ConfigError::PathsTooLong {
                root,
                prefix,
                len,
                max: MAX_ROOT_AND_PREFIX_LEN,
            });
        }

        Ok(IpcSettings {
            config,
            source,
            prefix,
            root_path: PathBuf::from(root),
        })
    }
}

fn env_var(name: &'static str) -> Result<Option<String>, ConfigError> {
    match std::env::var(name) {
        Ok(value) if value.is_empty() => Ok(None),
        Ok(value) => Ok(Some(value)),
        Err(std::env::VarError::NotPresent) => Ok(None),
        Err(std::env::VarError::NotUnicode(_)) => Err(ConfigError::EnvNotUnicode { name }),
    }
}

/// Parses iceoryx2 0.10 config text and rejects keys that iceoryx2 would silently ignore.
fn parse_config(text: &str, origin: &str) -> Result<Config, ConfigError> {
    let parse_error = |message: String| ConfigError::Parse {
        origin: origin.to_owned(),
        message,
    };
    let given: toml::Table = toml::from_str(text).map_err(|e| parse_error(e.to_string()))?;
    let config: Config = toml::from_str(text).map_err(|e| parse_error(e.to_string()))?;
    // Serialising the parsed config back gives every key iceoryx2 understood; a key of the
    // input that is missing there was dropped by serde.
    let understood = toml::Table::try_from(&config).map_err(|e| parse_error(e.to_string()))?;
    let mut unknown = Vec::new();
    collect_unknown_keys(&given, &understood, "", &mut unknown);
    if unknown.is_empty() {
        Ok(config)
    } else {
        Err(ConfigError::UnknownKeys {
            origin: origin.to_owned(),
            keys: unknown,
        })
    }
}

fn collect_unknown_keys(
    given: &toml::Table,
    understood: &toml::Table,
    path: &str,
    unknown: &mut Vec<String>,
) {
    for (key, value) in given {
        let dotted = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        match (value, understood.get(key)) {
            (_, None) => unknown.push(dotted),
            (toml::Value::Table(inner), Some(toml::Value::Table(known))) => {
                collect_unknown_keys(inner, known, &dotted, unknown);
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_config_parses_and_has_pipeline_values() {
        let settings = IpcSettings::embedded().unwrap();
        assert_eq!(settings.source(), &ConfigSource::Embedded);
        assert_eq!(settings.prefix(), "edm_");
        assert_eq!(settings.root_path(), Path::new("/tmp/edm-iceoryx2/"));
        let defaults = &settings.config().defaults;
        assert!(defaults.publish_subscribe.max_subscribers >= 8);
        assert!(defaults.publish_subscribe.enable_safe_overflow);
        assert!(defaults.event.max_listeners >= defaults.publish_subscribe.max_subscribers);
        assert!(!settings.config().global.node.cleanup_dead_nodes_on_creation);
    }

    #[test]
    fn unknown_keys_are_rejected() {
        let text = "[defaults.event]\nmax-listener = 3\n[global]\nprefixx = \"a_\"\n";
        match parse_config(text, "test") {
            Err(ConfigError::UnknownKeys { keys, .. }) => {
                assert_eq!(keys, vec!["defaults.event.max-listener", "global.prefixx"]);
            }
            other => panic!("expected UnknownKeys, got {other:?}"),
        }
    }

    #[test]
    fn partial_config_keeps_iceoryx2_defaults() {
        let config = parse_config("[defaults.event]\nmax-listeners = 3\n", "test").unwrap();
        assert_eq!(config.defaults.event.max_listeners, 3);
        assert_eq!(config.defaults.event.max_notifiers, 16);
    }

    #[test]
    fn syntax_errors_are_reported() {
        assert!(matches!(
            parse_config("[global\n", "test"),
            Err(ConfigError::Parse { .. })
        ));
        assert!(matches!(
            parse_config("[defaults.event]\nmax-listeners = \"many\"\n", "test"),
            Err(ConfigError::Parse { .. })
        ));
    }

    #[test]
    fn overrides_are_validated() {
        assert!(matches!(
            IpcSettings::builder().prefix("a/b").build(),
            Err(ConfigError::InvalidPrefix { .. })
        ));
        assert!(matches!(
            IpcSettings::builder().prefix("").build(),
            Err(ConfigError::InvalidPrefix { .. })
        ));
        assert!(matches!(
            IpcSettings::builder().root_path("relative/dir").build(),
            Err(ConfigError::InvalidRootPath { .. })
        ));
        let long = format!("/tmp/{}", "x".repeat(60));
        assert!(matches!(
            IpcSettings::builder().root_path(long).build(),
            Err(ConfigError::PathsTooLong { .. })
        ));
        let settings = IpcSettings::builder()
            .prefix("t1_")
            .root_path("/tmp/edm-ipc-t1")
            .build()
            .unwrap();
        assert_eq!(settings.prefix(), "t1_");
        assert_eq!(settings.root_path(), Path::new("/tmp/edm-ipc-t1"));
        assert_eq!(settings.config().global.prefix.to_string(), "t1_");
    }

    #[test]
    fn explicit_file_is_read() {
        let dir = std::env::temp_dir().join(format!("edm-ipc-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("custom.toml");
        std::fs::write(&file, "[global]\nprefix = \"file_\"\n").unwrap();
        let settings = IpcSettings::builder().config_file(&file).build();
        std::fs::remove_dir_all(&dir).unwrap();
        let settings = settings.unwrap();
        assert_eq!(settings.source(), &ConfigSource::File(file));
        assert_eq!(settings.prefix(), "file_");
        // Keys the file leaves out take iceoryx2's built-in defaults, not the embedded file's.
        assert_eq!(
            settings.config().defaults.publish_subscribe.max_subscribers,
            8
        );

        let missing = IpcSettings::builder()
            .config_file("/nonexistent/iceoryx2.toml")
            .build();
        assert!(matches!(missing, Err(ConfigError::Read { .. })));
    }
}
