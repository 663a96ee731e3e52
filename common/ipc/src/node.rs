//! Nodes: creation with the explicit settings, dead-node cleanup, listing nodes.

use core::time::Duration;
use std::path::PathBuf;

use iceoryx2::node::{
    NodeCleanupFailure, NodeCreationFailure, NodeListFailure, NodeState, NodeView,
};
use iceoryx2::prelude::{CallbackProgression, Node, NodeBuilder, NodeName, SignalHandlingMode};

use crate::Ipc;
use crate::cleanup::CleanupError;
use crate::permissions::{Restricted, restrict_domain_files};
use crate::settings::IpcSettings;
use crate::shutdown::{ShutdownError, install_signal_handlers};

/// Why a node could not be created.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// The name is not a valid iceoryx2 node name (too long: at most 128 bytes).
    #[error("invalid node name {name:?}")]
    InvalidName {
        /// The rejected name.
        name: String,
    },
    /// iceoryx2 refused to create the node.
    #[error(
        "creating iceoryx2 node {name:?} under root path {} with file prefix {prefix:?} failed \
         (check that the root path exists or can be created and is writable, and that /dev/shm \
         is writable; --ipc-root / EDM_IPC_ROOT and --ipc-prefix / EDM_IPC_PREFIX choose them)",
        root.display()
    )]
    Create {
        /// The node name.
        name: String,
        /// The domain's iceoryx2 file prefix.
        prefix: String,
        /// The domain's root path.
        root: PathBuf,
        /// iceoryx2's reason.
        source: NodeCreationFailure,
    },
    /// The start-up scan for dead nodes failed.
    #[error(
        "looking for dead iceoryx2 nodes under root path {} with file prefix {prefix:?} before \
         creating node {name:?} (check that the root path is readable)",
        root.display()
    )]
    List {
        /// The node name.
        name: String,
        /// The domain's iceoryx2 file prefix.
        prefix: String,
        /// The domain's root path.
        root: PathBuf,
        /// Why the listing failed.
        source: NodeListError,
    },
    /// The SIGINT/SIGTERM handlers could not be installed.
    #[error(transparent)]
    Signals(#[from] ShutdownError),
}

/// Why the nodes of an iceoryx2 domain could not be listed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("listing iceoryx2 nodes failed")]
pub struct NodeListError(#[source] pub NodeListFailure);

/// Whether a node's process is alive, as far as iceoryx2 can tell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeLiveness {
    /// The owning process holds its node-monitor lock.
    Alive,
    /// The process is gone and left the node's resources behind.
    Dead,
    /// No permission to find out.
    Inaccessible,
    /// Inconsistent or half-created node files.
    Undefined,
}

/// One node of an iceoryx2 domain (for a `status` command or to notice a dead peer).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeInfo {
    /// iceoryx2's unique node id.
    pub id: u128,
    /// The node name ("" when the details are unreadable).
    pub name: String,
    /// The owning process id, when readable.
    pub pid: Option<i32>,
    /// The owning executable's file name, when readable.
    pub executable: Option<String>,
    /// Alive or dead.
    pub liveness: NodeLiveness,
}

impl NodeInfo {
    fn from_state(state: &NodeState<Ipc>) -> Self {
        let (liveness, details) = match state {
            NodeState::Alive(view) => (NodeLiveness::Alive, view.details().as_ref()),
            NodeState::Dead(view) => (NodeLiveness::Dead, view.details().as_ref()),
            NodeState::Inaccessible(_) => (NodeLiveness::Inaccessible, None),
            NodeState::Undefined(_) => (NodeLiveness::Undefined, None),
        };
        Self {
            id: state.node_id().value(),
            name: details.map_or_else(String::new, |d| d.name().as_str().to_owned()),
            pid: details.map(|d| d.process_id().value()),
            executable: details.map(|d| d.executable().to_string()),
            liveness,
        }
    }

    /// True when the node's process is alive.
    pub fn is_alive(&self) -> bool {
        self.liveness == NodeLiveness::Alive
    }
}

/// What a dead-node cleanup did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct DeadNodeCleanup {
    /// Dead nodes whose resources this call removed.
    pub removed: Vec<NodeInfo>,
    /// Dead nodes that could not be cleaned, with iceoryx2's reason.
    pub failed: Vec<(NodeInfo, NodeCleanupFailure)>,
}

/// Lists every node of the domain `settings` describe (prefix + root path).
pub fn list_nodes(settings: &IpcSettings) -> Result<Vec<NodeInfo>, NodeListError> {
    let mut nodes = Vec::new();
    Node::<Ipc>::list(settings.config(), |state| {
        nodes.push(NodeInfo::from_state(&state));
        CallbackProgression::Continue
    })
    .map_err(NodeListError)?;
    Ok(nodes)
}

