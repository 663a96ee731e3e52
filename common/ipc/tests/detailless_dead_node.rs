//! A dead node whose details file is gone (its process was SIGKILLed while it was being
//! created, or while another process cleaned it up) is cleaned up like any dead node.
//!
//! iceoryx2 0.10 cleans such a node with its *global* config instead of the node's own
//! (`edm_ipc::global_config` explains it); before `cleanup_dead_nodes` made this domain's
//! config the global one, the node and its files stayed for ever (42 of them after the
//! 10-minute fault-injection run). This test makes one on purpose: a child process with a
//! node and a port, its details file removed, then SIGKILLed.
//!
//! Its own test binary: iceoryx2's global config is set once per process, and this test
//! needs it to be its domain's.

// Test code: a failed unwrap is a failed test (clippy.toml allows it only inside #[test]).
#![allow(clippy::unwrap_used)]

mod common;

use std::time::Duration;

use common::{CHILD_ENV, READY, Sample, send_signal, spawn_child, wait_exit, wait_ready};
use edm_ipc::stream::{StreamPublisher, StreamSettings};
use edm_ipc::testing::TestDomain;
use edm_ipc::{IpcNode, IpcSettings, NodeLiveness, cleanup_dead_nodes, list_nodes};

#[test]
#[ignore = "runs only as a child process of the other tests"]
fn child() {
    let Ok(mode) = std::env::var(CHILD_ENV) else {
        return;
    };
    assert_eq!(mode, "node-with-port");
    let settings = IpcSettings::builder()
        .env_overrides()
        .unwrap()
        .build()
        .unwrap();
    let node = IpcNode::create("doomed", &settings).unwrap();
    let _publisher = StreamPublisher::<Sample>::create(
        &node,
        "edm/test/detailless",
        &StreamSettings::latest_value(),
    )
    .unwrap();
    println!("{READY}");
    std::thread::sleep(Duration::from_secs(60));
}

#[test]
fn a_dead_node_without_details_is_cleaned_and_leaves_nothing() {
    let domain = TestDomain::new().unwrap();
    let (mut child, mut stdout) = spawn_child("child", "node-with-port", &domain);
    wait_ready(&mut stdout);
    let nodes = list_nodes(domain.settings()).unwrap();
    assert_eq!(nodes.len(), 1, "{nodes:?}");
    let id = nodes[0].id;

    // What a kill in the middle of a creation or a cleanup leaves: no details file.
    let node_dir = domain
        .settings()
        .root_path()
        .join("nodes")
        .join(id.to_string());
    let details: Vec<_> = std::fs::read_dir(&node_dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with("node.details"))
        .collect();
    assert_eq!(details.len(), 1, "the node's details file in {node_dir:?}");
    std::fs::remove_file(&details[0]).unwrap();
    send_signal(&child, libc::SIGKILL);
    wait_exit(&mut child, Duration::from_secs(30));

    let nodes = list_nodes(domain.settings()).unwrap();
    assert_eq!(nodes.len(), 1, "{nodes:?}");
    assert_eq!(nodes[0].liveness, NodeLiveness::Dead);
    assert_eq!(nodes[0].pid, None, "no details: no process named");

    let cleanup = cleanup_dead_nodes(domain.settings()).unwrap();
    assert!(cleanup.failed.is_empty(), "{:?}", cleanup.failed);
    assert_eq!(cleanup.removed.len(), 1, "{cleanup:?}");
    assert!(list_nodes(domain.settings()).unwrap().is_empty());

    // A node of our own comes and goes: then only iceoryx2's node counter may remain.
    drop(IpcNode::create("survivor", domain.settings()).unwrap());
    let left = domain.leftovers().unwrap().without_node_counter();
    assert!(left.is_empty(), "left: {left:?}");
}
