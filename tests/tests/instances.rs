//! Issue 14's operator guarantees over real shared memory: one instance per role per
//! pipeline, `edm status`'s exit codes, `edm cleanup` after `kill -9`, and the permissions of
//! every file a pipeline creates.
#![allow(clippy::unwrap_used)]

use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::time::Duration;

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::{IpcNode, NodeLiveness, StreamPublisher, StreamSubscriber, list_nodes};
use edm_msgs::{Health, JointCommand};

const MODEL: &str = "table2_three_link";
const SECOND: Duration = Duration::from_secs(1);
/// The `edm status` exit codes (`edm status --help`).
const HEALTHY: i32 = 0;
const DEGRADED: i32 = 3;
const NOT_ANSWERING: i32 = 4;

/// The args that start `role` in pipeline `prefix`.
fn role_args(role: &str, prefix: &str) -> Vec<String> {
    let mut args = vec!["--model", MODEL, "--prefix", prefix];
    if role == "edm-disturbance" {
        args.extend(["--rate", "200"]);
    }
    args.into_iter().map(str::to_owned).collect()
}

fn spawn_role(p: &mut Pipeline, role: &str, prefix: &str) -> usize {
    let args = role_args(role, prefix);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    p.spawn(role, &args)
}

/// The live pid holding `role` of `prefix`, as a third node sees it.
fn holder_pid(node: &IpcNode, prefix: &str, role: &str) -> Option<i32> {
    edm_service::instance::holder(node, prefix, role)
        .unwrap()
        .filter(|h| h.is_alive())
        .and_then(|h| h.pid)
}

fn wait_holder(p: &mut Pipeline, node: &IpcNode, prefix: &str, role: &str, index: usize) {
    let pid = p.process(index).pid();
    let held = wait_until(20 * SECOND, || holder_pid(node, prefix, role) == Some(pid));
    assert!(
        held,
        "{role} (pid {pid}) never held its role; stderr:\n{}",
        p.process(index).stderr()
    );
}

/// Runs `edm args…` in the pipeline's domain to its end; returns its exit code and stderr.
fn edm(p: &mut Pipeline, args: &[&str]) -> (Option<i32>, String) {
    let i = p.spawn("edm", args);
    let code = p.process(i).wait(60 * SECOND);
    (code, p.process(i).stderr())
}

#[test]
fn a_second_instance_of_each_role_refuses_naming_the_first_and_a_dead_ones_place_is_taken() {
    let mut p = Pipeline::new("instances");
    let prefix = p.prefix.clone();
    let other = format!("{prefix}-other");
    let observer = p.node("observer");
    for role in edm_service::ROLES {
        let first = spawn_role(&mut p, role, &prefix);
        wait_holder(&mut p, &observer, &prefix, role, first);
        let first_pid = p.process(first).pid();

        let second = spawn_role(&mut p, role, &prefix);
        let code = p.process(second).wait(30 * SECOND);
        let stderr = p.process(second).stderr();
        assert_eq!(
            code,
            Some(1),
            "the second {role} must fail; stderr:\n{stderr}"
        );
        assert!(
            stderr.contains(&format!("another {role} is already running"))
                && stderr.contains(&format!("pid {first_pid}")),
            "the refusal names the running one: {stderr}"
        );
        assert!(p.process(first).running(), "the first {role} is untouched");

        // Another pipeline of the same domain is another place.
        let elsewhere = spawn_role(&mut p, role, &other);
        wait_holder(&mut p, &observer, &other, role, elsewhere);

        // kill -9 the first: a new one takes its place (its stale node cleaned first).
        p.process(first).signal(libc::SIGKILL);
        p.process(first).wait(10 * SECOND);
        let third = spawn_role(&mut p, role, &prefix);
        wait_holder(&mut p, &observer, &prefix, role, third);
        assert!(
            list_nodes(p.settings())
                .unwrap()
                .iter()
                .all(|n| n.pid != Some(first_pid)),
            "the dead {role}'s node was cleaned up"
        );

        for i in [third, elsewhere] {
            p.process(i).signal(libc::SIGTERM);
            let code = p.process(i).wait(20 * SECOND);
            assert_eq!(code, Some(0), "{role}: {}", p.process(i).stderr());
        }
    }
    drop(observer);
    // Two processes cleaning the same dead node at once (the newcomer at start-up, a peer's
    // janitor) can leave iceoryx2 0.10's remnant of it: monitor and tag files without
    // details, an "undefined" node no dead-node cleanup touches, or a dead one whose details
    // are already gone (RELIABILITY.md). Only such remnants, with no process named, may
    // remain; `edm cleanup` removes them.
    let nodes = list_nodes(p.settings()).unwrap();
    assert!(
        nodes
            .iter()
            .all(edm_integration_tests::is_detailless_remnant),
        "{nodes:?}"
    );
    if !p.leftovers().is_empty() {
        let (code, stderr) = edm(&mut p, &["cleanup"]);
        assert_eq!(code, Some(0), "{stderr}");
    }
    assert!(p.leftovers().is_empty(), "left: {:?}", p.leftovers());
}

