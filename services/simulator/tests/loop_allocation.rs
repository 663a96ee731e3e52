//! The whole lockstep loop (`edm_simulator::run`, in-process, over a real iceoryx2 test
//! domain) allocates per step only inside iceoryx2 0.10's publish (one 48 B loan per
//! message, notes/ipc.md): counted by a global allocator over every thread of the process.
//! Its own binary: it ends with `request_shutdown`, which is process-wide.
#![allow(clippy::unwrap_used)]

use std::time::{Duration, Instant};

use edm_bus::Bus;
use edm_ipc::testing::TestDomain;
use edm_ipc::{IpcNode, StreamPublisher, StreamSubscriber};
use edm_msgs::{JointCommand, OutputMode, SimState, WheelCommand};
use edm_simulation::{ControlMode, Feedforward, SimConfig};
use edm_simulator::{Mode, RunOptions, run};
use edm_testkit::shipped_model;

use edm_testkit::alloc::{CountingAllocator, ProcessCount};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn wait_step(states: &StreamSubscriber<SimState>, step: u64) {
    let start = Instant::now();
    loop {
        let mut seen = 0;
        states.poll_all(|s| seen = seen.max(s.step)).unwrap();
        if seen >= step {
            return;
        }
        // A hang guard only (the loop answers within microseconds).
        assert!(start.elapsed() < Duration::from_secs(60), "no state {step}");
        std::thread::sleep(Duration::from_micros(20));
    }
}

#[test]
fn the_lockstep_loop_allocates_only_in_iceoryx2s_publish() {
    let domain = TestDomain::new().unwrap();
    let settings = domain.settings().clone();
    let mut config = SimConfig::default();
    config.control.mode = ControlMode::Wheels;
    config.wheels.cluster = Some("pyramid4".into());
    config.wheels.feedforward = Feedforward::External;
    config.wheels.attitude_feedback = false;
    let options = RunOptions {
        prefix: "alloc".into(),
        mode: Mode::Lockstep,
        // No dead-node scan (it lists nodes, and allocates) during the counted window.
        dead_node_cleanup_interval_ns: 3_600_000_000_000,
        ..RunOptions::default()
    };
    let sim = {
        let settings = settings.clone();
        std::thread::spawn(move || {
            run(
                shipped_model("arm7_large_spacecraft"),
                &config,
                &settings,
                &options,
            )
        })
    };
    let node = IpcNode::create("test", &settings).unwrap();
    let bus = Bus::new(&node, "alloc").unwrap();
    let commands: StreamPublisher<JointCommand> = bus.publisher().unwrap();
    let wheels: StreamPublisher<WheelCommand> = bus.publisher().unwrap();
    let states: StreamSubscriber<SimState> = bus.subscriber().unwrap();
    wait_step(&states, 0);
    let start = Instant::now();
    while commands.subscriber_count() < 1 || wheels.subscriber_count() < 1 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no subscribers (hang guard)"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    let q = [0.1; 7];
    let zeros = [0.0; 7];
    let mut wc = WheelCommand::ZERO;
    wc.wheel_count = 4;
    wc.output_mode = OutputMode::Feedforward.code();
    wc.applied_nm[..4].copy_from_slice(&[0.01, -0.01, 0.02, 0.0]);
    let mut step = |k: u64| {
        commands
            .publish(JointCommand::new(k, edm_os::now_ns(), &q, &zeros, &zeros).unwrap())
            .unwrap();
        wc.command_sequence = k;
        wheels.publish(wc).unwrap();
        wait_step(&states, k);
    };
    // Warm up: connections, the first command's placement, histograms touched.
    for k in 1..=100 {
        step(k);
    }
    const N: u64 = 1000;
    let counting = ProcessCount::start();
    for k in 101..=100 + N {
        step(k);
    }
    let total = counting.stop() as u64;
    // Per step: this test publishes 2 messages, the simulator 2 (telemetry, state).
    let per_step = total as f64 / N as f64;
    println!("{total} allocations over {N} lockstep steps: {per_step:.3} per step (4 publishes)");
    edm_ipc::request_shutdown();
    let summary = sim.join().unwrap().unwrap();
    assert_eq!(summary.counters.steps, 100 + N);
    assert_eq!(summary.counters.wheel_exact, 100 + N);
    assert!(
        total <= 4 * N + 10,
        "{total} allocations over {N} steps: more than iceoryx2's publishes"
    );
}
