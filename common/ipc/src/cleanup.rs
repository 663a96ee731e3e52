//! Listing and removing every iceoryx2 file of one prefix / root path (tests, CI, and a
//! manual "reset" after crashes). Use only when no process of that domain runs.
//!
//! What iceoryx2 0.10 creates (observed):
//! - in `/dev/shm`: `<prefix><hash>_<id>.{data,dynamic,connection,event_mgmt}` per service
//!   and port, and `<prefix><hash>_node.0_10_0.global_mgmt`, a node counter that iceoryx2
//!   keeps **on purpose** after the last node is gone (it is never removed by a drop);
//! - under the root path: `services/<prefix>….service`, `nodes/<prefix><id>.node_monitor*`,
//!   `nodes/<id>/<prefix>…{details,service_tag,port_tag}`, and `<prefix><id>.event`
//!   (the listeners' unix-datagram sockets). A clean drop removes all of them but leaves
//!   the (shared) directories `services/` and `nodes/`.
//!
//! The /dev/shm names depend on the prefix only, not on the root path: the prefix is what
//! separates two domains in /dev/shm.

use std::path::{Path, PathBuf};

use crate::settings::IpcSettings;

/// Where POSIX shared memory objects live on Linux.
pub const SHM_DIR: &str = "/dev/shm";

/// Suffix of the node counter iceoryx2 keeps in /dev/shm after the last node is gone.
pub const GLOBAL_MGMT_SUFFIX: &str = ".global_mgmt";

/// Why listing or removing files failed.
#[derive(Debug, thiserror::Error)]
pub enum CleanupError {
    /// An empty prefix would match every file.
    #[error("refusing to list or remove iceoryx2 files with an empty prefix")]
    EmptyPrefix,
    /// A directory could not be read or an entry not removed.
    #[error("{action} {path}")]
    Io {
        /// "reading" or "removing".
        action: &'static str,
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// iceoryx2 files of one prefix.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct IpcFiles {
    /// Shared memory objects in [`SHM_DIR`].
    pub shm: Vec<PathBuf>,
    /// Files (and sockets) below the root path.
    pub root: Vec<PathBuf>,
}

impl IpcFiles {
    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.shm.is_empty() && self.root.is_empty()
    }

    /// How many there are.
    pub fn len(&self) -> usize {
        self.shm.len() + self.root.len()
    }

    /// All paths, shared memory first.
    pub fn iter(&self) -> impl Iterator<Item = &PathBuf> {
        self.shm.iter().chain(self.root.iter())
    }

    /// The same set without iceoryx2's persistent node counter (`*.global_mgmt`), i.e. what
    /// must be gone after every node of the domain was dropped cleanly.
    pub fn without_node_counter(mut self) -> Self {
        self.shm.retain(|path| {
            !path
                .file_name()
                .and_then(|name| name.to_str())
                .is_some_and(|name| name.ends_with(GLOBAL_MGMT_SUFFIX))
        });
        self
    }
}

/// Lists the iceoryx2 files of `prefix`: entries of /dev/shm and (recursively) of `root`
/// whose file name starts with `prefix`. A missing `root` has no files.
pub fn list_ipc_files(prefix: &str, root: &Path) -> Result<IpcFiles, CleanupError> {
    if prefix.is_empty() {
        return Err(CleanupError::EmptyPrefix);
    }
    let mut files = IpcFiles::default();
    collect(
        Path::new(SHM_DIR),
        prefix,
        false,
        &mut files.shm,
        &mut Vec::new(),
    )?;
    collect(root, prefix, true, &mut files.root, &mut Vec::new())?;
    files.shm.sort();
    files.root.sort();
    Ok(files)
}

/// Removes the iceoryx2 files of `prefix` (see [`list_ipc_files`]), then the directories
/// below `root` that became empty, and `root` itself if it is empty. Returns what was
/// removed. Only for a domain in which no process runs.
pub fn remove_ipc_files(prefix: &str, root: &Path) -> Result<IpcFiles, CleanupError> {
    let files = list_ipc_files(prefix, root)?;
    for path in files.iter() {
        match std::fs::remove_file(path) {
            Ok(()) => {}
            // Removed meanwhile (another cleanup, or its owner dropped it): fine.
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(source) => {
                return Err(CleanupError::Io {
                    action: "removing",
                    path: path.clone(),
                    source,
                });
            }
        }
    }
    let mut dirs = Vec::new();
    collect(root, prefix, true, &mut Vec::new(), &mut dirs)?;
    // Deepest first; a directory that is not empty (another prefix) simply stays.
    dirs.sort_by_key(|dir| std::cmp::Reverse(dir.components().count()));
    for dir in dirs.iter().map(PathBuf::as_path).chain([root]) {
        let _ = std::fs::remove_dir(dir);
    }
    Ok(files)
}

