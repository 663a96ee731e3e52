//! The loop's own code performs no allocation per cycle: offer commands and telemetry, step,
//! rehearse (busy-poll's keep-warm), read every output — counted by a global allocator. (What the iceoryx2 calls around it
//! allocate is measured separately: BENCHMARKS.md.)
#![allow(clippy::unwrap_used)]

use edm_disturbance::{DisturbanceCycle, ServiceConfig};
use edm_msgs::{JointCommand, WheelTelemetry};

use edm_testkit::alloc::{CountingAllocator, allocations_in};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn a_cycle_allocates_nothing_whatever_it_is_fed() {
    assert_eq!(
        allocations_in(|| drop(std::hint::black_box(vec![1u8; 8]))),
        1,
        "the counter works"
    );
    for model_name in ["table2_three_link", "arm7_large_spacecraft", "dual_arm"] {
        let model = edm_model::builtin::resolve(model_name).unwrap().model;
        let n = model.dof();
        let config = ServiceConfig::builtin().unwrap();
        let mut cycle = DisturbanceCycle::new(model, &config, 0).unwrap();
        // Good, bad and stale inputs, prepared outside the counted region.
        let good: Vec<JointCommand> = (1..200)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let q: Vec<f64> = (0..n).map(|j| 0.3 * (t + j as f64).sin()).collect();
                let qd: Vec<f64> = (0..n).map(|j| 0.1 * (t + j as f64).cos()).collect();
                JointCommand::new(k, k * 1_000_000, &q, &qd, &vec![0.1; n]).unwrap()
            })
            .collect();
        let mut nan = good[5];
        nan.q[0] = f64::NAN;
        let wrong_dof = JointCommand::new(999, 0, &[0.0; 2], &[0.0; 2], &[0.0; 2]).unwrap();
        let mut telemetry = WheelTelemetry::ZERO;
        telemetry.wheel_count = config.wheels.len() as u32;
        telemetry.momentum_nms[0] = 0.5;
        let count = allocations_in(|| {
            for (k, cmd) in good.iter().enumerate() {
                let now = (k as u64 + 1) * 1_000_000;
                cycle.offer_command(cmd, now);
                cycle.offer_command(&nan, now);
                cycle.offer_command(&wrong_dof, now);
                cycle.offer_command(cmd, now); // duplicate
                cycle.rehearse(); // busy-poll's keep-warm, between cycles
                cycle.keep_warm(now + 30_000); // its idle-time check, rehearsing
                if k % 10 == 0 {
                    cycle.offer_telemetry(&telemetry);
                }
                std::hint::black_box(cycle.step(now));
                std::hint::black_box((
                    cycle.report(),
                    cycle.wheel_command(),
                    cycle.warnings(),
                    cycle.events(),
                ));
                std::hint::black_box(cycle.health(now));
                cycle.clear_events();
            }
            // Commands stop: stale cycles with the safe output.
            for k in 0..200u64 {
                std::hint::black_box(cycle.step(300_000_000 + k * 1_000_000));
                cycle.rehearse();
                cycle.clear_events();
            }
        });
        assert_eq!(count, 0, "{model_name}: the cycle allocated {count} times");
        let h = *cycle.health(0);
        assert_eq!(h.commands_accepted, 199, "{model_name}: {h:?}");
        assert_eq!(h.rejected(), 3 * 199);
    }
}
