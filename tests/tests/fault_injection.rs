//! Fault injection (issue 14): a running pipeline — disturbance service, simulator,
//! commander (`edm command`), monitor (`edm monitor`), planner — in which, every few hundred
//! milliseconds, a process chosen at random is killed with SIGKILL and restarted at once.
//!
//! Checked all along, by a monitor in this test that reads every sample it receives:
//! nothing non-finite is ever published; a wheel command in feed-forward mode never comes
//! from a joint command stamped longer ago than the stale timeout (the service's stamp-age
//! rule, `loop.stale_from_stamp`, checked exactly: wheel command stamp − command stamp); no
//! survivor dies or stalls when another process is killed (its own counter — health cycles,
//! simulation steps, command sequence numbers — advances in every round); every restarted
//! process starts (the role is free again after a SIGKILL). At the end a SIGTERM stops every
//! process with exit code 0; what remains is at most the files of nodes SIGKILLed half-way
//! through creating themselves or cleaning another (iceoryx2 leaves them "undefined") and the
//! node counter, and `edm cleanup` then leaves nothing in /dev/shm or the root path.
//!
//! `EDM_FAULT_SECS` sets the duration (default 60 s; the closing measurements ran 600 s);
//! `EDM_FAULT_SEED` the seed of the victims and pauses. The figures are printed at the end.
#![allow(clippy::unwrap_used)]

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, wait_until};
use edm_ipc::StreamSubscriber;
use edm_msgs::{
    DisturbanceReport, Event, Health, JointCommand, OutputMode, SaturationWarning, SimState,
    WheelCommand,
};
use edm_testkit::random::Seeded;

const MODEL: &str = "table2_three_link";
const SECOND: Duration = Duration::from_secs(1);
/// The service's stale timeout (ms): `loop.stale_timeout_ms` of the built-in
/// `configs/disturbance/default.toml`, which the service runs with here.
const STALE_MS: u64 = 100;

const ROLES: [&str; 5] = ["service", "simulator", "commander", "monitor", "planner"];

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The last lines of a process's stderr, for a failure message.
fn tail(text: &str) -> &str {
    let at = text.len().saturating_sub(3000);
    let at = (at..text.len())
        .find(|&i| text.is_char_boundary(i))
        .unwrap_or(0);
    &text[at..]
}

/// Every thread's stack of a stalled process (gdb), for the failure message; what went wrong
/// if gdb is missing or not allowed.
fn backtraces(pid: i32) -> String {
    match std::process::Command::new("gdb")
        .args([
            "-batch",
            "-p",
            &pid.to_string(),
            "-ex",
            "thread apply all bt 30",
        ])
        .output()
    {
        Ok(out) => {
            let text = String::from_utf8_lossy(&out.stdout);
            let from = text.find("Thread ").unwrap_or(0);
            text[from..].chars().take(20_000).collect()
        }
        Err(e) => format!("(gdb -p {pid} could not run: {e})"),
    }
}

/// CPU time a process used over one second (clock ticks, user + system): tells a spinning
/// stall from a blocked one.
fn cpu_ticks_per_second(pid: i32) -> String {
    let ticks = || -> Option<u64> {
        let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
        let after = &stat[stat.rfind(')')? + 2..];
        let fields: Vec<&str> = after.split(' ').collect();
        Some(fields.get(11)?.parse::<u64>().ok()? + fields.get(12)?.parse::<u64>().ok()?)
    };
    let first = ticks();
    std::thread::sleep(Duration::from_secs(1));
    match (first, ticks()) {
        (Some(a), Some(b)) => format!("{} ticks of CPU in 1 s", b.saturating_sub(a)),
        _ => "(/proc stat unreadable)".into(),
    }
}

/// A stalled process's open descriptors (`/proc/PID/fd`), for the failure message.
fn descriptors(pid: i32) -> String {
    let dir = format!("/proc/{pid}/fd");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return format!("({dir} unreadable)");
    };
    let mut lines: Vec<(u32, String)> = entries
        .flatten()
        .filter_map(|e| {
            let n = e.file_name().to_string_lossy().parse().ok()?;
            let target = std::fs::read_link(e.path()).ok()?;
            Some((n, target.display().to_string()))
        })
        .collect();
    lines.sort();
    lines
        .iter()
        .map(|(n, t)| format!("{n} -> {t}"))
        .collect::<Vec<_>>()
        .join("\n")
}