impl IpcSettings {
    /// [`list_ipc_files`] for these settings' prefix and root path.
    pub fn list_files(&self) -> Result<IpcFiles, CleanupError> {
        list_ipc_files(self.prefix(), self.root_path())
    }

    /// [`remove_ipc_files`] for these settings' prefix and root path.
    pub fn remove_files(&self) -> Result<IpcFiles, CleanupError> {
        remove_ipc_files(self.prefix(), self.root_path())
    }
}

fn collect(
    dir: &Path,
    prefix: &str,
    recurse: bool,
    files: &mut Vec<PathBuf>,
    dirs: &mut Vec<PathBuf>,
) -> Result<(), CleanupError> {
    let read_error = |source| CleanupError::Io {
        action: "reading",
        path: dir.to_path_buf(),
        source,
    };
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(read_error(e)),
    };
    for entry in entries {
        let entry = entry.map_err(read_error)?;
        let path = entry.path();
        let is_dir = entry.file_type().map_err(read_error)?.is_dir();
        if is_dir {
            if recurse {
                dirs.push(path.clone());
                collect(&path, prefix, recurse, files, dirs)?;
            }
        } else if entry.file_name().to_string_lossy().starts_with(prefix) {
            files.push(path);
        }
    }
    Ok(())
}

/// Removes iceoryx2's persistent node counter (`*.global_mgmt` in /dev/shm) when no node of
/// the domain is left (after removing dead nodes' resources), so that the last process of a
/// domain leaves no shared memory behind.
/// Call it after the process dropped its own node. Returns true if it removed the counter.
///
/// iceoryx2 keeps the counter on purpose (it numbers nodes across process lifetimes) and
/// documents its removal as safe only when no process uses the domain; the check and the
/// removal are not atomic, so a node created in between would start counting from zero
/// again — harmless for uniqueness here, since node ids also carry the process id and time.
pub fn release_domain_if_unused(
    settings: &IpcSettings,
) -> Result<bool, crate::node::NodeListError> {
    // Dead peers that nobody cleaned yet (killed since the last janitor pass) would keep the
    // domain "in use" for ever once the last live process is gone: clean them first.
    crate::node::cleanup_dead_nodes(settings)?;
    if !crate::node::list_nodes(settings)?.is_empty() {
        return Ok(false);
    }
    // SAFETY: no node of this domain exists (checked just above); see the race note above.
    let removed =
        unsafe { iceoryx2::testing::remove_global_mgmt_segment::<crate::Ipc>(settings.config()) };
    Ok(removed.unwrap_or(false))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_and_removes_only_the_given_prefix() {
        let pid = std::process::id();
        let prefix = format!("edmclean{pid}_");
        let other = format!("edmcleanother{pid}_");
        let root = std::env::temp_dir().join(format!("edm-ipc-clean-{pid}"));
        let node_dir = root.join("nodes").join("1234");
        std::fs::create_dir_all(&node_dir).unwrap();
        std::fs::create_dir_all(root.join("services")).unwrap();
        let ours = [
            PathBuf::from(SHM_DIR).join(format!("{prefix}abc_1.data")),
            PathBuf::from(SHM_DIR).join(format!("{prefix}abc_node.0_10_0.global_mgmt")),
            root.join("services").join(format!("{prefix}x.service")),
            node_dir.join(format!("{prefix}node.details")),
            root.join(format!("{prefix}77.event")),
        ];
        let theirs = [
            PathBuf::from(SHM_DIR).join(format!("{other}abc_1.data")),
            root.join("services").join(format!("{other}x.service")),
        ];
        for path in ours.iter().chain(&theirs) {
            std::fs::write(path, b"").unwrap();
        }

        let listed = list_ipc_files(&prefix, &root).unwrap();
        assert_eq!(listed.len(), ours.len());
        assert_eq!(listed.shm.len(), 2);
        assert_eq!(listed.clone().without_node_counter().shm.len(), 1);

        let removed = remove_ipc_files(&prefix, &root).unwrap();
        assert_eq!(removed, listed);
        assert!(list_ipc_files(&prefix, &root).unwrap().is_empty());
        assert!(!node_dir.exists(), "empty node directory must go");
        // The other prefix is untouched, and so is the directory that still holds it.
        assert!(theirs.iter().all(|path| path.exists()));
        assert!(root.join("services").exists());

        assert_eq!(remove_ipc_files(&other, &root).unwrap().len(), 2);
        assert!(!root.exists(), "an empty root goes too");
    }

    #[test]
    fn empty_prefix_is_refused_and_missing_root_is_empty() {
        assert!(matches!(
            list_ipc_files("", Path::new("/tmp")),
            Err(CleanupError::EmptyPrefix)
        ));
        let files = list_ipc_files("edm-no-such-prefix-", Path::new("/nonexistent/x")).unwrap();
        assert!(files.is_empty());
    }
}
