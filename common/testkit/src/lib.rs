//! Support for tests and benchmarks: the shipped models, generated chains and trees of any
//! size, seeded random joint states, and a deliberately naive reference implementation of
//! body velocities, momentum and kinetic energy that shares no code with the kernel.

pub mod alloc;
pub mod fuzz;
pub mod generate;
pub mod random;
pub mod reference;

use std::path::PathBuf;

use edm_model::Model;

/// The models shipped in `configs/models/` (each as `.toml` and `.urdf`).
pub const SHIPPED_MODELS: [&str; 5] = [
    "table1_two_link",
    "table2_three_link",
    "spatial_three_link",
    "arm7_large_spacecraft",
    "dual_arm",
];

/// The repository root.
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `configs/models/<name>.<ext>`.
pub fn model_path(name: &str, ext: &str) -> PathBuf {
    workspace_root()
        .join("configs/models")
        .join(format!("{name}.{ext}"))
}

/// Loads a shipped model from its TOML file (panics with the error: for tests).
pub fn shipped_model(name: &str) -> Model {
    load(&model_path(name, "toml"))
}

/// Loads a shipped model from its URDF twin.
pub fn shipped_urdf_model(name: &str) -> Model {
    load(&model_path(name, "urdf"))
}

fn load(path: &std::path::Path) -> Model {
    match edm_model::load_model(path) {
        Ok(out) => out.model,
        Err(e) => panic!("{e}"),
    }
}
