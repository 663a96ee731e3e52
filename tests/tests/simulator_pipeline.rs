//! The simulator process `edm-sim` over real shared memory, alone and in the pipeline
//! commander → `edm-disturbance` → `edm-sim` (issue 4's end-to-end acceptance). Each test
//! runs in its own iceoryx2 domain with its own topic prefix.
//!
//! `cargo test -p edm-integration-tests --test simulator_pipeline -- --nocapture` prints the
//! numbers.
#![allow(clippy::unwrap_used)]

#[path = "support/sim_pipeline.rs"]
mod sim_pipeline;
use sim_pipeline::*;

#[test]
fn the_pipeline_holds_the_attitude_with_the_service_feedforward_where_free_floating_drifts() {
    let held = lockstep_run("simwheels", Stream::Consistent, true, &WHEELS_FROM_SERVICE);
    let free = lockstep_run("simfree", Stream::Consistent, true, &["--control", "free"]);
    // The same with the maneuver sampled at each step (what `edm command` sends).
    let sampled = lockstep_run("simsampled", Stream::Sampled, true, &WHEELS_FROM_SERVICE);
    print_run("wheels (service feedforward)", &held);
    print_run("free floating", &free);
    print_run("wheels, sampled commands", &sampled);
    for r in [&held, &sampled] {
        let c = &r.stats["counters"];
        println!("wheels run counters: {c}");
        // Every step used the service's wheel command for its own joint command.
        assert_eq!(c["steps"], STEPS);
        assert_eq!(c["commands_accepted"], STEPS);
        assert_eq!(c["wheel_exact"], STEPS, "{c}");
        assert_eq!(c["wheel_missing"], 0, "{c}");
        assert_eq!(c["clip_episodes"], 0, "{c}");
        // The rotors took the arm's momentum and gave it back (to the O(Δt) impulse error of
        // a torque computed at the step's start and held over it).
        assert!(r.peak_wheel_momentum > 0.1 * r.angular_scale);
        assert!(r.final_wheel_momentum < 5e-3 * r.peak_wheel_momentum);
    }
    // The contrast: free floating drifts by tens of degrees, the wheels hold the attitude.
    assert!(
        free.max_attitude_error_rad > 10f64.to_radians(),
        "free floating drifted only {:e} rad",
        free.max_attitude_error_rad
    );
    assert!(
        held.max_attitude_error_rad < 1e-4,
        "the wheels let the attitude drift by {:e} rad",
        held.max_attitude_error_rad
    );
    assert!(held.max_attitude_error_rad * 1e3 < free.max_attitude_error_rad);
    // Sampled commands are not C¹ along the arm's actual motion: each new command changes
    // q̇ by O(Δt²·q⃛) at once, an impulsive internal motion that the spacecraft and the rotors
    // answer (momentum-conserving) and that no finite wheel torque can cancel. Summed over the
    // maneuver that is O(Δt) — about 1e-3 rad here; still far below free floating.
    assert!(
        sampled.max_attitude_error_rad < 1e-2,
        "sampled commands: {:e} rad",
        sampled.max_attitude_error_rad
    );
    assert!(sampled.max_attitude_error_rad * 100.0 < free.max_attitude_error_rad);
    // The rate jumps conserve momentum; what remains is the sub-tolerance position snaps.
    assert!(
        sampled.angular_drift <= 1e-5 * sampled.angular_scale,
        "sampled: angular drift {:e}",
        sampled.angular_drift
    );
    // Internal torques only: total momentum, recomputed from each published state, is
    // conserved to the simulator's level (≤ 1e-9 of the arm's momentum) when the prescribed
    // arm does not snap.
    for (what, r) in [("wheels", &held), ("free", &free)] {
        assert!(
            r.angular_drift <= 1e-9 * r.angular_scale,
            "{what}: angular momentum drift {:e} of {:e}",
            r.angular_drift,
            r.angular_scale
        );
        assert!(
            r.linear_drift <= 1e-9 * r.linear_scale,
            "{what}: linear momentum drift {:e} of {:e}",
            r.linear_drift,
            r.linear_scale
        );
    }
    // The momenta the simulator publishes are the ones its published state implies (the
    // naive reference recomputes them; 1e-9 of the arm's momentum is far above the round-off
    // of either sum and far below any wrong term).
    for (what, r) in [("wheels", &held), ("free", &free), ("sampled", &sampled)] {
        assert!(
            r.published_momentum_error <= 1e-9 * (r.angular_scale + r.linear_scale),
            "{what}: published momentum off the recomputed one by {:e}",
            r.published_momentum_error
        );
    }
    // Sampled commands: each snap of the joint rates is an unbalanced impulse (see
    // `Stream::Consistent`); bounded, first order in the step.
    assert!(sampled.angular_drift < 1e-2 * sampled.angular_scale);
    for r in [&held, &free, &sampled] {
        assert!(
            !r.events
                .iter()
                .any(|e| e.code == EventCode::CommandRejected.code()),
            "{:?}",
            r.events
        );
    }
}

