//! The model a client streams commands for: the running disturbance service's.
//!
//! A client that commands a pipeline must use the service's model (joint count and order),
//! or every command is rejected (`wrong_dof`). [`resolve`] asks the service (`model_info`)
//! and loads the model it names; an explicit `--model` is accepted only when it is the
//! same model (name and joints), and refused with both names otherwise. Without a service
//! an explicit model is used unchecked (with a warning); without either it is an error.

use std::time::Duration;

use edm_bus::{Bus, QueryError, query_model_info};
use edm_model::Model;
use edm_msgs::{ModelInfoResponse, decode_text};

/// Why an explicit model is not the service's.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ModelMismatch {
    spec: String,
    topic: String,
    ours: String,
    ours_joints: Vec<String>,
    theirs: String,
    theirs_joints: Vec<String>,
}

impl std::fmt::Display for ModelMismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "--model {} is model '{}' ({} joints: {}), but the disturbance service on {} \
             computes with '{}' ({} joints: {}): drop --model to use the service's, or start \
             the service with the same model",
            self.spec,
            self.ours,
            self.ours_joints.len(),
            self.ours_joints.join(", "),
            self.topic,
            self.theirs,
            self.theirs_joints.len(),
            self.theirs_joints.join(", ")
        )
    }
}

impl std::error::Error for ModelMismatch {}

/// Checks that `model` (loaded from `spec`) is the model `info` describes.
pub(crate) fn check_same(
    spec: &str,
    model: &Model,
    info: &ModelInfoResponse,
    topic: &str,
) -> Result<(), Box<ModelMismatch>> {
    let theirs = decode_text(&info.model_name);
    let theirs_joints = info.joint_names();
    let ours_joints: Vec<String> = model.joint_names().map(str::to_owned).collect();
    if model.name() == theirs && ours_joints == theirs_joints {
        return Ok(());
    }
    Err(Box::new(ModelMismatch {
        spec: spec.to_owned(),
        topic: topic.to_owned(),
        ours: model.name().to_owned(),
        ours_joints,
        theirs,
        theirs_joints,
    }))
}

/// The model to command on `bus`'s pipeline: the service's (see the module docs); waits up
/// to `timeout` for the service to answer.
pub(crate) fn resolve(
    bus: &Bus<'_>,
    explicit: Option<&str>,
    timeout: Duration,
) -> anyhow::Result<Model> {
    let topic = bus.topics().name(edm_msgs::Topic::ModelInfo);
    match (query_model_info(bus, timeout), explicit) {
        (Ok(info), Some(spec)) => {
            let model = crate::load_model(spec)?;
            check_same(spec, &model, &info, &topic)?;
            Ok(model)
        }
        (Ok(info), None) => {
            let name = decode_text(&info.model_name);
            let model = crate::load_model(&name).map_err(|e| {
                e.context(format!(
                    "the disturbance service on {topic} computes with model '{name}', which is \
                     not a built-in name: pass --model with that model's file"
                ))
            })?;
            check_same(&name, &model, &info, &topic)?;
            Ok(model)
        }
        (Err(e @ QueryError::NoServer { .. }), Some(spec)) => {
            tracing::warn!("{e}: streaming model {spec} without checking it against the service");
            crate::load_model(spec)
        }
        (Err(e @ QueryError::NoServer { .. }), None) => Err(anyhow::Error::new(e).context(
            "asking the disturbance service for its model: start the service first (same \
             --prefix and domain), or pass --model to stream without asking",
        )),
        (Err(e), _) => {
            Err(anyhow::Error::new(e).context("asking the disturbance service for its model"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use edm_msgs::encode_text;

    /// What edm-disturbance answers for `model`.
    fn info_of(model: &Model) -> ModelInfoResponse {
        let mut i = ModelInfoResponse::ZERO;
        i.dof = model.dof() as u32;
        i.model_name = encode_text(model.name());
        for (j, n) in model.joint_names().enumerate() {
            i.joint_names[j] = encode_text(n);
        }
        i
    }

    fn builtin(name: &str) -> Model {
        edm_model::builtin::resolve(name).unwrap().model
    }

    #[test]
    fn the_same_model_passes_and_another_is_refused_with_both_names() {
        let table2 = builtin("table2_three_link");
        let arm7 = builtin("arm7_large_spacecraft");
        let service = info_of(&arm7);
        assert_eq!(
            check_same("arm7_large_spacecraft", &arm7, &service, "edm/x/model_info"),
            Ok(())
        );
        let e = check_same("table2_three_link", &table2, &service, "edm/x/model_info")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(&format!(
                "--model table2_three_link is model '{}' (3 joints: ",
                table2.name()
            )),
            "{e}"
        );
        assert!(
            e.contains(&format!(
                "but the disturbance service on edm/x/model_info computes with '{}' (7 joints: ",
                arm7.name()
            )),
            "{e}"
        );
        // Same name, other joints (another file of that name): still refused.
        let mut renamed = info_of(&table2);
        renamed.joint_names[2] = encode_text("elbow_2");
        assert!(check_same("table2_three_link", &table2, &renamed, "t").is_err());
    }
}