fn start(p: &mut Pipeline, role: &str) -> usize {
    let prefix = p.prefix.clone();
    let common = ["--prefix", prefix.as_str()];
    match role {
        "service" => p.spawn(
            "edm-disturbance",
            &[&common[..], &["--model", MODEL, "--rate", "200"]].concat(),
        ),
        "simulator" => p.spawn("edm-sim", &[&common[..], &["--model", MODEL]].concat()),
        "commander" => p.spawn(
            "edm",
            &[
                &["command"][..],
                &common[..],
                &["--model", MODEL, "--demo", "sine", "--rate", "200"],
            ]
            .concat(),
        ),
        "monitor" => p.spawn(
            "edm",
            &[&["monitor"][..], &common[..], &["--format", "json"]].concat(),
        ),
        "planner" => p.spawn("edm-planner", &[&common[..], &["--model", MODEL]].concat()),
        _ => unreachable!("{role}"),
    }
}

/// What the checking monitor saw (shared with the kill loop).
#[derive(Debug, Default)]
struct Seen {
    /// Progress counters: the service's health cycles, the simulator's steps, the
    /// commander's sequence numbers (the latest seen of each; a restart starts again).
    service_cycles: AtomicU64,
    sim_steps: AtomicU64,
    command_sequence: AtomicU64,
    /// Samples checked, and the violations found (with the first one's description).
    samples: AtomicU64,
    non_finite: AtomicU64,
    stale_torque: AtomicU64,
    max_feedforward_age_ns: AtomicU64,
    first_violation: std::sync::Mutex<Option<String>>,
    stop: AtomicBool,
}

impl Seen {
    fn violation(&self, counter: &AtomicU64, what: String) {
        counter.fetch_add(1, Ordering::Relaxed);
        let mut first = self.first_violation.lock().unwrap();
        first.get_or_insert(what);
    }
}

fn finite(values: impl IntoIterator<Item = f64>) -> bool {
    values.into_iter().all(f64::is_finite)
}

fn check_wheel(seen: &Seen, w: &WheelCommand) {
    let values = w
        .torque_b_nm
        .iter()
        .chain(&w.commanded_nm)
        .chain(&w.applied_nm)
        .chain(&w.momentum_nms)
        .chain(&w.speed_rad_s)
        .copied();
    if !finite(values) {
        seen.violation(&seen.non_finite, format!("wheel command {w:?}"));
    }
    if w.output_mode == OutputMode::Feedforward.code() {
        let age = w.compute_stamp_ns.saturating_sub(w.command_stamp_ns);
        seen.max_feedforward_age_ns
            .fetch_max(age, Ordering::Relaxed);
        if age > STALE_MS * 1_000_000 {
            seen.violation(
                &seen.stale_torque,
                format!("feed-forward from a command {age} ns old: {w:?}"),
            );
        }
    } else if !w.torque_b_nm.iter().all(|t| *t == 0.0) {
        seen.violation(&seen.stale_torque, format!("safe output not zero: {w:?}"));
    }
}

fn check_report(seen: &Seen, r: &DisturbanceReport) {
    let values =
        r.z2.iter()
            .flatten()
            .chain(&r.singular_values)
            .chain(std::iter::once(&r.sigma_max))
            .chain(r.null_basis.iter().flatten())
            .chain(&r.omega_b_rad_s)
            .chain(&r.wheel_momentum_b_nms)
            .chain(&r.wheel_torque_b_nm)
            .copied();
    if !finite(values) {
        seen.violation(&seen.non_finite, format!("report {r:?}"));
    }
}

fn check_state(seen: &Seen, s: &SimState) {
    let values = [s.sim_time_s, s.fuel_rotational_kg, s.fuel_translational_kg]
        .into_iter()
        .chain(s.attitude_wxyz)
        .chain(s.position_n_m)
        .chain(s.velocity_b_m_s)
        .chain(s.omega_b_rad_s)
        .chain(s.q)
        .chain(s.qd)
        .chain(s.wheel_speed_rad_s)
        .chain(s.wheel_momentum_nms)
        .chain(s.linear_momentum_n);
    if !finite(values) {
        seen.violation(&seen.non_finite, format!("state {s:?}"));
    }
}

