//! The pipeline across two iceoryx2 domains joined by two `edm-link` over Zenoh on
//! 127.0.0.1 (explicit endpoints, no scouting), on this one machine standing in for two
//! hosts: different ipc prefixes and root paths, so nothing is shared through `/dev/shm`.
//!
//! Domain A (the "flight computer"): `edm-disturbance`. Domain B (the "rig"): `edm-sim` in
//! lockstep on the service's wheel commands, `edm monitor`, and this test as the commander.
//! The demo maneuver flies closed-loop across the link; one link is SIGKILLed mid-run (the
//! service goes stale and zeroes its feedforward, the simulator reports the lost wheel
//! commands); the link is started again and the loop resumes, nothing else restarted.
//!
//! No wall-clock thresholds: every timeout below is a hang guard.

#![allow(clippy::unwrap_used)]

use std::net::TcpListener;
use std::path::Path;
use std::time::{Duration, Instant};

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, wait_until};
use edm_msgs::{
    DisturbanceReport, Event, EventCode, Health, JointCommand, OutputMode, SimState, Source,
    WheelCommand,
};
use edm_numeric::{Profile, ProfiledPath};
use edm_os::now_ns;
use edm_simulation::trajectory::{PiecewiseAccelerationStream, Trajectory};

const MODEL: &str = "table2_three_link";
const STEP_S: f64 = 0.001;
const FROM: [f64; 3] = [0.3, 0.8, -0.6];
const TO: [f64; 3] = [1.6, -0.6, 1.2];
/// The simulator's event detail for missing wheel commands (edm-sim's events.rs).
const STALE_WHEEL_COMMANDS: u8 = 1;
/// A hang guard, never a performance bound.
const GUARD: Duration = Duration::from_secs(30);

fn link_exe() -> &'static Path {
    Path::new(env!("CARGO_BIN_EXE_edm-link"))
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn rotation_angle(wxyz: &[f64; 4]) -> f64 {
    let v = (wxyz[1] * wxyz[1] + wxyz[2] * wxyz[2] + wxyz[3] * wxyz[3]).sqrt();
    2.0 * v.atan2(wxyz[0].abs())
}

fn tail(text: &str) -> &str {
    let start = text.len().saturating_sub(4000);
    let mut start = start;
    while !text.is_char_boundary(start) {
        start += 1;
    }
    &text[start..]
}

fn logs(p: &mut Pipeline, indices: &[(usize, &str)]) -> String {
    let mut out = String::new();
    for (i, what) in indices {
        let proc = p.process(*i);
        out.push_str(&format!("--- {what} stderr:\n{}\n", tail(&proc.stderr())));
    }
    out
}

/// Everything the commander in domain B sees, and what it has seen so far.
struct Rig<'b> {
    states: edm_ipc::StreamSubscriber<SimState>,
    publisher: edm_ipc::StreamPublisher<JointCommand>,
    wheels: edm_ipc::StreamSubscriber<WheelCommand>,
    events: edm_ipc::StreamSubscriber<Event>,
    health: edm_ipc::StreamSubscriber<Health>,
    reports: edm_ipc::StreamSubscriber<DisturbanceReport>,
    _bus: Bus<'b>,
    sequence: u64,
    latest: Option<SimState>,
    max_attitude: f64,
    lost_wheel_events: u64,
    last_feedforward_sequence: u64,
    reports_seen: u64,
    slow_steps: u64,
}

