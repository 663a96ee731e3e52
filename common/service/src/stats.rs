//! The run statistics file (`--stats-json`).

use std::path::Path;

use serde::Serialize;

use crate::error::ShellError;

/// Writes `summary` as pretty-printed JSON to `path` (nothing when `None`).
pub fn write_stats_json(path: Option<&Path>, summary: &impl Serialize) -> Result<(), ShellError> {
    let Some(path) = path else {
        return Ok(());
    };
    let text = serde_json::to_string_pretty(summary).map_err(ShellError::StatsJson)?;
    std::fs::write(path, text).map_err(|source| ShellError::StatsFile {
        path: path.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn writes_the_json_and_names_an_unwritable_path() {
        let dir = std::env::temp_dir().join(format!("edm-service-stats-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s.json");
        write_stats_json(Some(&path), &serde_json::json!({"cycles": 3})).unwrap();
        let back: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(back["cycles"], 3);
        write_stats_json(None, &1).unwrap();
        let bad = dir.join("missing").join("s.json");
        let e = write_stats_json(Some(&bad), &1).unwrap_err();
        assert!(e.to_string().contains(&bad.display().to_string()), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