/// The checking monitor: reads every stream until told to stop.
fn monitor(p_settings: edm_ipc::IpcSettings, prefix: String, seen: Arc<Seen>) {
    let node = edm_ipc::IpcNode::create("fault-checker", &p_settings).unwrap();
    let bus = Bus::new(&node, &prefix).unwrap();
    let wheels: StreamSubscriber<WheelCommand> = bus.subscriber().unwrap();
    let reports: StreamSubscriber<DisturbanceReport> = bus.subscriber().unwrap();
    let states: StreamSubscriber<SimState> = bus.subscriber().unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    let commands: StreamSubscriber<JointCommand> = bus.subscriber().unwrap();
    let warnings: StreamSubscriber<SaturationWarning> = bus.subscriber().unwrap();
    let events: StreamSubscriber<Event> = bus.subscriber().unwrap();
    while !seen.stop.load(Ordering::Relaxed) {
        let mut n = 0;
        n += wheels.take_all(|w| check_wheel(&seen, w)).unwrap();
        n += reports.take_all(|r| check_report(&seen, r)).unwrap();
        n += states
            .take_all(|s| {
                check_state(&seen, s);
                seen.sim_steps.store(s.step, Ordering::Relaxed);
            })
            .unwrap();
        n += health
            .take_all(|h| {
                seen.service_cycles.store(h.cycles, Ordering::Relaxed);
            })
            .unwrap();
        n += commands
            .take_all(|c| {
                if !finite(c.q.iter().chain(&c.qd).chain(&c.qdd).copied()) {
                    seen.violation(&seen.non_finite, format!("joint command {c:?}"));
                }
                seen.command_sequence.store(c.sequence, Ordering::Relaxed);
            })
            .unwrap();
        n += warnings
            .take_all(|w| {
                if w.margin.is_nan() || w.time_to_saturation_s.is_nan() {
                    seen.violation(&seen.non_finite, format!("warning {w:?}"));
                }
            })
            .unwrap();
        n += events
            .take_all(|e| {
                if e.value.is_nan() {
                    seen.violation(&seen.non_finite, format!("event {e:?}"));
                }
            })
            .unwrap();
        seen.samples.fetch_add(n as u64, Ordering::Relaxed);
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// The progress counter of a role the monitor can see (`None`: the role publishes nothing
/// periodic; only its liveness is checked). A restarted service or commander counts again
/// from its start, so a round compares "changed", not "grew".
fn progress(seen: &Seen, role: &str) -> Option<u64> {
    match role {
        "service" => Some(seen.service_cycles.load(Ordering::Relaxed)),
        "simulator" => Some(seen.sim_steps.load(Ordering::Relaxed)),
        "commander" => Some(seen.command_sequence.load(Ordering::Relaxed)),
        _ => None,
    }
}

#[test]
fn random_sigkills_lose_nothing_and_leave_nothing() {
    let secs = env_u64("EDM_FAULT_SECS", 60);
    let mut rng = Seeded::new(env_u64("EDM_FAULT_SEED", 0x5eed_f417));
    let mut p = Pipeline::new("faults");
    let mut index: Vec<usize> = ROLES.iter().map(|r| start(&mut p, r)).collect();

    let seen = Arc::new(Seen::default());
    let checker = {
        let (settings, prefix, seen) = (p.settings().clone(), p.prefix.clone(), seen.clone());
        std::thread::spawn(move || monitor(settings, prefix, seen))
    };
    assert!(
        wait_until(60 * SECOND, || ["service", "simulator", "commander"]
            .iter()
            .all(|r| progress(&seen, r).unwrap_or(0) > 0)),
        "the pipeline never ran: service {:?}, simulator {:?}, commander {:?}",
        tail(&p.process(index[0]).stderr()),
        tail(&p.process(index[1]).stderr()),
        tail(&p.process(index[2]).stderr())
    );

    let mut kills = [0u64; ROLES.len()];
    let mut rounds = 0u64;
    let began = Instant::now();
    while began.elapsed() < Duration::from_secs(secs) {
        let victim = rng.below(ROLES.len());
        let before: Vec<Option<u64>> = ROLES.iter().map(|r| progress(&seen, r)).collect();
        p.process(index[victim]).signal(libc::SIGKILL);
        p.process(index[victim]).wait(10 * SECOND);
        index[victim] = start(&mut p, ROLES[victim]);
        kills[victim] += 1;
        rounds += 1;
        std::thread::sleep(Duration::from_millis(200 + rng.below(300) as u64));
        for (r, role) in ROLES.iter().enumerate() {
            let proc = p.process(index[r]);
            assert!(
                proc.running(),
                "round {rounds}: {role} is not running (killed: {}); stderr:\n{}",
                ROLES[victim],
                tail(&proc.stderr())
            );
            if r == victim {
                continue;
            }
            // A survivor keeps going: its counter moved during the round. (The simulator
            // and the monitor read what others publish: they must not stall either.)
            if let (Some(b), Some(now)) = (before[r], progress(&seen, role)) {
                let moved = now != b || wait_until(5 * SECOND, || progress(&seen, role) != Some(b));
                if !moved {
                    let proc = p.process(index[r]);
                    panic!(
                        "round {rounds}: {role} stalled at {b} after {} was killed; its stderr:\n{}\n\
                         {}; its descriptors:\n{}\nits threads:\n{}",
                        ROLES[victim],
                        tail(&proc.stderr()),
                        cpu_ticks_per_second(proc.pid()),
                        descriptors(proc.pid()),
                        backtraces(proc.pid())
                    );
                }
            }
        }
    }

    // The final SIGTERM: every process exits 0.
    for (r, role) in ROLES.iter().enumerate() {
        let proc = p.process(index[r]);
        proc.signal(libc::SIGTERM);
        let code = proc.wait(30 * SECOND);
        assert_eq!(
            code,
            Some(0),
            "{role} at the end; stderr:\n{}",
            tail(&proc.stderr())
        );
    }
    seen.stop.store(true, Ordering::Relaxed);
    checker.join().unwrap();

    let samples = seen.samples.load(Ordering::Relaxed);
    let non_finite = seen.non_finite.load(Ordering::Relaxed);
    let stale = seen.stale_torque.load(Ordering::Relaxed);
    let max_age = seen.max_feedforward_age_ns.load(Ordering::Relaxed);
    eprintln!(
        "fault injection: {secs} s, {rounds} SIGKILLs ({}), {samples} samples checked, \
         {non_finite} non-finite, {stale} stale-torque, oldest feed-forward command {:.1} ms",
        ROLES
            .iter()
            .zip(kills)
            .map(|(r, k)| format!("{r} {k}"))
            .collect::<Vec<_>>()
            .join(", "),
        max_age as f64 * 1e-6
    );
    assert!(
        kills.iter().all(|&k| k > 0),
        "every role was killed: {kills:?}"
    );
    let first = seen.first_violation.lock().unwrap().clone();
    assert_eq!((non_finite, stale), (0, 0), "first: {first:?}");
    assert!(samples > rounds, "the monitor saw the streams");

    // What remains after the final SIGTERM. iceoryx2 0.10 leaves the files of a node that
    // was SIGKILLed half-way through creating itself or cleaning up another (its monitor
    // and tags without details: an "undefined" or detail-less "dead" node that no dead-node
    // cleanup touches), and
    // then keeps its node counter. Those, and only those, may remain; `edm cleanup` removes
    // them.
    edm_ipc::release_domain_if_unused(p.settings()).unwrap();
    let nodes = edm_ipc::list_nodes(p.settings()).unwrap();
    assert!(
        nodes
            .iter()
            .all(edm_integration_tests::is_detailless_remnant),
        "only half-created or half-cleaned nodes (no details) remain: {nodes:?}"
    );
    let left = p.all_files();
    assert!(
        left.shm.iter().all(|f| f
            .to_string_lossy()
            .ends_with(edm_ipc::cleanup::GLOBAL_MGMT_SUFFIX)),
        "no segment but the node counter remains: {left:?}"
    );
    eprintln!(
        "after the final SIGTERM: {} remnant node(s) {nodes:?}, {} file(s) left: {:?}",
        nodes.len(),
        left.len(),
        left.iter().collect::<Vec<_>>()
    );
    let cleanup = p.spawn("edm", &["cleanup"]);
    assert_eq!(
        p.process(cleanup).wait(60 * SECOND),
        Some(0),
        "{}",
        p.process(cleanup).stderr()
    );
    let left = p.all_files();
    assert!(
        left.is_empty(),
        "left in /dev/shm or the root path: {left:?}"
    );
}
