//! The `edm` command's JSON outputs against their documented schema (`docs/cli-json.md`):
//! every command that prints JSON runs here, and each object's keys must be exactly the
//! documented ones (a key missing, renamed or undocumented fails). The test also fails when a
//! documented block is not exercised. `edm monitor`, `edm status` and `edm bench latency` run
//! against a real pipeline (service + simulator) in an isolated domain, which this test then
//! stops with SIGINT — the path a user's Ctrl-C takes — for every process, `edm monitor` and
//! `edm command` included.
#![allow(clippy::unwrap_used)]

#[path = "support/map_checks.rs"]
mod map_checks;

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;
use std::time::Duration;

use edm_bus::Bus;
use edm_integration_tests::{Pipeline, binary, wait_until, workspace_root};
use edm_ipc::{StreamPublisher, StreamSubscriber};
use edm_msgs::{Health, JointCommand};
use serde_json::Value;

const SECOND: Duration = Duration::from_secs(1);

/// The documented blocks the offline test exercises (no pipeline needed); the pipeline
/// test checks that it ran every other one.
const OFFLINE: [&str; 6] = [
    "model-check",
    "z2",
    "bench-kernel",
    "bench-stalls",
    "map-2",
    "map-3",
];

fn offline_ids() -> BTreeSet<String> {
    OFFLINE.map(String::from).into()
}

/// `id → [(path, keys)]` from the doc's ```` ```cli-json id ```` blocks.
type Schema = BTreeMap<String, Vec<(String, BTreeSet<String>)>>;

fn schema() -> Schema {
    let text = std::fs::read_to_string(workspace_root().join("docs/cli-json.md")).unwrap();
    let mut out = Schema::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        if let Some(id) = line.strip_prefix("```cli-json ") {
            current = Some(id.trim().to_owned());
            out.insert(id.trim().to_owned(), Vec::new());
        } else if line.starts_with("```") {
            current = None;
        } else if let Some(id) = &current {
            let (path, keys) = line.split_once(':').unwrap();
            out.get_mut(id).unwrap().push((
                path.trim().to_owned(),
                keys.split_whitespace().map(str::to_owned).collect(),
            ));
        }
    }
    assert!(out.len() >= 10, "cli-json blocks: {:?}", out.keys());
    out
}

/// The objects at `path` (`.`, `a`, `a[]`, `a.*`, `a.b[]`, …) of `v`.
fn objects_at<'v>(v: &'v Value, path: &str) -> Vec<&'v Value> {
    let mut at = vec![v];
    if path == "." {
        return at;
    }
    for seg in path.split('.') {
        let mut next = Vec::new();
        for x in at {
            if seg == "*" {
                next.extend(x.as_object().unwrap().values());
            } else if let Some(name) = seg.strip_suffix("[]") {
                next.extend(
                    x[name]
                        .as_array()
                        .unwrap_or_else(|| panic!("{name} is not an array")),
                );
            } else {
                next.push(&x[seg]);
            }
        }
        at = next;
    }
    at
}

/// Checks `v` against the documented block `id`; records that `id` was exercised.
fn check(schema: &Schema, used: &mut BTreeSet<String>, id: &str, v: &Value) {
    let block = schema
        .get(id)
        .unwrap_or_else(|| panic!("docs/cli-json.md documents no '{id}'"));
    for (path, keys) in block {
        let objects = objects_at(v, path);
        assert!(!objects.is_empty(), "{id}: nothing at {path} in {v}");
        for o in objects {
            let got: BTreeSet<String> = o
                .as_object()
                .unwrap_or_else(|| panic!("{id}: {path} is not an object: {o}"))
                .keys()
                .cloned()
                .collect();
            assert_eq!(
                &got,
                keys,
                "{id} at {path}: undocumented {:?}, missing {:?}",
                got.difference(keys).collect::<Vec<_>>(),
                keys.difference(&got).collect::<Vec<_>>()
            );
        }
    }
    used.insert(id.to_owned());
}

