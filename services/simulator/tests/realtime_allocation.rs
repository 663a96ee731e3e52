//! The real-time loop (`edm_simulator::run`, in-process, over a real iceoryx2 test domain)
//! allocates per tick only inside iceoryx2 0.10's publish (one 48 B loan per message,
//! notes/ipc.md): counted by a global allocator over every thread of the process, and
//! bounded by the publishing ticks in the counted window (from the published step numbers,
//! not from the window's length). Its own
//! binary: it ends with `request_shutdown`, which is process-wide.
#![allow(clippy::unwrap_used)]

use std::time::{Duration, Instant};

use edm_bus::Bus;
use edm_ipc::testing::TestDomain;
use edm_ipc::{IpcNode, StreamSubscriber};
use edm_msgs::SimState;
use edm_simulation::{ControlMode, Feedforward, SimConfig};
use edm_simulator::{Mode, RunOptions, StartPolicy, run};
use edm_testkit::shipped_model;

use edm_testkit::alloc::{CountingAllocator, ProcessCount};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn the_realtime_loop_allocates_only_in_iceoryx2s_publish() {
    let domain = TestDomain::new().unwrap();
    let settings = domain.settings().clone();
    let mut config = SimConfig::default();
    // Wheels with their own (kernel) feedforward and attitude feedback, and jets: the
    // controllers all run; no commander, so the arm holds and every tick publishes telemetry
    // and state.
    config.control.mode = ControlMode::WheelsJets;
    config.wheels.feedforward = Feedforward::Kernel;
    config.initial.angular_velocity_b_rad_s = [0.0, 0.01, 0.02];
    let options = RunOptions {
        prefix: "alloc".into(),
        mode: Mode::Realtime,
        start: StartPolicy::Now,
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
    // Warm-up by progress, not by time: wait for step 200 (connections made, histograms
    // touched). The test's subscriber is read only outside the counted window.
    let node = IpcNode::create("test", &settings).unwrap();
    let bus = Bus::new(&node, "alloc").unwrap();
    let states: StreamSubscriber<SimState> = bus.subscriber().unwrap();
    let latest_step = |at_least: u64| -> u64 {
        let mut seen = 0;
        let start = Instant::now();
        loop {
            states.poll_all(|s| seen = seen.max(s.step)).unwrap();
            if seen >= at_least {
                return seen;
            }
            // A hang guard only: the loop steps at 1 kHz.
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "no state {at_least}"
            );
            std::thread::sleep(Duration::from_micros(200));
        }
    };
    let before = latest_step(200);
    let counting = ProcessCount::start();
    std::thread::sleep(Duration::from_millis(500));
    let total = counting.stop() as u64;
    // The newest published step after the window (at least one more than before it: the
    // loop runs on). Every publishing tick publishes one state of a larger step, so the
    // ticks that published inside the window are at most `after − before`, however long
    // the window really was on a loaded machine.
    let after = latest_step(before + 1);
    drop((states, bus));
    drop(node);
    edm_ipc::request_shutdown();
    let summary = sim.join().unwrap().unwrap();
    let ticks = after - before;
    println!(
        "{total} allocations while steps {before}..{after} were published ({} steps overall, \
         {} publishing ticks, lag p50 {} ns p99 {} ns, overruns {})",
        summary.counters.steps,
        summary.tick_ns.count,
        summary.lag_ns.p50,
        summary.lag_ns.p99,
        summary.overruns
    );
    assert!(summary.counters.steps >= after, "{summary:?}");
    // Two publishes (telemetry, state) per publishing tick, one 48 B loan each; the
    // housekeeping publishes nothing while no event occurs; 10 for one event's publish.
    assert!(
        total <= 2 * ticks + 10,
        "{total} allocations for at most {ticks} publishing ticks"
    );
}
