//! One instance per role per pipeline: a second `edm-disturbance` (or `edm-sim`, or
//! `edm-planner`) on the same topic prefix and iceoryx2 domain refuses to start and names
//! the running one's process id.
//!
//! The claim is an iceoryx2 event service `edm/<prefix>/instance/<role>` that allows one
//! notifier: holding that notifier is holding the role. iceoryx2 registers notifiers
//! atomically in the service's shared dynamic config, so two processes starting at the same
//! moment cannot both get it. The notifier's registration names its node, and the node's
//! details name the process, which is how the refusal names the holder's pid.
//!
//! A holder that was killed (SIGKILL, crash) leaves its registration behind until its node's
//! stale resources are removed. [`Shell::join`](crate::Shell::join) removes dead nodes
//! before it claims the role; should the claim still meet a dead holder (another process was
//! cleaning it at the same moment), [`InstanceClaim::acquire`] cleans dead nodes again and
//! retries a few times before it gives up.

use std::time::Duration;

use edm_ipc::iceoryx2::port::notifier::{Notifier, NotifierCreateError};
use edm_ipc::iceoryx2::prelude::ServiceName;
use edm_ipc::iceoryx2::service::builder::event::{EventOpenError, EventOpenOrCreateError};
use edm_ipc::iceoryx2::service::port_factory::PortFactory;
use edm_ipc::iceoryx2::service::port_factory::event;
use edm_ipc::{CallbackProgression, IpcNode, NodeInfo, NodeListError, cleanup_dead_nodes};

/// How often a claim that meets a dead holder cleans up and tries again.
pub const CLAIM_ATTEMPTS: u32 = 40;
/// The pause between two attempts (so a claim gives up after about 2 s).
pub const CLAIM_RETRY_PAUSE: Duration = Duration::from_millis(50);

/// How old the config of a service that hangs in creation must be before a claim removes it
/// (twice iceoryx2's default creation timeout of 2 s).
pub const HUNG_SERVICE_AGE: Duration = Duration::from_secs(4);

/// The iceoryx2 service that stands for the role `role` of the pipeline `prefix`.
pub fn instance_service_name(prefix: &str, role: &str) -> String {
    format!("edm/{prefix}/instance/{role}")
}

/// Why a role could not be claimed.
#[derive(Debug, thiserror::Error)]
pub enum InstanceError {
    /// A live process holds the role.
    #[error(
        "another {role} is already running on pipeline edm/{prefix} in this iceoryx2 domain \
         (pid {pid}{}); stop it first, or give this one another --prefix",
        executable.as_deref().map(|e| format!(", {e}")).unwrap_or_default()
    )]
    AlreadyRunning {
        /// The role (the process's node name).
        role: String,
        /// The topic prefix.
        prefix: String,
        /// The holder's process id.
        pid: i32,
        /// The holder's executable, when readable.
        executable: Option<String>,
    },
    /// The holder is not alive, yet its registration could not be removed.
    #[error(
        "the {role} of pipeline edm/{prefix} is held by a process that is not running \
         (node {holder}) and its registration could not be cleaned up; `edm cleanup` removes a \
         dead domain's files"
    )]
    StaleHolder {
        /// The role.
        role: String,
        /// The topic prefix.
        prefix: String,
        /// What is known of the holder (`pid N` or its node id).
        holder: String,
    },
    /// The role's service name is not a valid iceoryx2 service name.
    #[error("invalid instance service name {name:?}")]
    InvalidName {
        /// The rejected name.
        name: String,
    },
    /// The role's service could not be opened or created.
    #[error("opening the instance service {name}")]
    Service {
        /// The service name.
        name: String,
        /// iceoryx2's reason.
        #[source]
        source: EventOpenOrCreateError,
    },
    /// The claim failed for another reason than a holder.
    #[error("claiming the instance service {name}")]
    Claim {
        /// The service name.
        name: String,
        /// iceoryx2's reason.
        #[source]
        source: NotifierCreateError,
    },
    /// Listing the domain's nodes (to name the holder or to find it dead) failed.
    #[error("finding the holder of the instance service {name}")]
    List {
        /// The service name.
        name: String,
        /// Why.
        #[source]
        source: NodeListError,
    },
}