impl<'b> Rig<'b> {
    fn new(bus: Bus<'b>) -> Rig<'b> {
        Rig {
            states: bus.subscriber().unwrap(),
            publisher: bus.publisher().unwrap(),
            wheels: bus.subscriber().unwrap(),
            events: bus.subscriber().unwrap(),
            health: bus.subscriber().unwrap(),
            reports: bus.subscriber().unwrap(),
            _bus: bus,
            sequence: 0,
            latest: None,
            max_attitude: 0.0,
            lost_wheel_events: 0,
            last_feedforward_sequence: 0,
            reports_seen: 0,
            slow_steps: 0,
        }
    }

    /// Reads what came in: the simulator's state and events, the service's wheel commands
    /// and reports (across the link).
    fn poll(&mut self) {
        let mut latest = self.latest;
        self.states.poll_all(|s| latest = Some(*s)).unwrap();
        self.latest = latest;
        let mut lost = 0;
        self.events
            .poll_all(|e| {
                if e.source == Source::Simulator.code()
                    && e.code == EventCode::CommandsStale.code()
                    && e.detail == STALE_WHEEL_COMMANDS
                {
                    lost += 1;
                }
            })
            .unwrap();
        self.lost_wheel_events += lost;
        let mut last_ff = self.last_feedforward_sequence;
        self.wheels
            .poll_all(|w| {
                if w.output_mode == OutputMode::Feedforward.code() {
                    last_ff = last_ff.max(w.command_sequence);
                }
            })
            .unwrap();
        self.last_feedforward_sequence = last_ff;
        let mut reports = 0;
        self.reports.poll_all(|_| reports += 1).unwrap();
        self.reports_seen += reports;
    }

    /// Sends one command and waits (hang guard) until the lockstep simulator stepped for
    /// it, which it does when the service's wheel command for it came back across the link
    /// or when its wheel timeout ran out.
    fn step(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) {
        self.sequence += 1;
        let k = self.sequence;
        let cmd = JointCommand::new(k, now_ns(), q, qd, qdd).unwrap();
        self.publisher.publish(cmd).unwrap();
        let start = Instant::now();
        loop {
            self.poll();
            if self
                .latest
                .is_some_and(|s| s.command_sequence >= k && s.step > 0)
            {
                break;
            }
            assert!(
                start.elapsed() < GUARD,
                "the simulator did not step for command {k}"
            );
            std::thread::sleep(Duration::from_micros(50));
        }
        let waited = start.elapsed();
        if waited > Duration::from_millis(50) {
            self.slow_steps += 1;
            if self.slow_steps <= 5 {
                println!("command {k}: the simulator stepped after {waited:?}");
            }
        }
        let s = self.latest.unwrap();
        self.max_attitude = self.max_attitude.max(rotation_angle(&s.attitude_wxyz));
    }

    fn hold(&mut self, q: &[f64]) {
        let zero = vec![0.0; q.len()];
        self.step(q, &zero, &zero);
    }

    /// The demo's maneuver (half-sine, `duration` s) from `from` to `to`, one command per
    /// simulator step.
    fn maneuver(&mut self, from: &[f64], to: &[f64], duration: f64) {
        let trajectory: Trajectory = ProfiledPath::between(from, to, duration, Profile::HalfSine)
            .unwrap()
            .into();
        let steps = (duration / STEP_S).round() as u64 + 1;
        let n = from.len();
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut stream = PiecewiseAccelerationStream::new(trajectory, STEP_S);
        for _ in 1..=steps {
            stream.next_command(&mut q, &mut qd, &mut qdd);
            self.step(&q, &qd, &qdd);
        }
    }
}

/// What the test sees of domain A directly (the service's side), to prove what the service
/// did while the link was down.
struct ServiceSide<'a> {
    wheels: edm_ipc::StreamSubscriber<WheelCommand>,
    events: edm_ipc::StreamSubscriber<Event>,
    health: edm_ipc::StreamSubscriber<Health>,
    _bus: Bus<'a>,
    stale_events: u64,
    resumed_events: u64,
    safe_zero_wheel_commands: u64,
    nonzero_safe_torque: u64,
    latest_health: Option<Health>,
}

