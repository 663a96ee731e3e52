//! Separate processes over real shared memory: clean shutdown on SIGTERM/SIGINT, cleanup
//! after a crash, no config warning. The test binary re-executes itself as the child
//! (the ignored test `child` runs only when `EDM_IPC_TEST_CHILD` is set).

// Test code: a failed unwrap is a failed test (clippy.toml allows it only inside #[test]).
#![allow(clippy::unwrap_used)]

mod common;

use std::time::Duration;

use common::{
    CHILD_ENV, READY, Sample, eventually, read_stderr, send_signal, spawn_child, wait_exit,
    wait_ready,
};
use edm_ipc::testing::TestDomain;
use edm_ipc::{
    CallbackProgression, IpcNode, IpcSettings, NodeLiveness, StreamPublisher, StreamSettings,
    StreamSubscriber, list_nodes, new_waitset, shutdown_requested, shutdown_waker,
};
use edm_os::PeriodicTimer;

const TOPIC: &str = "edm/test/process";

/// The child side. Modes: `service` (a service loop that ends on SIGINT/SIGTERM),
/// `crash` (creates ports, then waits to be SIGKILLed), `global-config` (touches
/// iceoryx2's global config lookup, as a control for the warning check).
#[test]
#[ignore = "runs only as a child process of the other tests"]
fn child() {
    let Ok(mode) = std::env::var(CHILD_ENV) else {
        return;
    };
    match mode.as_str() {
        "service" => child_service(),
        "crash" => child_crash(),
        "global-config" => {
            let _ = iceoryx2::config::Config::global_config();
        }
        other => panic!("unknown child mode {other}"),
    }
}

fn child_settings() -> IpcSettings {
    IpcSettings::builder()
        .env_overrides()
        .unwrap()
        .build()
        .unwrap()
}

fn child_service() {
    let settings = child_settings();
    let node = IpcNode::create("service", &settings).unwrap();
    let stream = StreamSettings::latest_value();
    let publisher = StreamPublisher::<Sample>::create(&node, TOPIC, &stream).unwrap();
    let subscriber = StreamSubscriber::<Sample>::create(&node, "edm/test/cmd", &stream).unwrap();
    let timer = PeriodicTimer::new(1_000_000).unwrap();
    let waitset = new_waitset().unwrap();
    let tick = waitset.attach_notification(&timer).unwrap();
    let _cmd = subscriber.attach(&waitset).unwrap();
    let _stop = waitset
        .attach_notification(shutdown_waker().unwrap())
        .unwrap();
    println!("{READY}");
    let mut seq = 0;
    while !shutdown_requested() {
        waitset
            .wait_and_process_once(|id| {
                if id.has_event_from(&tick) && timer.read().unwrap().is_some() {
                    seq += 1;
                    publisher.publish(Sample::new(seq)).unwrap();
                }
                let _ = subscriber.take_latest().unwrap();
                CallbackProgression::Continue
            })
            .unwrap();
    }
    println!("EXIT signal={:?}", edm_ipc::shutdown_signal());
}

