//! The pipeline's boundary with other processes (issue 10, item 4), with the real binaries
//! over real shared memory, each test in its own iceoryx2 domain: a client that creates a
//! topic first, `edm command` and the service's model, a simulator with another wheel
//! cluster, a command whose computation overflows.
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::StreamSubscriber;
use edm_ipc::iceoryx2::prelude::{EventId, PortFactory, ServiceName};
use edm_msgs::{CommandRejection, DisturbanceReport, Health, JointCommand};

const SECOND: Duration = Duration::from_secs(1);

fn latest_health(health: &StreamSubscriber<Health>, until: impl Fn(&Health) -> bool) -> Health {
    let mut last = None;
    assert!(
        wait_until(10 * SECOND, || {
            last = health.take_latest().unwrap().or(last);
            last.as_ref().is_some_and(&until)
        }),
        "health never met the condition; last {last:?}"
    );
    last.unwrap()
}

/// `joint_command` created by a "foreign" client first, with iceoryx2's own defaults
/// (buffer 2, history 0, 2 publishers, 8 subscribers, no lifecycle events) or with safe
/// overflow off; returns the client's publisher and notifier factories.
fn create_joint_command_first(
    node: &edm_ipc::IpcNode,
    prefix: &str,
    safe_overflow: bool,
) -> (
    edm_ipc::iceoryx2::service::port_factory::publish_subscribe::PortFactory<
        edm_ipc::Ipc,
        JointCommand,
        (),
    >,
    edm_ipc::iceoryx2::service::port_factory::event::PortFactory<edm_ipc::Ipc>,
) {
    let name = ServiceName::new(&format!("edm/{prefix}/joint_command")).unwrap();
    let pubsub = node
        .node()
        .service_builder(&name)
        .publish_subscribe::<JointCommand>()
        .subscriber_max_buffer_size(2)
        .history_size(0)
        .max_publishers(2)
        .max_subscribers(8)
        .max_nodes(20)
        .enable_safe_overflow(safe_overflow)
        .create()
        .unwrap();
    let event = node
        .node()
        .service_builder(&name)
        .event()
        .max_notifiers(2)
        .max_listeners(2)
        .disable_notifier_created_event()
        .disable_notifier_dropped_event()
        .disable_notifier_dead_event()
        .create()
        .unwrap();
    (pubsub, event)
}

#[test]
fn a_client_that_creates_joint_command_first_does_not_stop_the_service() {
    let mut p = Pipeline::new("first");
    let prefix = p.prefix.clone();
    let client = p.node("foreign-client");
    let (pubsub, event) = create_joint_command_first(&client, &prefix, true);
    let publisher = pubsub.publisher_builder().create().unwrap();
    let notifier = event
        .notifier_builder()
        .default_event_id(EventId::new(0))
        .create()
        .unwrap();
    let bus = Bus::new(&client, &prefix).unwrap();
    let reports: StreamSubscriber<DisturbanceReport> = bus.subscriber().unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();

    let svc = p.spawn("edm-disturbance", &["--prefix", &prefix]);
    latest_health(&health, |_| true);
    assert!(p.process(svc).running(), "{}", p.process(svc).stderr());
    assert!(
        wait_until(10 * SECOND, || pubsub
            .dynamic_config()
            .number_of_subscribers()
            >= 1),
        "the service never subscribed to the client's joint_command"
    );
    // The client's commands reach the service through the client's own services.
    let mut got = None;
    assert!(wait_until(10 * SECOND, || {
        let cmd = JointCommand::new(7, edm_os::now_ns(), &[0.3, 0.8, -0.6], &[0.1; 3], &[0.0; 3])
            .unwrap();
        publisher.send_copy(cmd).unwrap();
        notifier.notify().unwrap();
        std::thread::sleep(Duration::from_millis(5));
        got = reports.take_latest().unwrap().or(got);
        got.is_some_and(|r| r.command_sequence == 7)
    }));
    let h = latest_health(&health, |h| h.commands_accepted >= 1);
    assert_eq!(h.rejected(), 0, "{h:?}");
    let log = p.process(svc).stderr();
    drop((publisher, notifier, reports, health, bus, pubsub, event));
    drop(client);
    p.process(svc).signal(libc::SIGTERM);
    assert_eq!(p.process(svc).wait(10 * SECOND), Some(0), "{log}");
    assert!(p.leftovers().is_empty(), "{:?}", p.leftovers());
}

#[test]
fn a_topic_the_service_cannot_use_is_refused_naming_the_setting() {
    let mut p = Pipeline::new("firstbad");
    let prefix = p.prefix.clone();
    let client = p.node("foreign-client");
    let services = create_joint_command_first(&client, &prefix, false);
    let svc = p.spawn("edm-disturbance", &["--prefix", &prefix]);
    let code = p.process(svc).wait(20 * SECOND);
    let stderr = p.process(svc).stderr();
    assert!(matches!(code, Some(c) if c != 0), "{code:?}\n{stderr}");
    assert!(
        stderr.contains(&format!("edm/{prefix}/joint_command"))
            && stderr.contains("enable_safe_overflow = false")
            && stderr.contains("this end needs true"),
        "{stderr}"
    );
    drop(services);
    drop(client);
    assert!(p.leftovers().is_empty(), "{:?}", p.leftovers());
}

