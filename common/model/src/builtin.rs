//! The models shipped in `configs/models/`, compiled in so that every tool can run on a
//! built-in default without a path (`--model table2_three_link`).

use crate::{BuildOutput, LoadOptions, ModelError, load_model_with};

/// (name, TOML text) of every built-in model.
const MODELS: &[(&str, &str)] = &[
    (
        "table1_two_link",
        include_str!("../../../configs/models/table1_two_link.toml"),
    ),
    (
        "table2_three_link",
        include_str!("../../../configs/models/table2_three_link.toml"),
    ),
    (
        "spatial_three_link",
        include_str!("../../../configs/models/spatial_three_link.toml"),
    ),
    (
        "arm7_large_spacecraft",
        include_str!("../../../configs/models/arm7_large_spacecraft.toml"),
    ),
    (
        "dual_arm",
        include_str!("../../../configs/models/dual_arm.toml"),
    ),
];

/// The default model of every tool: the paper's redundant three-link arm.
pub const DEFAULT_MODEL: &str = "table2_three_link";

/// Names of the built-in models.
pub fn names() -> impl Iterator<Item = &'static str> {
    MODELS.iter().map(|(n, _)| *n)
}

/// The TOML text of a built-in model.
pub fn text(name: &str) -> Option<&'static str> {
    MODELS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Loads `spec`: a path to a `.toml`/`.urdf` file if one exists there, else a built-in name.
pub fn resolve(spec: &str) -> Result<BuildOutput, ModelError> {
    resolve_with(spec, &LoadOptions::default())
}

/// [`resolve`] with explicit options.
pub fn resolve_with(spec: &str, options: &LoadOptions) -> Result<BuildOutput, ModelError> {
    let path = std::path::Path::new(spec);
    if path.exists() {
        return load_model_with(path, options);
    }
    match text(spec) {
        Some(t) => {
            let d = crate::format_toml::parse(t, &format!("<built-in {spec}>"))?;
            crate::build::build_model_with(&d, options)
        }
        None => Err(ModelError::NotFound {
            spec: spec.to_owned(),
            builtins: names().collect::<Vec<_>>().join(", "),
        }),
    }
}