/// The claim of one role in one pipeline; dropping it (before its node) releases the role.
pub struct InstanceClaim {
    // Field order = drop order: the port before its service.
    _notifier: Notifier<edm_ipc::Ipc>,
    _service: event::PortFactory<edm_ipc::Ipc>,
    name: String,
}

impl std::fmt::Debug for InstanceClaim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InstanceClaim")
            .field("service", &self.name)
            .finish_non_exhaustive()
    }
}

impl InstanceClaim {
    /// Claims role `role` of pipeline `prefix` (already validated as a topic prefix) for
    /// `node`: refuses with [`InstanceError::AlreadyRunning`] while a live process holds it,
    /// and takes a dead holder's place after removing its stale resources.
    pub fn acquire(node: &IpcNode, prefix: &str, role: &str) -> Result<Self, InstanceError> {
        let name = instance_service_name(prefix, role);
        let service_name = ServiceName::new(&name)
            .map_err(|_| InstanceError::InvalidName { name: name.clone() })?;
        let mut last_holder = String::from("unknown");
        for attempt in 0..CLAIM_ATTEMPTS {
            if attempt > 0 {
                std::thread::sleep(CLAIM_RETRY_PAUSE);
            }
            let service = match node
                .node()
                .service_builder(&service_name)
                .event()
                .max_notifiers(1)
                .max_listeners(1)
                .open_or_create()
            {
                Ok(s) => s,
                // A holder killed while it created the service left it half-made: iceoryx2
                // waited its creation timeout already; remove the hung config and retry.
                Err(EventOpenOrCreateError::EventOpenError(EventOpenError::HangsInCreation))
                    if attempt + 1 < CLAIM_ATTEMPTS =>
                {
                    let removed = edm_ipc::dead_domain::remove_hung_services(
                        node.settings(),
                        HUNG_SERVICE_AGE,
                    );
                    tracing::warn!(
                        "{name} hangs in creation (its creator was killed); removed {:?}",
                        removed
                    );
                    continue;
                }
                Err(source) => {
                    return Err(InstanceError::Service {
                        name: name.clone(),
                        source,
                    });
                }
            };
            match service.notifier_builder().create() {
                Ok(notifier) => {
                    return Ok(InstanceClaim {
                        _notifier: notifier,
                        _service: service,
                        name,
                    });
                }
                Err(NotifierCreateError::ExceedsMaxSupportedNotifiers) => {}
                Err(source) => {
                    return Err(InstanceError::Claim {
                        name: name.clone(),
                        source,
                    });
                }
            }
            let holders = holders(&service, node).map_err(|source| InstanceError::List {
                name: name.clone(),
                source,
            })?;
            if let Some(alive) = holders.iter().find(|h| h.is_alive()) {
                return Err(InstanceError::AlreadyRunning {
                    role: role.to_owned(),
                    prefix: prefix.to_owned(),
                    pid: alive.pid.unwrap_or(0),
                    executable: alive.executable.clone(),
                });
            }
            if let Some(h) = holders.first() {
                last_holder = h
                    .pid
                    .map_or_else(|| format!("id {:#x}", h.id), |p| format!("pid {p}"));
            }
            // Dead (or not yet listed) holder: remove dead nodes' resources, then retry.
            drop(service);
            let _ = cleanup_dead_nodes(node.settings());
        }
        Err(InstanceError::StaleHolder {
            role: role.to_owned(),
            prefix: prefix.to_owned(),
            holder: last_holder,
        })
    }

    /// The claimed service's name.
    pub fn service_name(&self) -> &str {
        &self.name
    }
}

/// The roles a pipeline's processes claim (their node names).
pub const ROLES: [&str; 3] = ["edm-disturbance", "edm-sim", "edm-planner"];