#[test]
fn edm_command_streams_the_services_model_and_refuses_another() {
    let mut p = Pipeline::new("cmdmodel");
    let prefix = p.prefix.clone();
    let node = p.node("monitor");
    let bus = Bus::new(&node, &prefix).unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    // Without a service, edm command has no model to stream: it says so.
    let alone = p.spawn("edm", &["command", "--prefix", &prefix, "--demo", "sine"]);
    assert!(matches!(p.process(alone).wait(20 * SECOND), Some(c) if c != 0));
    let stderr = p.process(alone).stderr();
    assert!(
        stderr.contains(&format!(
            "no disturbance service answers edm/{prefix}/model_info"
        )),
        "{stderr}"
    );

    let svc = p.spawn(
        "edm-disturbance",
        &["--prefix", &prefix, "--model", "arm7_large_spacecraft"],
    );
    latest_health(&health, |_| true);
    // No --model: the service's 7-joint model; every command accepted.
    let args = [
        "command",
        "--prefix",
        &prefix,
        "--demo",
        "sine",
        "--rate",
        "200",
        "--duration",
        "0.5",
    ];
    let ok = p.spawn("edm", &args);
    assert_eq!(
        p.process(ok).wait(30 * SECOND),
        Some(0),
        "{}",
        p.process(ok).stderr()
    );
    latest_health(&health, |h| h.commands_accepted >= 50);
    // The final count once the last commands were taken (health every 100 ms).
    std::thread::sleep(Duration::from_millis(300));
    let h = latest_health(&health, |_| true);
    assert_eq!(
        h.rejected_by_reason[CommandRejection::WrongDof.code() as usize],
        0
    );
    assert_eq!(h.rejected(), 0, "{h:?}");
    // Another model: refused before anything is sent, naming both.
    let mut wrong = args.to_vec();
    wrong.extend(["--model", "table2_three_link"]);
    let refused = p.spawn("edm", &wrong);
    assert!(matches!(p.process(refused).wait(30 * SECOND), Some(c) if c != 0));
    let stderr = p.process(refused).stderr();
    assert!(
        stderr.contains("--model table2_three_link is model 'table2_three_link' (3 joints")
            && stderr.contains("computes with 'arm7_large_spacecraft' (7 joints"),
        "{stderr}"
    );
    std::thread::sleep(Duration::from_millis(300));
    let after = latest_health(&health, |_| true);
    assert_eq!(after.rejected(), 0);
    assert_eq!(after.commands_accepted, h.commands_accepted);
    drop((health, bus));
    drop(node);
    p.process(svc).signal(libc::SIGTERM);
    assert_eq!(p.process(svc).wait(10 * SECOND), Some(0));
    assert!(p.all_files().is_empty(), "{:?}", p.all_files());
}

#[test]
fn a_simulator_with_another_wheel_cluster_is_refused_naming_both() {
    let mut p = Pipeline::new("cluster");
    let prefix = p.prefix.clone();
    let node = p.node("monitor");
    let bus = Bus::new(&node, &prefix).unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    let svc = p.spawn("edm-disturbance", &["--prefix", &prefix]);
    latest_health(&health, |_| true);
    let sim = p.spawn(
        "edm-sim",
        &[
            "--prefix",
            &prefix,
            "--mode",
            "realtime",
            "--control",
            "wheels",
            "--feedforward",
            "external",
            "--wheels",
            "three_orthogonal",
        ],
    );
    let code = p.process(sim).wait(30 * SECOND);
    let stderr = p.process(sim).stderr();
    assert!(matches!(code, Some(c) if c != 0), "{code:?}\n{stderr}");
    assert!(
        stderr.contains(
            "edm-sim's wheel cluster 'three_orthogonal' (3 wheels) is not the disturbance \
             service's 'pyramid4' (4 wheels)"
        ),
        "{stderr}"
    );
    drop((health, bus));
    drop(node);
    p.process(svc).signal(libc::SIGTERM);
    assert_eq!(p.process(svc).wait(10 * SECOND), Some(0));
    assert!(p.all_files().is_empty(), "{:?}", p.all_files());
}

#[test]
fn a_command_whose_rates_overflow_the_computation_is_counted_in_health() {
    let mut p = Pipeline::new("overflow");
    let prefix = p.prefix.clone();
    let config = p.settings().root_path().join("unlimited.toml");
    let wheels = edm_integration_tests::workspace_root().join("configs/wheels/pyramid4.toml");
    std::fs::write(
        &config,
        format!(
            "[limits]\ncheck_velocity = false\ndefault_acceleration_max = 50.0\n\
             [wheels]\nfile = {:?}\n",
            wheels.display().to_string()
        ),
    )
    .unwrap();
    let node = p.node("commander");
    let bus = Bus::new(&node, &prefix).unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    let commands = bus.publisher::<JointCommand>().unwrap();
    let svc = p.spawn(
        "edm-disturbance",
        &["--prefix", &prefix, "--config", config.to_str().unwrap()],
    );
    latest_health(&health, |_| true);
    assert!(wait_until(10 * SECOND, || commands.subscriber_count() >= 1));
    // Finite and within every checked limit; q̇² overflows in the kernel.
    for seq in 1..=20 {
        let cmd = JointCommand::new(
            seq,
            edm_os::now_ns(),
            &[0.3, 0.8, -0.6],
            &[1e308, 0.0, 0.0],
            &[0.0; 3],
        )
        .unwrap();
        commands.publish(cmd).unwrap();
        std::thread::sleep(Duration::from_millis(3));
    }
    let h = latest_health(&health, |h| h.commands_accepted + h.rejected() >= 20);
    assert_eq!(h.rejected(), 0, "{h:?}");
    // Several commands may be computed in one cycle (only the newest): every computed one
    // that failed is counted, and none computed succeeded.
    assert!(h.commands_failed >= 1, "{h:?}");
    assert!(h.commands_failed <= h.commands_accepted, "{h:?}");
    assert_eq!(h.output_mode, edm_msgs::OutputMode::SafeZero.code());
    drop((commands, health, bus));
    drop(node);
    p.process(svc).signal(libc::SIGTERM);
    assert_eq!(p.process(svc).wait(10 * SECOND), Some(0));
}