/// How long a dead-node cleanup waits for another cleaner of the same node.
pub const CLEANUP_TIMEOUT: Duration = Duration::from_secs(1);

/// Removes the stale resources of every dead node of the domain (what a crashed process
/// left in /dev/shm and the root path, and its ports in live services). Waits up to
/// [`CLEANUP_TIMEOUT`] per node when another thread or process is cleaning it.
pub fn cleanup_dead_nodes(settings: &IpcSettings) -> Result<DeadNodeCleanup, NodeListError> {
    // Without it, a dead node whose details file is gone is "cleaned" in iceoryx2's default
    // domain and stays (see crate::global_config).
    crate::global_config::adopt_once(settings);
    let mut dead = Vec::new();
    Node::<Ipc>::list(settings.config(), |state| {
        if let NodeState::Dead(view) = &state {
            dead.push((NodeInfo::from_state(&state), view.clone()));
        }
        CallbackProgression::Continue
    })
    .map_err(NodeListError)?;

    let mut report = DeadNodeCleanup::default();
    for (info, view) in dead {
        // Blocking with a timeout, not `try_`: iceoryx2 0.10 lets only one thread per
        // *process* clean at a time (a process-wide flag, whatever the domain), and
        // `try_remove_stale_resources` then fails with AnotherInstanceIsCleaningUpTheNode
        // for an unrelated node.
        match view.blocking_remove_stale_resources(CLEANUP_TIMEOUT) {
            Ok(()) => report.removed.push(info),
            // Another process finished it meanwhile.
            Err(NodeCleanupFailure::ResourcesAlreadyCleanedUp) => {}
            Err(e) => report.failed.push((info, e)),
        }
    }
    Ok(report)
}

/// An iceoryx2 node created from [`IpcSettings`], after cleaning up dead nodes.
#[derive(Debug)]
pub struct IpcNode {
    node: Node<Ipc>,
    settings: IpcSettings,
    startup_cleanup: DeadNodeCleanup,
    permissions: Result<Restricted, CleanupError>,
}

impl IpcNode {
    /// Creates the node `name` (≤ 128 bytes; need not be unique). Before that it installs
    /// the SIGINT/SIGTERM handlers ([`crate::shutdown`]) and removes the resources of dead
    /// nodes of the same domain ([`IpcNode::startup_cleanup`] says which).
    ///
    /// The node is built with `SignalHandlingMode::Disabled`: loops check
    /// [`crate::shutdown_requested`] instead of iceoryx2's consuming signal check.
    pub fn create(name: &str, settings: &IpcSettings) -> Result<Self, NodeError> {
        install_signal_handlers()?;
        let node_name = NodeName::new(name).map_err(|_| NodeError::InvalidName {
            name: name.to_owned(),
        })?;
        let startup_cleanup = cleanup_dead_nodes(settings).map_err(|source| NodeError::List {
            name: name.to_owned(),
            prefix: settings.prefix().to_owned(),
            root: settings.root_path().to_path_buf(),
            source,
        })?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .config(settings.config())
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Ipc>()
            .map_err(|source| NodeError::Create {
                name: name.to_owned(),
                prefix: settings.prefix().to_owned(),
                root: settings.root_path().to_path_buf(),
                source,
            })?;
        // iceoryx2 creates the domain's node counter world-writable (see
        // [`crate::permissions`]): take that back now that it exists.
        let permissions = restrict_domain_files(settings);
        Ok(Self {
            node,
            settings: settings.clone(),
            startup_cleanup,
            permissions,
        })
    }

    /// The iceoryx2 node, for anything this crate does not wrap.
    pub fn node(&self) -> &Node<Ipc> {
        &self.node
    }

    /// The settings the node was created with.
    pub fn settings(&self) -> &IpcSettings {
        &self.settings
    }

    /// The node name.
    pub fn name(&self) -> &str {
        self.node.name().as_str()
    }

    /// iceoryx2's unique id of this node.
    pub fn id(&self) -> u128 {
        self.node.id().value()
    }

    /// The dead nodes [`IpcNode::create`] cleaned up before creating this node.
    pub fn startup_cleanup(&self) -> &DeadNodeCleanup {
        &self.startup_cleanup
    }

    /// What [`IpcNode::create`] did to the permissions of the domain's files (group and
    /// other bits removed, see [`crate::permissions`]), or why it could not.
    pub fn permissions(&self) -> &Result<Restricted, CleanupError> {
        &self.permissions
    }

    /// Cleans up dead nodes again (e.g. periodically in a supervising process).
    pub fn cleanup_dead_nodes(&self) -> Result<DeadNodeCleanup, NodeListError> {
        cleanup_dead_nodes(&self.settings)
    }

    /// Lists the nodes of this node's domain.
    pub fn list_nodes(&self) -> Result<Vec<NodeInfo>, NodeListError> {
        list_nodes(&self.settings)
    }
}