impl<'a> ServiceSide<'a> {
    fn new(bus: Bus<'a>) -> ServiceSide<'a> {
        ServiceSide {
            wheels: bus.subscriber().unwrap(),
            events: bus.subscriber().unwrap(),
            health: bus.subscriber().unwrap(),
            _bus: bus,
            stale_events: 0,
            resumed_events: 0,
            safe_zero_wheel_commands: 0,
            nonzero_safe_torque: 0,
            latest_health: None,
        }
    }

    fn poll(&mut self) {
        let (mut stale, mut resumed) = (0, 0);
        self.events
            .poll_all(|e| {
                if e.source == Source::Disturbance.code() {
                    if e.code == EventCode::CommandsStale.code() {
                        stale += 1;
                    } else if e.code == EventCode::CommandsResumed.code() {
                        resumed += 1;
                    }
                }
            })
            .unwrap();
        self.stale_events += stale;
        self.resumed_events += resumed;
        let (mut safe, mut nonzero) = (0, 0);
        self.wheels
            .poll_all(|w| {
                if w.output_mode == OutputMode::SafeZero.code() {
                    safe += 1;
                    if w.torque_b_nm.iter().chain(w.applied()).any(|t| *t != 0.0) {
                        nonzero += 1;
                    }
                }
            })
            .unwrap();
        self.safe_zero_wheel_commands += safe;
        self.nonzero_safe_torque += nonzero;
        if let Some(h) = self.health.poll_latest().unwrap() {
            self.latest_health = Some(h);
        }
    }
}

#[test]
fn the_pipeline_flies_across_two_domains_and_survives_a_killed_link() {
    let t0 = Instant::now();
    let mut a = Pipeline::new("link");
    let mut b = Pipeline::new("link");
    assert_eq!(a.prefix, b.prefix, "one pipeline, two domains");
    assert_ne!(a.settings().prefix(), b.settings().prefix());
    assert_ne!(a.settings().root_path(), b.settings().root_path());
    let prefix = a.prefix.clone();
    let port = free_port();
    let listen = format!("tcp/127.0.0.1:{port}");

    let service = a.spawn(
        "edm-disturbance",
        &[
            "--prefix",
            &prefix,
            "--model",
            MODEL,
            "--mode",
            "on-command",
        ],
    );
    let step = STEP_S.to_string();
    let sim = b.spawn(
        "edm-sim",
        &[
            "--prefix",
            &prefix,
            "--model",
            MODEL,
            "--mode",
            "lockstep",
            "--control",
            "wheels",
            "--feedforward",
            "external",
            "--feedback",
            "off",
            "--wheels",
            "pyramid4",
            "--step",
            &step,
        ],
    );
    let monitor = b.spawn("edm", &["monitor", "--prefix", &prefix, "--format", "json"]);
    let link_a = a.spawn_exe(
        "edm-link",
        link_exe(),
        &["--prefix", &prefix, "--listen", &listen],
    );
    let link_b_args = ["--prefix", prefix.as_str(), "--connect", listen.as_str()];
    let link_b = b.spawn_exe("edm-link", link_exe(), &link_b_args);

    let node_a = a.node("edm-test-a");
    let node_b = b.node("edm-test-b");
    {
        let mut side_a = ServiceSide::new(Bus::new(&node_a, &prefix).unwrap());
        let mut rig = Rig::new(Bus::new(&node_b, &prefix).unwrap());

        // The service's health reaches domain B only through the links.
        let crossed = wait_until(GUARD, || {
            rig.poll();
            rig.health.poll_latest().unwrap().is_some()
        });
        assert!(
            crossed,
            "the service's health never crossed the link\n{}",
            logs(&mut a, &[(service, "edm-disturbance"), (link_a, "link A")])
                + &logs(&mut b, &[(sim, "edm-sim"), (link_b, "link B")])
        );
        println!("health crossed A → B after {:?}", t0.elapsed());

        // Warm-up at the start pose until a wheel command computed in A for a command sent
        // from B comes back: the loop is closed across the link.
        let mut warmups = 0;
        while rig.last_feedforward_sequence == 0 || rig.last_feedforward_sequence < rig.sequence {
            rig.hold(&FROM);
            warmups += 1;
            assert!(
                warmups < 200,
                "no wheel command came back across the link\n{}",
                logs(&mut a, &[(service, "edm-disturbance"), (link_a, "link A")])
                    + &logs(&mut b, &[(sim, "edm-sim"), (link_b, "link B")])
            );
        }
        let lost_before = rig.lost_wheel_events;
        println!(
            "loop closed after {warmups} warm-up commands ({lost_before} lost-wheel-command events)"
        );

        // 1. The demo maneuver across the link.
        let flown_from = rig.sequence;
        rig.maneuver(&FROM, &TO, 2.0);
        // Holding the pose keeps the commands fresh (a pause would make the service stale).
        for _ in 0..200 {
            rig.hold(&TO);
        }
        rig.poll();
        side_a.poll();
        println!(
            "maneuver 1: {} commands, max attitude error {:.3e} rad, last wheel command back for #{} of #{}, reports in B {}, lost-wheel-command events {}, steps that waited > 50 ms {}",
            rig.sequence - flown_from,
            rig.max_attitude,
            rig.last_feedforward_sequence,
            rig.sequence,
            rig.reports_seen,
            rig.lost_wheel_events - lost_before,
            rig.slow_steps
        );
        assert!(
            rig.max_attitude < 1e-3,
            "the wheels did not hold the attitude across the link: {:.3e} rad\n{}",
            rig.max_attitude,
            logs(&mut a, &[(service, "edm-disturbance"), (link_a, "link A")])
                + &logs(&mut b, &[(sim, "edm-sim"), (link_b, "link B")])
        );
        assert!(rig.reports_seen > 0, "no disturbance report crossed to B");
        // edm status in domain B sees the service through the link: health, no model info.
        let status = b.spawn(
            "edm",
            &[
                "status",
                "--prefix",
                &prefix,
                "--format",
                "json",
                "--timeout",
                "1",
            ],
        );
        let code = b.process(status).wait(GUARD);
        let out = b.process(status).stdout();
        let json: serde_json::Value =
            serde_json::from_str(&out).unwrap_or_else(|e| panic!("edm status JSON: {e}\n{out}"));
        println!(
            "edm status in B: exit {code:?}, verdict {}, through_link {}, reasons {}",
            json["verdict"], json["through_link"], json["reasons"]
        );
        assert_eq!(json["through_link"], true, "{out}");
        assert!(json["health"].is_object(), "health crosses the link: {out}");
        assert!(json["model"].is_null(), "model info does not cross: {out}");
        assert_ne!(json["verdict"], "not_answering", "{out}");
        // The commands paused while edm status ran: fresh ones again (the service resumes),
        // so that what follows the kill is the dead link's doing.
        for _ in 0..200 {
            rig.hold(&TO);
        }
        rig.poll();
        side_a.poll();
        // Not asserted (a scheduling question on a loaded machine, not the link's
        // semantics): a round trip longer than the stale timeout makes the service stale.
        println!(
            "service stale events during the maneuver: {}",
            side_a.stale_events
        );
        let healthy = side_a.latest_health.unwrap();
        let stale_before = healthy.stale_events;
        let stale_events_before = side_a.stale_events;
        let safe_before = side_a.safe_zero_wheel_commands;
        let resumed_before = side_a.resumed_events;
        let lost_before = rig.lost_wheel_events;

        // 2. SIGKILL link B mid-run; the commander keeps commanding (holding the pose).
        b.process(link_b).signal(libc::SIGKILL);
        assert_eq!(b.process(link_b).wait(GUARD), None, "killed by the signal");
        let killed_at = rig.sequence;
        let went_stale = wait_until(GUARD, || {
            rig.hold(&TO);
            side_a.poll();
            side_a.stale_events > stale_events_before
                && side_a.safe_zero_wheel_commands > safe_before
                && side_a
                    .latest_health
                    .is_some_and(|h| h.stale_events > stale_before)
                && rig.lost_wheel_events > lost_before
        });
        println!(
            "link B killed: {} commands sent into the dead link; service in A: {} new commands_stale events, {} new safe_zero wheel commands ({} with a non-zero torque), health stale_events {}; simulator in B: {} lost-wheel-command events",
            rig.sequence - killed_at,
            side_a.stale_events - stale_events_before,
            side_a.safe_zero_wheel_commands - safe_before,
            side_a.nonzero_safe_torque,
            side_a.latest_health.map_or(0, |h| h.stale_events),
            rig.lost_wheel_events - lost_before
        );
        assert!(
            went_stale,
            "the dead link did not make the service stale and the simulator report lost wheel commands\n{}",
            logs(&mut a, &[(service, "edm-disturbance")])
        );
        assert_eq!(
            side_a.nonzero_safe_torque, 0,
            "safe_zero must carry zero feedforward"
        );

        // 3. Start link B again: the loop resumes, nothing else restarted.
        let link_b2 = b.spawn_exe("edm-link", link_exe(), &link_b_args);
        let resumed_from = rig.sequence;
        let resumed = wait_until(Duration::from_secs(60), || {
            rig.hold(&TO);
            side_a.poll();
            rig.last_feedforward_sequence > resumed_from && side_a.resumed_events > resumed_before
        });
        assert!(
            resumed,
            "the loop did not resume after the link was restarted\n{}",
            logs(&mut a, &[(service, "edm-disturbance"), (link_a, "link A")])
                + &logs(&mut b, &[(sim, "edm-sim"), (link_b2, "link B (restarted)")])
        );
        println!(
            "link B restarted: loop resumed after {} commands (new commands_resumed events in A: {})",
            rig.sequence - resumed_from,
            side_a.resumed_events - resumed_before
        );
        // Closed-loop again: back to the start pose across the new link.
        let max_before = rig.max_attitude;
        rig.max_attitude = 0.0;
        let lost_mid = rig.lost_wheel_events;
        rig.maneuver(&TO, &FROM, 2.0);
        println!(
            "maneuver 2 (after the restart): max attitude error {:.3e} rad (maneuver 1: {max_before:.3e}), lost-wheel-command events {}",
            rig.max_attitude,
            rig.lost_wheel_events - lost_mid
        );
        assert!(
            rig.max_attitude < 1e-3,
            "the wheels did not hold the attitude after the restart: {:.3e} rad",
            rig.max_attitude
        );
        assert!(
            a.process(service).running()
                && b.process(sim).running()
                && b.process(monitor).running(),
            "nothing else was restarted: every other process still runs"
        );

        // 4. Every process ends on SIGTERM with exit code 0.
        for (p, i, what) in [(&mut b, link_b2, "link B"), (&mut a, link_a, "link A")] {
            p.process(i).signal(libc::SIGTERM);
            let code = p.process(i).wait(GUARD);
            let stderr = p.process(i).stderr();
            assert_eq!(code, Some(0), "{what} on SIGTERM\n{}", tail(&stderr));
        }
    }
    drop(node_a);
    drop(node_b);
    for (in_a, i) in [(false, monitor), (false, sim), (true, service)] {
        let p = if in_a { &mut a } else { &mut b };
        p.process(i).signal(libc::SIGTERM);
        let code = p.process(i).wait(GUARD);
        let name = p.process(i).name.clone();
        assert_eq!(
            code,
            Some(0),
            "{name} on SIGTERM\n{}",
            tail(&p.process(i).stderr())
        );
    }
    let monitored = b.process(monitor).stdout();
    for topic in ["disturbance_report", "wheel_command", "health", "sim_state"] {
        assert!(
            monitored.contains(&format!("\"topic\":\"{topic}\"")),
            "edm monitor in domain B saw no {topic}"
        );
    }
    // Nothing left in /dev/shm or under either root.
    for (p, what) in [(&a, "A"), (&b, "B")] {
        let left = p.leftovers();
        assert!(left.is_empty(), "domain {what} left {left:?}");
    }
    println!("whole test: {:?}", t0.elapsed());
}