/// Who holds role `role` of pipeline `prefix` (alive or dead), as `node`'s domain lists it;
/// `None` when nobody does. Opens the role's service only if it exists (never creates it).
pub fn holder(node: &IpcNode, prefix: &str, role: &str) -> Result<Option<NodeInfo>, InstanceError> {
    let name = instance_service_name(prefix, role);
    let service_name =
        ServiceName::new(&name).map_err(|_| InstanceError::InvalidName { name: name.clone() })?;
    let Ok(service) = node
        .node()
        .service_builder(&service_name)
        .event()
        .max_notifiers(1)
        .max_listeners(1)
        .open()
    else {
        // No such service (nobody ever claimed the role, or its last holder left).
        return Ok(None);
    };
    let holders = holders(&service, node).map_err(|source| InstanceError::List {
        name: name.clone(),
        source,
    })?;
    Ok(holders.into_iter().next())
}

/// The nodes registered as notifiers of `service` (the holder), as the domain lists them;
/// a registered node that the listing does not know appears with an unknown liveness.
fn holders(
    service: &event::PortFactory<edm_ipc::Ipc>,
    node: &IpcNode,
) -> Result<Vec<NodeInfo>, NodeListError> {
    let mut ids = Vec::new();
    service.dynamic_config().list_notifiers(|details| {
        ids.push(details.node_id.value());
        CallbackProgression::Continue
    });
    let nodes = node.list_nodes()?;
    Ok(ids
        .into_iter()
        .map(|id| {
            nodes
                .iter()
                .find(|n| n.id == id)
                .cloned()
                .unwrap_or(NodeInfo {
                    id,
                    name: String::new(),
                    pid: None,
                    executable: None,
                    liveness: edm_ipc::NodeLiveness::Undefined,
                })
        })
        .collect())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use edm_ipc::testing::TestDomain;

    #[test]
    fn a_second_claim_is_refused_naming_the_holder_and_a_released_role_is_free_again() {
        let domain = TestDomain::new().unwrap();
        let a = IpcNode::create("edm-role-a", domain.settings()).unwrap();
        let b = IpcNode::create("edm-role-b", domain.settings()).unwrap();
        let claim = InstanceClaim::acquire(&a, "p1", "edm-test-role").unwrap();
        assert_eq!(claim.service_name(), "edm/p1/instance/edm-test-role");
        match InstanceClaim::acquire(&b, "p1", "edm-test-role") {
            Err(InstanceError::AlreadyRunning { pid, role, .. }) => {
                assert_eq!(pid, std::process::id() as i32);
                assert_eq!(role, "edm-test-role");
            }
            other => panic!("expected AlreadyRunning, got {other:?}"),
        }
        // Another prefix, or another role, is another place.
        let other_prefix = InstanceClaim::acquire(&b, "p2", "edm-test-role").unwrap();
        let other_role = InstanceClaim::acquire(&b, "p1", "edm-other-role").unwrap();
        let held = holder(&b, "p1", "edm-test-role").unwrap().unwrap();
        assert_eq!((held.id, held.is_alive()), (a.id(), true));
        assert!(holder(&b, "p3", "edm-test-role").unwrap().is_none());
        drop(claim);
        assert!(holder(&b, "p1", "edm-test-role").unwrap().is_none());
        let taken = InstanceClaim::acquire(&b, "p1", "edm-test-role").unwrap();
        drop((taken, other_prefix, other_role, a, b));
        assert!(domain.leftovers().unwrap().is_empty());
    }

    #[test]
    fn the_refusal_names_the_pid() {
        let e = InstanceError::AlreadyRunning {
            role: "edm-sim".into(),
            prefix: "lab".into(),
            pid: 4242,
            executable: Some("edm-sim".into()),
        };
        let text = e.to_string();
        assert!(text.contains("pid 4242, edm-sim"), "{text}");
        assert!(text.contains("edm/lab"), "{text}");
    }
}
