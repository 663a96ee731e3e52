//! Cleaning up a dead domain: what `edm cleanup` does after every process of a domain was
//! killed (SIGKILL, power loss of a container), when nothing is left to remove the shared
//! memory and files iceoryx2 left behind.
//!
//! Safe by refusing: while any node of the domain is alive (or cannot be inspected, e.g.
//! another user's), nothing is removed. Otherwise the dead nodes' stale resources are
//! removed the iceoryx2 way first ([`cleanup_dead_nodes`]), then every remaining file of
//! the domain's prefix in /dev/shm and below the root path ([`remove_ipc_files`]), the node
//! counter included. A process that starts *during* the cleanup can lose its files: do not
//! start one meanwhile (the check and the removal are not atomic; iceoryx2 offers no lock).

use std::time::Duration;

use crate::cleanup::{CleanupError, IpcFiles, remove_ipc_files};
use crate::node::{NodeInfo, NodeListError, NodeLiveness, cleanup_dead_nodes, list_nodes};
use crate::settings::IpcSettings;

/// How long a half-created node ([`NodeLiveness::Undefined`]) may take to become alive
/// before it is taken for a crashed one.
pub const UNDEFINED_GRACE: Duration = Duration::from_millis(200);

/// Why a domain was not cleaned.
#[derive(Debug, thiserror::Error)]
pub enum DomainCleanupError {
    /// A process of the domain runs (or cannot be inspected): nothing was removed.
    #[error(
        "refusing to clean iceoryx2 domain {prefix:?} (root {root}): {} process(es) of it are \
         running or cannot be inspected: {}; stop them first",
        live.len(),
        live.iter().map(describe).collect::<Vec<_>>().join(", ")
    )]
    Live {
        /// The domain's iceoryx2 prefix.
        prefix: String,
        /// The domain's root path.
        root: String,
        /// The nodes that are alive or inaccessible.
        live: Vec<NodeInfo>,
    },
    /// The domain's nodes could not be listed.
    #[error("listing the nodes of iceoryx2 domain {prefix:?}")]
    List {
        /// The domain's iceoryx2 prefix.
        prefix: String,
        /// Why.
        #[source]
        source: NodeListError,
    },
    /// A file could not be removed.
    #[error(transparent)]
    Files(#[from] CleanupError),
}

/// What [`clean_dead_domain`] removed.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct DomainCleanup {
    /// Dead nodes whose resources iceoryx2 removed.
    pub dead_nodes: Vec<NodeInfo>,
    /// The files removed after that (what iceoryx2's cleanup left, the node counter).
    pub files: IpcFiles,
}

/// `name (pid N, state)` of a node, for messages.
pub fn describe(n: &NodeInfo) -> String {
    let state = match n.liveness {
        NodeLiveness::Alive => "alive",
        NodeLiveness::Dead => "dead",
        NodeLiveness::Inaccessible => "inaccessible",
        NodeLiveness::Undefined => "being created",
    };
    let name = if n.name.is_empty() { "?" } else { &n.name };
    match n.pid {
        Some(pid) => format!("{name} (pid {pid}, {state})"),
        None => format!("{name} ({state})"),
    }
}

/// The nodes of the domain that stop a cleanup: alive or inaccessible ones, and
/// half-created ones that are still so after [`UNDEFINED_GRACE`] are *not* among them.
pub fn live_nodes(settings: &IpcSettings) -> Result<Vec<NodeInfo>, NodeListError> {
    let blocking =
        |n: &NodeInfo| matches!(n.liveness, NodeLiveness::Alive | NodeLiveness::Inaccessible);
    let nodes = list_nodes(settings)?;
    if nodes.iter().any(|n| n.liveness == NodeLiveness::Undefined) {
        // Maybe a process is creating its node right now: look again after the grace.
        std::thread::sleep(UNDEFINED_GRACE);
        return Ok(list_nodes(settings)?.into_iter().filter(blocking).collect());
    }
    Ok(nodes.into_iter().filter(blocking).collect())
}

/// Removes everything a dead domain left behind, or refuses while a process of it runs
/// (see the module documentation).
pub fn clean_dead_domain(settings: &IpcSettings) -> Result<DomainCleanup, DomainCleanupError> {
    let list_error = |source| DomainCleanupError::List {
        prefix: settings.prefix().to_owned(),
        source,
    };
    let live = live_nodes(settings).map_err(list_error)?;
    if !live.is_empty() {
        return Err(DomainCleanupError::Live {
            prefix: settings.prefix().to_owned(),
            root: settings.root_path().display().to_string(),
            live,
        });
    }
    let dead = cleanup_dead_nodes(settings).map_err(list_error)?;
    let files = remove_ipc_files(settings.prefix(), settings.root_path())?;
    Ok(DomainCleanup {
        dead_nodes: dead.removed,
        files,
    })
}

/// Removes the static configs of services whose creation never finished — a process was
/// SIGKILLed while creating the service, so iceoryx2 0.10 answers every later open with
/// `HangsInCreation`, for ever. Such a file under `<root>/services/` still has the mode 0600
/// iceoryx2 writes it with (it becomes 0400 when the creation completes) and is older than
/// `older_than`. Returns the files removed.
pub fn remove_hung_services(
    settings: &IpcSettings,
    older_than: Duration,
) -> Result<Vec<std::path::PathBuf>, CleanupError> {
    use std::os::unix::fs::PermissionsExt;
    let dir = settings.root_path().join("services");
    let mut removed = Vec::new();
    let entries = match std::fs::read_dir(&dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(removed),
        Err(source) => {
            return Err(CleanupError::Io {
                action: "reading",
                path: dir,
                source,
            });
        }
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if !name.starts_with(settings.prefix()) || !name.ends_with(".service") {
            continue;
        }
        let Ok(meta) = entry.metadata() else { continue };
        // iceoryx2 writes a service's static config with mode 0600 and makes it 0400 when
        // the creation is complete.
        let unfinished = meta.permissions().mode() & 0o777 == 0o600;
        let old = meta
            .modified()
            .ok()
            .and_then(|m| m.elapsed().ok())
            .is_some_and(|age| age > older_than);
        if unfinished && old && std::fs::remove_file(entry.path()).is_ok() {
            removed.push(entry.path());
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::IpcNode;
    use crate::testing::TestDomain;

    #[test]
    fn a_live_domain_is_refused_and_an_idle_one_is_emptied() {
        let domain = TestDomain::new().unwrap();
        let node = IpcNode::create("edm-cleanup-test", domain.settings()).unwrap();
        let before = domain.settings().list_files().unwrap();
        assert!(!before.is_empty());
        match clean_dead_domain(domain.settings()) {
            Err(e @ DomainCleanupError::Live { .. }) => {
                let text = e.to_string();
                let pid = std::process::id();
                assert!(
                    text.contains(&format!("edm-cleanup-test (pid {pid}, alive)")),
                    "{text}"
                );
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
        assert_eq!(
            domain.settings().list_files().unwrap(),
            before,
            "nothing removed"
        );
        drop(node);
        // The node went cleanly; its counter stays (iceoryx2 keeps it on purpose).
        let report = clean_dead_domain(domain.settings()).unwrap();
        assert!(report.dead_nodes.is_empty());
        assert!(domain.settings().list_files().unwrap().is_empty());
        assert!(!domain.settings().root_path().exists());
    }
}
