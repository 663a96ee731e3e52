//! The real-time loop (`edm_simulator::run`, in-process, over a real iceoryx2 test domain)
//! allocates per tick only inside iceoryx2 0.10's publish (one 48 B loan per message,
//! notes/ipc.md): counted by a global allocator over every thread of the process. Its own
//! binary: it ends with `request_shutdown`, which is process-wide.
#![allow(clippy::unwrap_used)]

use std::time::Duration;

use edm_ipc::testing::TestDomain;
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
    std::thread::sleep(Duration::from_millis(300)); // start-up and warm-up
    let counting = ProcessCount::start();
    std::thread::sleep(Duration::from_millis(1000));
    let total = counting.stop() as u64;
    edm_ipc::request_shutdown();
    let summary = sim.join().unwrap().unwrap();
    let ticks = summary.tick_ns.count;
    println!(
        "{total} allocations in 1 s of real time ({} steps, {ticks} publishing ticks overall, \
         lag p50 {} ns p99 {} ns, overruns {})",
        summary.counters.steps, summary.lag_ns.p50, summary.lag_ns.p99, summary.overruns
    );
    assert!(summary.counters.steps > 900, "{summary:?}");
    // Two publishes (telemetry, state) per publishing tick, ≤ 1000 ticks in the window; the
    // housekeeping publishes nothing while no event occurs.
    assert!(total <= 2 * 1000 + 10, "{total} allocations in 1 s");
}
