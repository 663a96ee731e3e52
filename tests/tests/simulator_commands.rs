//! The simulator process `edm-sim` over real shared memory: lockstep wheel-command matching,
//! bursts, and real time with and without a commander. Each test runs in its own iceoryx2
//! domain with its own topic prefix.
#![allow(clippy::unwrap_used)]

#[path = "support/sim_pipeline.rs"]
mod sim_pipeline;
use sim_pipeline::*;

#[test]
fn lockstep_applies_the_matching_wheel_command_and_times_out_on_a_missing_one() {
    let mut p = Pipeline::new("simwait");
    let stats = stats_path(&p, "sim");
    let node = p.node("fake-service");
    let io = io(&node, &p.prefix);
    let bus = Bus::new(&node, &p.prefix).unwrap();
    let wheels: StreamPublisher<WheelCommand> = bus.publisher().unwrap();
    let telemetry: StreamSubscriber<WheelTelemetry> = bus.subscriber().unwrap();
    let mut args = vec!["--mode", "lockstep", "--wheel-timeout-ms", "150"];
    args.extend_from_slice(&WHEELS_FROM_SERVICE);
    let sim = start_sim(&mut p, &stats, &args);
    assert!(
        wait_state(&io.states, 0, 20 * SECOND).is_some(),
        "no initial state; stderr:\n{}",
        p.process(sim).stderr()
    );
    assert!(wait_until(30 * SECOND, || io.commands.subscriber_count()
        >= 1
        && wheels.subscriber_count() >= 1));
    // pyramid4: rotor inertia 0.05 kg·m²; 0.5 N·m on wheel 0 for one 1 ms step (the
    // spacecraft's reaction adds a few per cent to the relative speed).
    let spin = 0.5 * DT / 0.05;

    // 1: answered at once; the rotor spins up by u Δt / J.
    io.commands.publish(rest(1, FROM)).unwrap();
    std::thread::sleep(Duration::from_millis(20));
    assert!(wait_state(&io.states, 1, Duration::from_millis(1)).is_none());
    wheels
        .publish(wheel_command(1, &[0.5, 0.0, 0.0, 0.0]))
        .unwrap();
    let s1 = wait_state(&io.states, 1, 30 * SECOND).unwrap();
    let w1 = s1.wheel_speed_rad_s[0];
    assert!((w1 - spin).abs() < 5e-2 * spin, "{w1} vs {spin}");
    let mut t = None;
    assert!(wait_until(SECOND, || {
        t = telemetry.take_latest().unwrap().or(t);
        t.is_some_and(|t| t.speed_rad_s[0] == w1)
    }));
    assert_eq!(t.unwrap().momentum_nms[0], s1.wheel_momentum_nms[0]);

    // 2: no answer: after the timeout it steps with zero torque and says so.
    let c2 = rest(2, FROM);
    io.commands.publish(c2).unwrap();
    let s2 = wait_state(&io.states, 2, 30 * SECOND).unwrap();
    // It waited the whole timeout before stepping: the state's stamp (the simulator's
    // CLOCK_MONOTONIC, as the command's) is at least 150 ms after the command's. A lower
    // bound: a loaded machine only makes it later.
    let waited_ns = s2.stamp_ns - c2.stamp_ns;
    assert!(waited_ns >= 150_000_000, "stepped after {waited_ns} ns");
    assert!((s2.wheel_speed_rad_s[0] - w1).abs() < 1e-3 * spin);
    let mut seen = Vec::new();
    assert!(wait_event(
        &io.events,
        &mut seen,
        EventCode::CommandsStale,
        1,
        Some(2)
    ));

    // 3: an answer for three wheels is unusable: zero torque, reported, no waiting.
    io.commands.publish(rest(3, FROM)).unwrap();
    wheels.publish(wheel_command(3, &[0.5, 0.0, 0.0])).unwrap();
    let s3 = wait_state(&io.states, 3, 30 * SECOND).unwrap();
    assert!((s3.wheel_speed_rad_s[0] - w1).abs() < 1e-3 * spin);
    assert!(wait_event(
        &io.events,
        &mut seen,
        EventCode::ComputeFailed,
        2,
        Some(3)
    ));

    // 4: the service answered a later command only (it skipped 4): that one is used.
    io.commands.publish(rest(4, FROM)).unwrap();
    wheels
        .publish(wheel_command(6, &[-0.5, 0.0, 0.0, 0.0]))
        .unwrap();
    let s4 = wait_state(&io.states, 4, 30 * SECOND).unwrap();
    assert!(s4.wheel_speed_rad_s[0].abs() < 1e-2 * spin);

    drop((io, wheels, telemetry, bus));
    drop(node);
    sigterm_and_expect_zero(&mut p, sim);
    let c = &read_stats(&stats)["counters"];
    println!("counters: {c}");
    assert_eq!(c["steps"], 4);
    assert_eq!(c["wheel_exact"], 1);
    assert_eq!(c["wheel_newer"], 1);
    assert_eq!(c["wheel_missing"], 2);
    assert_eq!(c["wheel_unusable"], 1);
    let all = p.all_files();
    assert!(all.is_empty(), "left: {all:?}");
}

