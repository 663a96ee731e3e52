//! The README's pipeline as shown: `edm-disturbance` and `edm-sim --mode realtime --control
//! wheels --feedforward external`, started with no other options (only the test's isolated
//! domain and topic prefix), agree on the wheel cluster and close the loop: the wheels hold
//! the spacecraft's attitude through the Table 2 maneuver in real time within 1e-3 rad.
//! (Issue 10: before, the simulator's default three_orthogonal cluster could use none of
//! the service's pyramid4 wheel commands and the spacecraft drifted 0.073 rad.)
#![allow(clippy::unwrap_used)]

#[path = "support/sim_pipeline.rs"]
mod sim_pipeline;
use sim_pipeline::*;

use edm_os::{PeriodicTimer, TimerError};

#[test]
fn the_default_service_and_simulator_close_the_loop_in_real_time() {
    let mut p = Pipeline::new("defaults");
    let prefix = p.prefix.clone();
    let node = p.node("commander");
    let io = io(&node, &prefix);
    let bus = Bus::new(&node, &prefix).unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    // Started together, as a user would; the simulator asks the service for its wheels.
    let svc = p.spawn("edm-disturbance", &["--prefix", &prefix]);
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
        ],
    );
    let initial = wait_state(&io.states, 0, 30 * SECOND);
    assert!(
        initial.is_some(),
        "edm-sim never published its initial state; stderr:\n{}",
        p.process(sim).stderr()
    );
    assert_eq!(
        initial.unwrap().wheel_count,
        4,
        "the simulator took the service's pyramid4"
    );
    assert!(wait_until(20 * SECOND, || health
        .take_latest()
        .unwrap()
        .is_some()));
    assert!(wait_until(10 * SECOND, || io.commands.subscriber_count() >= 2));

    // The maneuver at 1 kHz in real time (C¹ stream; the simulator moves each command from
    // its stamp to its present), as a real-time commander sends it: sample k stamped with its
    // place on the time grid (not the jittering wake-up time), and after a late wake-up the
    // samples it missed skipped, never sent late (a gap in the sequence).
    const PERIOD_NS: u64 = 1_000_000;
    let timer = PeriodicTimer::new(PERIOD_NS).unwrap();
    let mut commander = Commander::new(Stream::Consistent);
    let mut states = Vec::new();
    let t0 = edm_os::now_ns();
    let mut k = 1;
    loop {
        let (q, qd, qdd) = commander.command(k - 1);
        let cmd = JointCommand::new(k, t0 + (k - 1) * PERIOD_NS, &q, &qd, &qdd).unwrap();
        io.commands.publish(cmd).unwrap();
        collect(&io.states, &mut states);
        if k == STEPS {
            break;
        }
        let ticks = match timer.wait() {
            Ok(e) => e.count,
            Err(TimerError::Interrupted) => 0,
            Err(e) => panic!("{e}"),
        };
        // The stream is integrated sample by sample: the skipped ones are computed, not sent.
        for _ in 1..ticks.min(STEPS - k) {
            commander.command(k);
            k += 1;
        }
        k = (k + ticks.min(1)).min(STEPS);
    }
    // A loaded machine may leave the simulator behind the wall clock: wait for the state of
    // the last command.
    let caught_up = wait_until(20 * SECOND, || {
        collect(&io.states, &mut states);
        states.last().is_some_and(|s| s.command_sequence == STEPS)
    });
    assert!(
        caught_up,
        "the simulator never stepped the last command; stderr:\n{}",
        p.process(sim).stderr()
    );
    let mut events = Vec::new();
    collect(&io.events, &mut events);
    let h = health.take_latest().unwrap();
    drop((io, health, bus));
    drop(node);
    sigterm_and_expect_zero(&mut p, sim);
    sigterm_and_expect_zero(&mut p, svc);
    assert!(p.all_files().is_empty(), "{:?}", p.all_files());

    let moving: Vec<&SimState> = states.iter().filter(|s| s.commands_accepted > 0).collect();
    assert!(moving.len() > 100, "only {} states", moving.len());
    let last = moving.last().unwrap();
    // The arm really flew the maneuver (it ends at rest at TO) ...
    assert_eq!(last.command_sequence, STEPS);
    for j in 0..3 {
        assert!((last.q()[j] - TO[j]).abs() < 1e-3, "{:?}", last.q());
    }
    // ... the wheels really worked (the free-floating spacecraft turns by about 0.3 rad
    // over this maneuver, see simulator_pipeline.rs) ...
    let peak_h = moving
        .iter()
        .map(|s| {
            s.wheel_momentum_nms[..4]
                .iter()
                .map(|h| h.abs())
                .sum::<f64>()
        })
        .fold(0.0, f64::max);
    assert!(peak_h > 1.0, "peak wheel momentum {peak_h} N·m·s");
    // ... and held the attitude.
    let max_err = moving.iter().map(|s| attitude_error(s)).fold(0.0, f64::max);
    println!(
        "defaults, real time: {} states, max attitude error {max_err:.3e} rad, peak wheel \
         momentum {peak_h:.3} N·m·s, health {h:?}",
        moving.len()
    );
    assert!(
        max_err < 1e-3,
        "the attitude drifted by {max_err:e} rad; events {events:?}"
    );
    assert!(
        !events
            .iter()
            .any(|e| e.code == EventCode::ComputeFailed.code()),
        "{events:?}"
    );
}
