//! Owner-only permissions on a domain's files.
//!
//! iceoryx2 0.10 creates every shared-memory segment and file owner-only (0600) except one:
//! the node counter `<prefix>…_node.<version>.global_mgmt` in /dev/shm, which its
//! `GlobalManagementSegment::open_or_create` builds with `enable_global_access(true)` — the
//! counter numbers nodes across processes, and iceoryx2 lets processes of *other users* in
//! the same domain count with it, so it applies 0666 explicitly (`fchmod`; the umask does not
//! change it). Any local user could then write the counter (they cannot reach the data
//! segments, but they can disturb node numbering) or fill it with garbage.
//!
//! We do not share a domain between users, so [`restrict_domain_files`] takes the group and
//! other bits off every file of the domain that this process's user owns; [`crate::IpcNode`]
//! calls it after creating its node. Opening a segment in iceoryx2 0.10 only checks the
//! owner's read bit (its "initialised" marker), which this leaves alone. What remains is a
//! window between iceoryx2's `fchmod` and ours (microseconds, once per domain): a private
//! `/dev/shm` mount (a mount namespace, systemd's `PrivateIPC=`/`PrivateTmp=`) closes that
//! too; `RELIABILITY.md` says so.

use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::PathBuf;

use crate::cleanup::CleanupError;
use crate::settings::IpcSettings;

/// The permission bits of group and others.
pub const GROUP_OTHER_BITS: u32 = 0o077;

/// What [`restrict_domain_files`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Restricted {
    /// Files whose group/other bits were removed, with their mode before.
    pub changed: Vec<(PathBuf, u32)>,
    /// Files open to group/other that belong to another user (left as they are).
    pub foreign: Vec<(PathBuf, u32)>,
}

/// Removes the group and other permission bits from every file of the domain (see
/// [`crate::list_ipc_files`]) that the effective user owns; files that vanish meanwhile are
/// skipped.
pub fn restrict_domain_files(settings: &IpcSettings) -> Result<Restricted, CleanupError> {
    // SAFETY: geteuid(2) has no preconditions and cannot fail.
    let uid = unsafe { libc::geteuid() };
    let mut report = Restricted::default();
    for path in settings.list_files()?.iter() {
        let Ok(meta) = std::fs::symlink_metadata(path) else {
            continue;
        };
        let mode = meta.mode() & 0o7777;
        if mode & GROUP_OTHER_BITS == 0 || meta.file_type().is_symlink() {
            continue;
        }
        if meta.uid() != uid {
            report.foreign.push((path.clone(), mode));
            continue;
        }
        match std::fs::set_permissions(
            path,
            std::fs::Permissions::from_mode(mode & !GROUP_OTHER_BITS),
        ) {
            Ok(()) => report.changed.push((path.clone(), mode)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(source) => {
                return Err(CleanupError::Io {
                    action: "restricting the permissions of",
                    path: path.clone(),
                    source,
                });
            }
        }
    }
    Ok(report)
}

/// Every file of the domain that group or others can access, with its mode (for tests and
/// `edm status`): empty when the domain is private to its user.
pub fn accessible_to_others(settings: &IpcSettings) -> Result<Vec<(PathBuf, u32)>, CleanupError> {
    let mut open = Vec::new();
    for path in settings.list_files()?.iter() {
        if let Ok(meta) = std::fs::symlink_metadata(path) {
            let mode = meta.mode() & 0o7777;
            if mode & GROUP_OTHER_BITS != 0 {
                open.push((path.clone(), mode));
            }
        }
    }
    Ok(open)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::IpcNode;
    use crate::testing::TestDomain;

    #[test]
    fn a_node_leaves_no_file_of_its_domain_open_to_others() {
        let domain = TestDomain::new().unwrap();
        let node = IpcNode::create("perm-test", domain.settings()).unwrap();
        let files = domain.settings().list_files().unwrap();
        assert!(
            files.shm.iter().any(|p| p
                .to_string_lossy()
                .ends_with(crate::cleanup::GLOBAL_MGMT_SUFFIX)),
            "the node counter exists: {files:?}"
        );
        assert_eq!(accessible_to_others(domain.settings()).unwrap(), vec![]);
        // A second node opens the restricted counter (iceoryx2 checks only the owner bits).
        let second = IpcNode::create("perm-test-2", domain.settings()).unwrap();
        assert_ne!(node.id(), second.id());
        drop((node, second));
    }

    #[test]
    fn iceoryx2_alone_makes_the_node_counter_world_writable() {
        // The premise of this module, so the test above can fail: should a new iceoryx2
        // stop doing this, this test says so and the module's text must change.
        let domain = TestDomain::new().unwrap();
        let node = iceoryx2::prelude::NodeBuilder::new()
            .config(domain.settings().config())
            .signal_handling_mode(iceoryx2::prelude::SignalHandlingMode::Disabled)
            .create::<crate::Ipc>()
            .unwrap();
        let open = accessible_to_others(domain.settings()).unwrap();
        assert!(
            open.iter().any(|(path, mode)| path
                .to_string_lossy()
                .ends_with(crate::cleanup::GLOBAL_MGMT_SUFFIX)
                && mode & 0o022 == 0o022),
            "{open:?}"
        );
        assert_eq!(open.len(), 1, "only the node counter: {open:?}");
        drop(node);
    }

    #[test]
    fn restricting_takes_only_group_and_other_bits() {
        let domain = TestDomain::new().unwrap();
        let root = domain.settings().root_path();
        std::fs::create_dir_all(root).unwrap();
        let file = root.join(format!("{}probe.service", domain.settings().prefix()));
        std::fs::write(&file, b"").unwrap();
        std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o646)).unwrap();
        let report = restrict_domain_files(domain.settings()).unwrap();
        assert_eq!(report.changed, vec![(file.clone(), 0o646)]);
        let mode = std::fs::metadata(&file).unwrap().mode() & 0o7777;
        assert_eq!(mode, 0o600, "owner bits kept, the rest gone");
        assert!(accessible_to_others(domain.settings()).unwrap().is_empty());
    }
}