#[test]
fn a_burst_of_commands_steps_each_once_without_waiting_for_skipped_wheel_commands() {
    let mut p = Pipeline::new("simburst");
    let stats = stats_path(&p, "sim");
    let node = p.node("commander");
    let io = io(&node, &p.prefix);
    let bus = Bus::new(&node, &p.prefix).unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    let prefix = p.prefix.clone();
    let svc = p.spawn(
        "edm-disturbance",
        &[
            "--model",
            MODEL,
            "--prefix",
            &prefix,
            "--mode",
            "on-command",
        ],
    );
    let mut args = vec!["--mode", "lockstep", "--wheel-timeout-ms", "2000"];
    args.extend_from_slice(&WHEELS_FROM_SERVICE);
    let sim = start_sim(&mut p, &stats, &args);
    assert!(wait_state(&io.states, 0, 20 * SECOND).is_some());
    assert!(
        wait_until(20 * SECOND, || health.take_latest().unwrap().is_some()),
        "{}",
        p.process(svc).stderr()
    );
    assert!(wait_until(30 * SECOND, || io.commands.subscriber_count() >= 2));
    // 20 commands at once, one step apart, as a streaming commander would send them.
    let mut commander = Commander::new(Stream::Consistent);
    for k in 1..=20 {
        let (q, qd, qdd) = commander.command(k - 1);
        io.commands
            .publish(JointCommand::new(k, edm_os::now_ns(), &q, &qd, &qdd).unwrap())
            .unwrap();
    }
    let s = wait_state(&io.states, 20, 30 * SECOND);
    assert_eq!(s.map(|s| s.step), Some(20), "{}", p.process(sim).stderr());
    drop((io, health, bus));
    drop(node);
    sigterm_and_expect_zero(&mut p, sim);
    sigterm_and_expect_zero(&mut p, svc);
    let c = &read_stats(&stats)["counters"];
    println!("burst of 20: {c}");
    assert_eq!(c["steps"], 20);
    // No step waited for a timeout (2 s): each used a wheel command the service answered.
    assert_eq!(c["wheel_missing"], 0, "{c}");
    assert_eq!(
        c["wheel_exact"].as_u64().unwrap() + c["wheel_newer"].as_u64().unwrap(),
        20
    );
    let all = p.all_files();
    assert!(all.is_empty(), "left: {all:?}");
}