fn edm_json(args: &[&str]) -> Value {
    let out = Command::new(binary("edm")).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "edm {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "edm {args:?}: not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

fn read_json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn offline_commands_print_the_documented_keys_and_the_map_files_hold_the_kernels_numbers() {
    let schema = schema();
    let mut used = BTreeSet::new();
    let v = edm_json(&["model", "check", "table2_three_link", "--format", "json"]);
    check(&schema, &mut used, "model-check", &v);
    assert_eq!(v["dof"], 3);
    let v = edm_json(&[
        "z2",
        "--model",
        "table2_three_link",
        "--q",
        "0.3,0.8,-0.6",
        "--qd",
        "0.1,0,0",
        "--format",
        "json",
    ]);
    check(&schema, &mut used, "z2", &v);
    assert_eq!(
        (v["rank"].as_u64(), v["nullity"].as_u64()),
        (Some(1), Some(2)),
        "{v}"
    );
    let v = edm_json(&[
        "bench",
        "kernel",
        "--model",
        "table2_three_link",
        "--iterations",
        "20",
        "--warmup",
        "2",
        "--format",
        "json",
    ]);
    check(&schema, &mut used, "bench-kernel", &v);
    assert_eq!(v["iterations"], 20);
    let v = edm_json(&[
        "bench",
        "stalls",
        "--seconds",
        "0.05",
        "--rate",
        "1000,10000",
        "--format",
        "json",
    ]);
    check(&schema, &mut used, "bench-stalls", &v);
    assert_eq!(v["rates"].as_array().unwrap().len(), 2);
    assert_eq!(v["over"].as_array().unwrap().len(), 3);

    let tmp = std::env::temp_dir().join(format!("edm-cli-json-{}", std::process::id()));
    let (two, three) = (tmp.join("map2"), tmp.join("map3"));
    let run = |args: &[&str]| {
        let out = Command::new(binary("edm")).args(args).output().unwrap();
        assert!(
            out.status.success(),
            "edm {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    run(&[
        "map",
        "--model",
        "table1_two_link",
        "--joints",
        "0,1",
        "--resolution",
        "21",
        "--out",
        two.to_str().unwrap(),
    ]);
    check(
        &schema,
        &mut used,
        "map-2",
        &read_json(&two.join("map.json")),
    );
    map_checks::check_map2(
        &two,
        "table1_two_link",
        21,
        &read_json(&two.join("map.json")),
    );
    run(&[
        "map",
        "--model",
        "table2_three_link",
        "--joints",
        "0,1,2",
        "--resolution",
        "7",
        "--through",
        "0.3,1.0,0.8",
        "--out",
        three.to_str().unwrap(),
    ]);
    check(
        &schema,
        &mut used,
        "map-3",
        &read_json(&three.join("map.json")),
    );
    map_checks::check_map3(
        &three,
        "table2_three_link",
        7,
        &read_json(&three.join("map.json")),
    );
    std::fs::remove_dir_all(&tmp).unwrap();
    let offline = offline_ids();
    assert_eq!(used, offline);
}

/// Every monitor line has a `topic`; the lines of each topic are checked.
fn check_monitor_lines(schema: &Schema, used: &mut BTreeSet<String>, stdout: &str) {
    let mut topics = BTreeSet::new();
    for line in stdout.lines().filter(|l| !l.trim().is_empty()) {
        let v: Value = serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"));
        let topic = v["topic"].as_str().unwrap().to_owned();
        check(schema, used, &format!("monitor-{topic}"), &v);
        topics.insert(topic);
    }
    let all: BTreeSet<String> = [
        "disturbance_report",
        "wheel_command",
        "saturation_warning",
        "event",
        "health",
        "sim_state",
    ]
    .map(String::from)
    .into();
    assert_eq!(topics, all, "topics the monitor printed");
}

#[test]
fn pipeline_commands_print_the_documented_keys_and_every_process_stops_on_sigint() {
    let schema = schema();
    let mut used = BTreeSet::new();
    let mut p = Pipeline::new("clijson");
    let prefix = p.prefix.clone();
    // Small rotors (0.2 N·m·s) so held accelerations raise saturation warnings.
    let config = p.settings().root_path().join("service.toml");
    let mut text =
        String::from("[loop]\nmode = \"timer\"\nrate_hz = 500.0\nhealth_rate_hz = 50.0\n");
    for (name, axis) in [
        ("x", "[1.0, 0.0, 0.0]"),
        ("y", "[0.0, 1.0, 0.0]"),
        ("z", "[0.0, 0.0, 1.0]"),
    ] {
        text.push_str(&format!(
            "[[wheels.wheel]]\nname = \"{name}\"\naxis_b = {axis}\nrotor_inertia_kg_m2 = 0.01\n\
             torque_max_nm = 50.0\npower_max_w = 1e6\nspeed_max_rad_s = 20.0\n"
        ));
    }
    std::fs::write(&config, text).unwrap();
    let monitor = p.spawn("edm", &["monitor", "--prefix", &prefix, "--format", "json"]);
    let svc = p.spawn(
        "edm-disturbance",
        &[
            "--model",
            "table2_three_link",
            "--config",
            config.to_str().unwrap(),
            "--prefix",
            &prefix,
        ],
    );
    let sim = p.spawn(
        "edm-sim",
        &[
            "--model",
            "table2_three_link",
            "--prefix",
            &prefix,
            "--mode",
            "realtime",
            "--start",
            "now",
            "--control",
            "free",
        ],
    );
    let node = p.node("test");
    let bus = Bus::new(&node, &prefix).unwrap();
    let health: StreamSubscriber<Health> = bus.subscriber().unwrap();
    assert!(
        wait_until(30 * SECOND, || health.take_latest().unwrap().is_some()),
        "{}",
        p.process(svc).stderr()
    );

    // edm bench latency against the running service (its commands are sequences
    // 1…warmup+samples).
    let (warmup, samples) = (10u64, 60u64);
    let bench = p.spawn(
        "edm",
        &[
            "bench",
            "latency",
            "--prefix",
            &prefix,
            "--model",
            "table2_three_link",
            "--rate",
            "200",
            "--warmup",
            &warmup.to_string(),
            "--samples",
            &samples.to_string(),
            "--timeout-ms",
            "5000",
            "--format",
            "json",
        ],
    );
    let code = p.process(bench).wait(60 * SECOND);
    assert_eq!(code, Some(0), "{}", p.process(bench).stderr());
    let v: Value = serde_json::from_str(&p.process(bench).stdout()).unwrap();
    check(&schema, &mut used, "bench-latency", &v);
    assert_eq!(v["iceoryx2"]["sent"].as_u64(), Some(samples), "{v}");
    assert_eq!(v["iceoryx2"]["received"].as_u64(), Some(samples), "{v}");
    let sent = warmup + samples;

    // Held accelerations after the bench's commands: wheel commands, reports, warnings.
    let commands: StreamPublisher<JointCommand> = bus.publisher().unwrap();
    for k in 1..=300u64 {
        let cmd = JointCommand::new(
            sent + k,
            edm_os::now_ns(),
            &[0.2, 0.9, -0.4],
            &[0.0; 3],
            &[2.0, -3.0, 2.5],
        );
        commands.publish(cmd.unwrap()).unwrap();
        std::thread::sleep(Duration::from_millis(5));
    }
    let status = p.spawn(
        "edm",
        &[
            "status",
            "--prefix",
            &prefix,
            "--format",
            "json",
            "--timeout",
            "20",
        ],
    );
    // Healthy (0) or degraded (3: saturated rotors, or this test's commander connected but
    // silent, depending on what the status saw in its window); the verdict's rules are tested
    // in status_verdict.rs and instances.rs. Here: the exit code is the JSON's verdict.
    let code = p.process(status).wait(60 * SECOND);
    let v: Value = serde_json::from_str(&p.process(status).stdout()).unwrap();
    check(&schema, &mut used, "status", &v);
    let expected = match v["verdict"].as_str() {
        Some("healthy") => 0,
        Some("degraded") => 3,
        other => panic!("a running service is not {other:?}: {v}"),
    };
    assert_eq!(code, Some(expected), "{}", p.process(status).stderr());
    assert_eq!(v["exit_code"], expected, "{v}");

    // edm command runs until interrupted.
    let mut base = None;
    assert!(wait_until(30 * SECOND, || {
        base = health
            .take_latest()
            .unwrap()
            .map(|h| h.commands_accepted + h.rejected())
            .or(base);
        base.is_some()
    }));
    let base = base.unwrap();
    let cmd = p.spawn(
        "edm",
        &[
            "command",
            "--model",
            "table2_three_link",
            "--prefix",
            &prefix,
            "--demo",
            "sine",
            "--rate",
            "100",
        ],
    );
    // It publishes (the service counts its commands, accepted or rejected as out of order:
    // its sequence restarts at 1): running, its signal handler in place.
    let mut counted = 0;
    assert!(
        wait_until(30 * SECOND, || {
            if let Some(h) = health.take_latest().unwrap() {
                counted = h.commands_accepted + h.rejected();
            }
            counted >= base + 5
        }),
        "edm command never published; stderr:\n{}",
        p.process(cmd).stderr()
    );
    drop((commands, health, bus));
    drop(node);
    // Ctrl-C for each: exit 0 (a clean shutdown, the stats written, the domain released).
    for index in [cmd, monitor, sim, svc] {
        p.process(index).signal(libc::SIGINT);
        let code = p.process(index).wait(20 * SECOND);
        let name = p.process(index).name.clone();
        assert_eq!(
            code,
            Some(0),
            "{name} on SIGINT; stderr:\n{}",
            p.process(index).stderr()
        );
    }
    check_monitor_lines(&schema, &mut used, &p.process(monitor).stdout());
    let left = p.all_files();
    assert!(left.is_empty(), "left after SIGINT: {left:?}");

    let documented: BTreeSet<String> = schema.keys().cloned().collect();
    let offline = offline_ids();
    let not_run: Vec<&String> = documented
        .difference(&used)
        .filter(|id| !offline.contains(*id))
        .collect();
    assert!(
        not_run.is_empty(),
        "documented but not exercised: {not_run:?}"
    );
}
