//! The topic table: every service name of the pipeline, under a namespace prefix given at
//! start-up (`--prefix NS`), so several pipelines run side by side. Each publish-subscribe
//! stream has an event service beside it (named by `edm-ipc`) that wakes its consumers.

/// Every stream and query of the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Topic {
    /// [`crate::JointCommand`]: commander/planner → disturbance service, simulator.
    JointCommand,
    /// [`crate::DisturbanceReport`]: disturbance service → monitors.
    DisturbanceReport,
    /// [`crate::WheelCommand`]: disturbance service → simulator / hardware.
    WheelCommand,
    /// [`crate::SaturationWarning`]: disturbance service → monitors.
    SaturationWarning,
    /// [`crate::Event`]: every process → monitors.
    Event,
    /// [`crate::Health`]: disturbance service → monitors.
    Health,
    /// [`crate::SimState`]: simulator → service (feedback), monitors.
    SimState,
    /// [`crate::WheelTelemetry`]: simulator / hardware → disturbance service.
    WheelTelemetry,
    /// Request-response: planning requests to the planner.
    Plan,
    /// Request-response: model information from the disturbance service.
    ModelInfo,
}

impl Topic {
    pub const ALL: [Topic; 10] = [
        Topic::JointCommand,
        Topic::DisturbanceReport,
        Topic::WheelCommand,
        Topic::SaturationWarning,
        Topic::Event,
        Topic::Health,
        Topic::SimState,
        Topic::WheelTelemetry,
        Topic::Plan,
        Topic::ModelInfo,
    ];

    /// The name under the prefix.
    pub fn suffix(self) -> &'static str {
        match self {
            Topic::JointCommand => "joint_command",
            Topic::DisturbanceReport => "disturbance_report",
            Topic::WheelCommand => "wheel_command",
            Topic::SaturationWarning => "saturation_warning",
            Topic::Event => "event",
            Topic::Health => "health",
            Topic::SimState => "sim_state",
            Topic::WheelTelemetry => "wheel_telemetry",
            Topic::Plan => "plan",
            Topic::ModelInfo => "model_info",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TopicsError {
    #[error(
        "prefix '{0}' is not valid: use 1 to 64 characters from a-z, A-Z, 0-9, '_', '-', '.' and \
         '/' (not at either end)"
    )]
    InvalidPrefix(String),
}

/// Service names under one namespace prefix: `edm/<prefix>/<topic>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topics {
    prefix: String,
}

impl Topics {
    pub fn new(prefix: &str) -> Result<Topics, TopicsError> {
        let ok = !prefix.is_empty()
            && prefix.len() <= 64
            && !prefix.starts_with('/')
            && !prefix.ends_with('/')
            && prefix
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/'));
        if ok {
            Ok(Topics {
                prefix: prefix.to_owned(),
            })
        } else {
            Err(TopicsError::InvalidPrefix(prefix.to_owned()))
        }
    }

    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// The iceoryx2 service name of a topic.
    pub fn name(&self, topic: Topic) -> String {
        format!("edm/{}/{}", self.prefix, topic.suffix())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_live_under_the_prefix_and_bad_prefixes_are_refused() {
        let t = Topics::new("lab-1").unwrap();
        assert_eq!(t.name(Topic::JointCommand), "edm/lab-1/joint_command");
        let names: std::collections::HashSet<String> =
            Topic::ALL.iter().map(|x| t.name(*x)).collect();
        assert_eq!(names.len(), Topic::ALL.len());
        for bad in ["", "/x", "x/", "a b", "ü"] {
            assert!(Topics::new(bad).is_err(), "{bad}");
        }
    }
}