#[test]
fn realtime_without_a_commander_waits_or_runs_free_and_exits_cleanly() {
    let mut p = Pipeline::new("simidle");
    let (waiting_stats, running_stats) = (stats_path(&p, "wait"), stats_path(&p, "run"));
    let node = p.node("monitor");
    let io = io(&node, &p.prefix);
    // Waits for the first command: publishes only its initial state.
    let waiting = start_sim(&mut p, &waiting_stats, &["--mode", "realtime"]);
    assert!(
        wait_state(&io.states, 0, 20 * SECOND).is_some(),
        "{}",
        p.process(waiting).stderr()
    );
    std::thread::sleep(Duration::from_millis(200));
    assert!(wait_state(&io.states, 1, Duration::from_millis(1)).is_none());
    sigterm_and_expect_zero(&mut p, waiting);
    assert_eq!(read_stats(&waiting_stats)["counters"]["steps"], 0);

    // --start now: jets hold a spacecraft that starts tumbling, paced by the wall clock.
    let config = p.settings().root_path().join("tumble.toml");
    std::fs::write(
        &config,
        "[initial]\nangular_velocity_b_rad_s = [0.0, 0.0, 0.05]\n",
    )
    .unwrap();
    let running = start_sim(
        &mut p,
        &running_stats,
        &[
            "--mode",
            "realtime",
            "--start",
            "now",
            "--control",
            "jets",
            "--config",
            config.to_str().unwrap(),
        ],
    );
    let mut states = Vec::new();
    assert!(
        wait_until(30 * SECOND, || {
            collect(&io.states, &mut states);
            states.last().is_some_and(|s| s.step >= 300)
        }),
        "{}",
        p.process(running).stderr()
    );
    let s = *states.last().unwrap();
    assert!(s.fuel_rotational_kg > 0.0, "{s:?}");
    assert_paced(&states);
    drop(io);
    drop(node);
    sigterm_and_expect_zero(&mut p, running);
    let summary = read_stats(&running_stats);
    println!(
        "realtime, jets, no commander: {} steps, real-time factor {}, lag p50 {} ns p99 {} ns, \
         overruns {}",
        summary["counters"]["steps"],
        summary["real_time_factor"],
        summary["lag_ns"]["p50"],
        summary["lag_ns"]["p99"],
        summary["overruns"]
    );
    assert_summary_paced(&summary, s.step);
    let all = p.all_files();
    assert!(all.is_empty(), "left: {all:?}");
}

/// What the real-time loop promises for every state it publishes, however loaded the
/// machine: it is never ahead of the wall clock (a step is taken only once its timer period
/// has expired, so `lag ≥ 0`), its simulated time is its step count times the step, and the
/// steps only increase. (How far behind it falls is a rate: `edm bench` measures it.)
fn assert_paced(states: &[SimState]) {
    assert!(!states.is_empty());
    for s in states {
        assert!(
            s.lag_ns >= 0,
            "state of step {} ahead of its deadline: {s:?}",
            s.step
        );
        assert!((s.sim_time_s - s.step as f64 * DT).abs() < 1e-9, "{s:?}");
    }
    assert!(states.windows(2).all(|w| w[1].step > w[0].step));
}

/// The summary agrees with the states: at least the last step seen, simulated time = steps ×
/// step, and the stepping never ran ahead of the wall clock (simulated ≤ wall-clock time).
fn assert_summary_paced(summary: &Value, last_seen: u64) {
    let steps = summary["counters"]["steps"].as_u64().unwrap();
    assert!(steps >= last_seen, "{summary}");
    let sim_time = summary["sim_time_s"].as_f64().unwrap();
    assert!((sim_time - steps as f64 * DT).abs() < 1e-9, "{summary}");
    let wall = summary["wall_s"].as_f64().unwrap();
    assert!(
        sim_time <= wall + DT,
        "simulated {sim_time} s in {wall} s of wall clock: ahead of real time"
    );
}