#[test]
fn bad_joint_commands_are_rejected_counted_and_reported_without_a_step() {
    let mut p = Pipeline::new("simbad");
    let stats = stats_path(&p, "sim");
    let sim = start_sim(&mut p, &stats, &["--mode", "lockstep", "--control", "free"]);
    let node = p.node("test");
    let io = io(&node, &p.prefix);
    assert!(
        wait_state(&io.states, 0, 20 * SECOND).is_some(),
        "no initial state; stderr:\n{}",
        p.process(sim).stderr()
    );
    assert!(wait_until(30 * SECOND, || io.commands.subscriber_count() >= 1));
    io.commands.publish(rest(1, FROM)).unwrap();
    assert_eq!(wait_state(&io.states, 1, 30 * SECOND).unwrap().step, 1);

    let mut nan = rest(2, FROM);
    nan.qd[1] = f64::NAN;
    let wrong_dof = JointCommand::new(3, 0, &[0.1, 0.2], &[0.0; 2], &[0.0; 2]).unwrap();
    let mut jump = FROM;
    jump[2] += 0.1;
    let bad = [
        (nan, CommandRejection::NonFinite.code()),
        (wrong_dof, CommandRejection::WrongDof.code()),
        (rest(1, FROM), CommandRejection::DuplicateSequence.code()),
        (rest(0, FROM), CommandRejection::OutOfOrderSequence.code()),
        (rest(4, jump), 7), // a prescribed arm cannot jump by 0.1 rad
    ];
    let mut seen = Vec::new();
    for (cmd, detail) in bad {
        io.commands.publish(cmd).unwrap();
        assert!(
            wait_event(
                &io.events,
                &mut seen,
                EventCode::CommandRejected,
                detail,
                Some(cmd.sequence)
            ),
            "no rejection {detail} for {cmd:?}: {seen:?}"
        );
    }
    assert!(p.process(sim).running());
    // None of them stepped; the next good command does.
    assert!(wait_state(&io.states, 2, Duration::from_millis(100)).is_none());
    io.commands.publish(rest(5, FROM)).unwrap();
    let s = wait_state(&io.states, 2, 30 * SECOND).unwrap();
    assert_eq!((s.step, s.q()), (2, &FROM[..]));

    drop(io);
    drop(node);
    sigterm_and_expect_zero(&mut p, sim);
    let c = &read_stats(&stats)["counters"];
    assert_eq!(c["steps"], 2);
    assert_eq!(c["commands_received"], 7);
    assert_eq!(
        c["rejected_by_reason"],
        serde_json::json!([1, 1, 0, 0, 0, 1, 1, 1])
    );
    let all = p.all_files();
    assert!(all.is_empty(), "left: {all:?}");
}