#[test]
fn status_exit_codes_follow_the_pipeline() {
    let mut p = Pipeline::new("status-codes");
    let prefix = p.prefix.clone();
    let status = |p: &mut Pipeline, extra: &[&str]| {
        // Slips depend on the machine's load; their rule has its own unit test.
        let mut args = vec!["status", "--prefix", &prefix, "--max-slip-fraction", "1"];
        if !extra.contains(&"--timeout") {
            args.extend(["--timeout", "0.5"]);
        }
        args.extend_from_slice(extra);
        edm(p, &args)
    };
    let (code, stderr) = status(&mut p, &[]);
    assert_eq!(code, Some(NOT_ANSWERING), "no service yet: {stderr}");

    let service = spawn_role(&mut p, "edm-disturbance", &prefix);
    let (code, stderr) = status(&mut p, &["--wait", "30"]);
    assert_eq!(code, Some(HEALTHY), "an idle service is healthy: {stderr}");

    // A commander that connects and then sends nothing: its commands are stale.
    let node = p.node("silent-commander");
    let bus = Bus::new(&node, &prefix).unwrap();
    let commander: StreamPublisher<JointCommand> = bus.publisher().unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    assert!(
        wait_until(20 * SECOND, || health
            .take_latest()
            .unwrap()
            .is_some_and(|h| h.peers_connected > 0)),
        "the service sees the commander"
    );
    drop(health);
    let (code, stderr) = status(&mut p, &["--timeout", "2"]);
    assert_eq!(code, Some(DEGRADED), "stale commands: {stderr}");
    drop(commander);
    drop(bus);
    drop(node);
    let (code, stderr) = status(&mut p, &["--wait", "30"]);
    assert_eq!(code, Some(HEALTHY), "the commander left: {stderr}");

    p.process(service).signal(libc::SIGKILL);
    p.process(service).wait(10 * SECOND);
    let (code, stderr) = status(&mut p, &[]);
    assert_eq!(code, Some(NOT_ANSWERING), "a dead service: {stderr}");

    let (code, stderr) = status(&mut p, &["--timeout", "nan"]);
    assert_eq!(code, Some(1), "a bad option is an error: {stderr}");
    assert!(stderr.contains("--timeout"), "{stderr}");
    let (code, _) = edm(&mut p, &["cleanup"]);
    assert_eq!(code, Some(0));
}

#[test]
fn cleanup_refuses_while_the_domain_lives_and_empties_it_after_kill_9() {
    let mut p = Pipeline::new("cleanup");
    let prefix = p.prefix.clone();
    let observer = p.node("observer");
    let mut running = Vec::new();
    for role in edm_service::ROLES {
        let i = spawn_role(&mut p, role, &prefix);
        wait_holder(&mut p, &observer, &prefix, role, i);
        running.push(i);
    }
    drop(observer);

    let (code, stderr) = edm(&mut p, &["cleanup"]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("refusing"), "{stderr}");
    let pid = p.process(running[0]).pid();
    assert!(
        stderr.contains(&format!("pid {pid}")),
        "names the live ones: {stderr}"
    );
    assert!(
        running.iter().all(|&i| p.process(i).running()),
        "nothing was disturbed"
    );

    for &i in &running {
        p.process(i).signal(libc::SIGKILL);
        p.process(i).wait(10 * SECOND);
    }
    let left = p.all_files();
    assert!(left.shm.len() > 3, "kill -9 leaves segments: {left:?}");
    assert!(
        list_nodes(p.settings())
            .unwrap()
            .iter()
            .all(|n| n.liveness == NodeLiveness::Dead),
        "every node is dead"
    );

    let (code, stderr) = edm(&mut p, &["cleanup", "--dry-run"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(p.all_files(), left, "a dry run removes nothing");

    let (code, stderr) = edm(&mut p, &["cleanup"]);
    assert_eq!(code, Some(0), "{stderr}");
    let after = p.all_files();
    assert!(
        after.is_empty(),
        "/dev/shm and the root path of the domain: {after:?}"
    );
}

#[test]
fn no_file_a_pipeline_creates_is_open_to_other_users() {
    let mut p = Pipeline::new("permissions");
    let prefix = p.prefix.clone();
    let mut running = Vec::new();
    for role in edm_service::ROLES {
        running.push(spawn_role(&mut p, role, &prefix));
    }
    // A commander and a monitor too, as separate processes.
    let commander = p.spawn(
        "edm",
        &[
            "command", "--prefix", &prefix, "--model", MODEL, "--demo", "sine", "--rate", "100",
        ],
    );
    let monitor = p.spawn("edm", &["monitor", "--prefix", &prefix, "--format", "json"]);
    running.extend([commander, monitor]);
    // Every process has its node (listing needs none of our own: no file of ours).
    let pids: Vec<i32> = running.iter().map(|&i| p.process(i).pid()).collect();
    assert!(
        wait_until(30 * SECOND, || {
            let nodes = list_nodes(p.settings()).unwrap();
            pids.iter()
                .all(|pid| nodes.iter().any(|n| n.pid == Some(*pid) && n.is_alive()))
        }),
        "every process joined"
    );
    std::thread::sleep(SECOND / 2); // their ports exist too

    let files = p.all_files();
    assert!(files.len() > 20, "a pipeline's files: {files:?}");
    assert!(
        files.shm.iter().any(|f| f
            .to_string_lossy()
            .ends_with(edm_ipc::cleanup::GLOBAL_MGMT_SUFFIX)),
        "the node counter is among them"
    );
    // SAFETY: geteuid(2) has no preconditions.
    let uid = unsafe { libc::geteuid() };
    for f in files.iter() {
        let Ok(meta) = std::fs::symlink_metadata(f) else {
            continue; // removed meanwhile (a port closed)
        };
        assert_eq!(meta.uid(), uid, "{}", f.display());
        assert_eq!(
            meta.permissions().mode() & 0o077,
            0,
            "{} is open to group or others: {:o}",
            f.display(),
            meta.permissions().mode()
        );
    }
    for &i in &running {
        p.process(i).signal(libc::SIGTERM);
        assert_eq!(
            p.process(i).wait(20 * SECOND),
            Some(0),
            "{}",
            p.process(i).stderr()
        );
    }
    assert!(p.leftovers().is_empty(), "left: {:?}", p.leftovers());
}