#[test]
fn realtime_follows_edm_command_through_the_service_and_holds_the_arm_when_it_stops() {
    let mut p = Pipeline::new("simrt");
    let stats = stats_path(&p, "sim");
    let node = p.node("monitor");
    let io = io(&node, &p.prefix);
    let bus = Bus::new(&node, &p.prefix).unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    let sent: StreamSubscriber<JointCommand> = bus.subscriber().unwrap();
    let prefix = p.prefix.clone();
    let svc = p.spawn("edm-disturbance", &["--model", MODEL, "--prefix", &prefix]);
    let mut args = vec!["--mode", "realtime"];
    args.extend_from_slice(&WHEELS_FROM_SERVICE);
    let sim = start_sim(&mut p, &stats, &args);
    assert!(wait_state(&io.states, 0, 20 * SECOND).is_some());
    assert!(wait_until(20 * SECOND, || health
        .take_latest()
        .unwrap()
        .is_some()));
    let cmd = p.spawn(
        "edm",
        &[
            "command",
            "--model",
            MODEL,
            "--prefix",
            &prefix,
            "--demo",
            "sine",
            "--rate",
            "1000",
            "--duration",
            "1.5",
        ],
    );
    let mut states = Vec::new();
    // The newest command `edm command` was seen to publish (sequence numbers 1, 2, …; read
    // while it runs: a publisher's samples go with it when it exits).
    let mut seen_sent = 0;
    let finished = wait_until(30 * SECOND, || {
        collect(&io.states, &mut states);
        sent.take_all(|c| seen_sent = seen_sent.max(c.sequence))
            .unwrap();
        !p.process(cmd).running()
    });
    assert!(finished && p.process(cmd).wait(SECOND) == Some(0));
    assert!(seen_sent >= 1, "no command of edm command seen");
    // The arm is held once commands stop (100 ms).
    std::thread::sleep(Duration::from_millis(300));
    collect(&io.states, &mut states);
    let mut seen = Vec::new();
    assert!(wait_event(
        &io.events,
        &mut seen,
        EventCode::CommandsStale,
        0,
        None
    ));
    drop((io, health, sent, bus));
    drop(node);
    sigterm_and_expect_zero(&mut p, sim);
    sigterm_and_expect_zero(&mut p, svc);
    let summary = read_stats(&stats);
    let c = &summary["counters"];
    assert_paced(&states);
    assert_summary_paced(&summary, states.last().unwrap().step);
    // While the arm follows the commands. Once they stop the simulator holds the arm at
    // once — an impulsive stop: the spacecraft takes the arm's momentum while the rotors keep
    // theirs and the service, without commands, sends zero torque — so the attitude then
    // drifts, as physics says it must without feedback.
    let moving_states: Vec<&SimState> = states
        .iter()
        .filter(|s| s.qd[..3].iter().any(|v| v.abs() > 1e-9))
        .collect();
    let max_err = moving_states
        .iter()
        .map(|s| attitude_error(s))
        .fold(0.0, f64::max);
    let moving = moving_states.len();
    println!(
        "realtime, edm command --demo sine at 1 kHz through edm-disturbance: {} steps, \
         real-time factor {:.4}, lag p50 {} ns p99 {} ns max {} ns, overruns {}, step p50 {} \
         ns; max attitude error {max_err:.3e} rad; counters {c}",
        c["steps"],
        summary["real_time_factor"].as_f64().unwrap(),
        summary["lag_ns"]["p50"],
        summary["lag_ns"]["p99"],
        summary["lag_ns"]["max"],
        summary["overruns"],
        summary["step_ns"]["p50"],
    );
    // Counts from the sequence numbers: every command `edm command` sends is valid (all
    // received are accepted); sequences start at 1 and only grow, so the simulator cannot
    // have received more commands than the newest sequence it took (a stall longer than its
    // 32-command queue may lose some, never invent one); it took at least as far as this
    // test saw sent; and the states name accepted commands in order.
    let received = c["commands_received"].as_u64().unwrap();
    let accepted = c["commands_accepted"].as_u64().unwrap();
    assert_eq!(accepted, received, "{c}");
    let last = *states.last().unwrap();
    assert!(
        received >= 1 && received <= last.command_sequence,
        "{c}, newest sequence taken {}",
        last.command_sequence
    );
    assert!(
        last.command_sequence >= seen_sent,
        "{last:?}, seen sent {seen_sent}"
    );
    assert_eq!(last.commands_accepted, accepted, "{last:?}");
    for w in states.windows(2) {
        assert!(w[1].commands_accepted >= w[0].commands_accepted);
        assert!(w[1].command_sequence >= w[0].command_sequence);
    }
    assert!(
        states
            .iter()
            .all(|s| s.commands_accepted <= s.command_sequence)
    );
    assert!(c["arm_holds"].as_u64().unwrap() >= 1);
    assert!(
        moving >= 1,
        "no state of the moving arm among {}",
        states.len()
    );
    assert!(max_err < 1e-2, "attitude error {max_err} rad");
    let all = p.all_files();
    assert!(all.is_empty(), "left: {all:?}");
}