fn child_crash() {
    let settings = child_settings();
    let node = IpcNode::create("crasher", &settings).unwrap();
    let _publisher =
        StreamPublisher::<Sample>::create(&node, TOPIC, &StreamSettings::latest_value()).unwrap();
    println!("{READY}");
    loop {
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn assert_no_config_warning(stderr: &str) {
    assert!(
        !stderr.contains("config"),
        "iceoryx2 printed something about its config:\n{stderr}"
    );
}

fn shutdown_on(signal: i32) {
    let domain = TestDomain::new().unwrap();
    let (mut child, mut stdout) = spawn_child("child", "service", &domain);
    wait_ready(&mut stdout);

    // The service runs: its node is alive and its stream publishes.
    let nodes = list_nodes(domain.settings()).unwrap();
    assert!(
        nodes
            .iter()
            .any(|n| n.name == "service" && n.liveness == NodeLiveness::Alive)
    );
    {
        let node = IpcNode::create("observer", domain.settings()).unwrap();
        let subscriber =
            StreamSubscriber::<Sample>::create(&node, TOPIC, &StreamSettings::latest_value())
                .unwrap();
        assert!(eventually(|| subscriber.take_latest().unwrap().is_some()));
    }
    assert!(!domain.leftovers().unwrap().is_empty());

    send_signal(&child, signal);
    let status = wait_exit(&mut child, Duration::from_secs(10));
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stdout, &mut rest).unwrap();
    let stderr = read_stderr(&mut child);
    assert!(status.success(), "child failed: {status:?}\n{stderr}");
    assert!(
        rest.contains(&format!("EXIT signal=Some({signal})")),
        "{rest}"
    );
    assert_no_config_warning(&stderr);

    // Everything the service had in /dev/shm and the root path is gone.
    let leftovers = domain.leftovers().unwrap();
    assert!(leftovers.is_empty(), "left behind: {leftovers:#?}");
    assert!(list_nodes(domain.settings()).unwrap().is_empty());
}

#[test]
fn sigterm_ends_a_service_cleanly() {
    shutdown_on(libc::SIGTERM);
}

#[test]
fn sigint_ends_a_service_cleanly() {
    shutdown_on(libc::SIGINT);
}

#[test]
fn a_crashed_process_is_found_dead_and_cleaned_up() {
    let domain = TestDomain::new().unwrap();
    let node = IpcNode::create("watcher", domain.settings()).unwrap();
    let subscriber =
        StreamSubscriber::<Sample>::create(&node, TOPIC, &StreamSettings::latest_value()).unwrap();

    let (mut child, mut stdout) = spawn_child("child", "crash", &domain);
    wait_ready(&mut stdout);
    assert_eq!(subscriber.publisher_count(), 1);
    let pid = i32::try_from(child.id()).unwrap();

    send_signal(&child, libc::SIGKILL);
    let _ = wait_exit(&mut child, Duration::from_secs(10));

    let crasher = list_nodes(domain.settings())
        .unwrap()
        .into_iter()
        .find(|n| n.name == "crasher")
        .unwrap();
    assert_eq!(crasher.liveness, NodeLiveness::Dead);
    assert_eq!(crasher.pid, Some(pid));
    // The dead publisher still counts until someone cleans up.
    assert_eq!(subscriber.publisher_count(), 1);

    let report = node.cleanup_dead_nodes().unwrap();
    assert_eq!(report.removed.len(), 1, "{report:?}");
    assert_eq!(report.removed[0].name, "crasher");
    assert!(report.failed.is_empty());
    assert_eq!(subscriber.publisher_count(), 0);
    // Listeners of the stream learn that its publisher died.
    subscriber.drain_wakeups().unwrap();
    assert_eq!(subscriber.take_wakeups().publishers_dead, 1);
    assert!(
        list_nodes(domain.settings())
            .unwrap()
            .iter()
            .all(|n| n.name != "crasher")
    );

    drop((subscriber, node));
    let leftovers = domain.leftovers().unwrap();
    assert!(leftovers.is_empty(), "left behind: {leftovers:#?}");
}

#[test]
fn a_new_node_cleans_up_dead_nodes_at_start_up() {
    let domain = TestDomain::new().unwrap();
    let (mut child, mut stdout) = spawn_child("child", "crash", &domain);
    wait_ready(&mut stdout);
    send_signal(&child, libc::SIGKILL);
    let _ = wait_exit(&mut child, Duration::from_secs(10));

    let node = IpcNode::create("restarted", domain.settings()).unwrap();
    let cleaned: Vec<_> = node
        .startup_cleanup()
        .removed
        .iter()
        .map(|n| n.name.as_str())
        .collect();
    assert_eq!(cleaned, vec!["crasher"]);
    drop(node);
    assert!(domain.leftovers().unwrap().is_empty());
}

/// The check used above ("stderr mentions no config") does catch iceoryx2's warning: a
/// child that touches iceoryx2's global config lookup from an empty directory prints it.
#[test]
fn the_config_warning_check_detects_the_warning() {
    // iceoryx2 looks in ./config/, $HOME/.config/iceoryx2/ and /etc/iceoryx2/: the child runs
    // in an empty directory with an empty HOME; only the system-wide file cannot be hidden.
    let system_config = std::path::Path::new("/etc/iceoryx2/iceoryx2.toml");
    assert!(
        !system_config.exists(),
        "{} exists, so iceoryx2's missing-config warning cannot occur and this check cannot \
         run: move the file away (e.g. `sudo mv {0} {0}.off`) while the tests run",
        system_config.display()
    );
    let domain = TestDomain::new().unwrap();
    let empty = domain.settings().root_path().join("empty-cwd");
    std::fs::create_dir_all(&empty).unwrap();
    let output = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "child",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD_ENV, "global-config")
        .env("HOME", &empty)
        .current_dir(&empty)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("No config file was loaded"),
        "expected iceoryx2's warning, got:\n{stderr}"
    );
}
