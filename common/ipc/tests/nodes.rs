//! Node creation and listing within one process.

// Test code: a failed unwrap is a failed test (clippy.toml allows it only inside #[test]).
#![allow(clippy::unwrap_used)]

use edm_ipc::testing::TestDomain;
use edm_ipc::{IpcNode, NodeError, NodeLiveness, list_nodes};

#[test]
fn nodes_are_listed_while_alive() {
    let domain = TestDomain::new().unwrap();
    assert!(list_nodes(domain.settings()).unwrap().is_empty());
    let a = IpcNode::create("alpha", domain.settings()).unwrap();
    let b = IpcNode::create("beta", domain.settings()).unwrap();
    assert!(a.startup_cleanup().removed.is_empty());
    assert_eq!(a.name(), "alpha");
    assert_ne!(a.id(), b.id());

    let mut nodes = a.list_nodes().unwrap();
    nodes.sort_by(|x, y| x.name.cmp(&y.name));
    let names: Vec<_> = nodes.iter().map(|n| n.name.as_str()).collect();
    assert_eq!(names, vec!["alpha", "beta"]);
    let pid = i32::try_from(std::process::id()).unwrap();
    assert!(nodes.iter().all(|n| n.is_alive() && n.pid == Some(pid)));
    assert!(nodes.iter().all(|n| n.liveness == NodeLiveness::Alive));

    drop(b);
    let names: Vec<_> = list_nodes(domain.settings())
        .unwrap()
        .into_iter()
        .map(|n| n.name)
        .collect();
    assert_eq!(names, vec!["alpha"]);
    drop(a);
    assert!(domain.leftovers().unwrap().is_empty());
}

#[test]
fn domains_are_isolated() {
    let first = TestDomain::new().unwrap();
    let second = TestDomain::new().unwrap();
    let _a = IpcNode::create("in-first", first.settings()).unwrap();
    let names: Vec<_> = list_nodes(second.settings())
        .unwrap()
        .into_iter()
        .map(|n| n.name)
        .collect();
    assert!(names.is_empty(), "{names:?}");
    assert!(second.leftovers().unwrap().is_empty());
    assert!(!first.leftovers().unwrap().is_empty());
}

#[test]
fn invalid_node_names_are_rejected() {
    let domain = TestDomain::new().unwrap();
    let long = "n".repeat(200);
    assert!(matches!(
        IpcNode::create(&long, domain.settings()),
        Err(NodeError::InvalidName { .. })
    ));
}
