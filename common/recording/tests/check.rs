//! The replay check on recordings made in process: the disturbance cycle's own outputs
//! written with the recording writer, then checked with the same and with an edited model.

#![allow(clippy::unwrap_used)]

use edm_disturbance::{DisturbanceCycle, ServiceConfig};
use edm_msgs::{EventCode, JointCommand, Occurrence, Severity, Topic, WheelTelemetry};
use edm_recording::codec::bytes_of;
use edm_recording::{
    ConfigSource, ModelSource, Recording, RecordingMetadata, RecordingWriter, check,
};

const START_NS: u64 = 1_000_000_000;
const PERIOD_NS: u64 = 1_000_000;

/// What the simulated recorder misses and how telemetry arrives.
#[derive(Default)]
struct Run {
    /// Every `n`-th cycle a telemetry sample is made, and it reaches the service one cycle
    /// later (so it is not the newest telemetry stamped before the cycle that uses it).
    telemetry_every: Option<u64>,
    /// Cycles whose wheel command the recorder misses.
    missed_cycles: Vec<u64>,
    /// Cycles whose telemetry (the one the cycle took) the recorder misses.
    missed_telemetry: Vec<u64>,
}

/// Runs `steps` cycles of a slow joint motion as the service would and records them.
fn record(path: &std::path::Path, model: &ModelSource, steps: u64) {
    record_run(path, model, steps, &Run::default());
}

fn record_run(path: &std::path::Path, model: &ModelSource, steps: u64, run: &Run) {
    let config = ConfigSource::resolve(None).unwrap();
    let meta = RecordingMetadata {
        model: Some(model.clone()),
        config: Some(config.clone()),
        ..RecordingMetadata::default()
    };
    let topics = [
        Topic::JointCommand,
        Topic::DisturbanceReport,
        Topic::WheelCommand,
        Topic::Event,
        Topic::WheelTelemetry,
    ];
    let mut w = RecordingWriter::create(path, &topics, &meta).unwrap();
    let mut cycle =
        DisturbanceCycle::new(model.load().unwrap(), &config.load().unwrap(), START_NS).unwrap();
    cycle.push_event(
        START_NS,
        Occurrence::new(EventCode::ServiceStarted, Severity::Info),
    );
    for e in cycle.events() {
        w.write(Topic::Event, 0, 0, bytes_of(e)).unwrap();
    }
    cycle.clear_events();
    let mut in_flight: Option<WheelTelemetry> = None;
    for k in 1..=steps {
        let t = START_NS + k * PERIOD_NS;
        let s = k as f64 * 1e-3;
        let cmd = JointCommand::new(
            k,
            t,
            &[0.3 + s, 0.8 - s, -0.6 + 0.5 * s],
            &[1.0, -1.0, 0.5],
            &[0.1, 0.0, -0.2],
        )
        .unwrap();
        w.write(Topic::JointCommand, t, t, bytes_of(&cmd)).unwrap();
        cycle.offer_command(&cmd, t + 1000);
        if let Some(t) = in_flight.take() {
            cycle.offer_telemetry(&t);
            if !run.missed_telemetry.contains(&k) {
                w.write(Topic::WheelTelemetry, t.stamp_ns, t.stamp_ns, bytes_of(&t))
                    .unwrap();
            }
        }
        let outcome = cycle.step(t + 1000);
        if outcome.report_fresh {
            w.write(Topic::DisturbanceReport, t, t, bytes_of(cycle.report()))
                .unwrap();
        }
        if !run.missed_cycles.contains(&k) {
            w.write(Topic::WheelCommand, t, t, bytes_of(cycle.wheel_command()))
                .unwrap();
        }
        if run.telemetry_every.is_some_and(|n| k % n == 0) {
            // Measured a little off the estimate, stamped before this cycle but arriving
            // only at the next (a guess by stamp would offer it to this one).
            let wc = cycle.wheel_command();
            let mut tm = WheelTelemetry::ZERO;
            tm.stamp_ns = t - 100_000;
            tm.wheel_count = wc.wheel_count;
            for i in 0..wc.wheel_count as usize {
                tm.momentum_nms[i] = wc.momentum_nms[i] + 1e-3 * (k as f64 + i as f64);
            }
            in_flight = Some(tm);
        }
    }
    w.finish().unwrap();
}

#[test]
fn the_same_model_shows_no_difference_and_an_edited_mass_shows_the_first() {
    let dir = std::env::temp_dir().join(format!("edm-recording-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.mcap");
    let model = ModelSource::resolve("table2_three_link").unwrap();
    record(&path, &model, 50);

    let rec = Recording::open(&path).unwrap();
    let meta = rec.metadata();
    let recorded_model = meta.model.clone().unwrap();
    assert_eq!(recorded_model.sha256(), model.sha256());
    let config: ServiceConfig = meta.config.clone().unwrap().load().unwrap();
    let same = check(&rec, recorded_model.load().unwrap(), &config).unwrap();
    assert_eq!(same.difference, None, "{:?}", same.difference);
    assert_eq!(
        (same.cycles, same.reports_compared, same.commands_offered),
        (50, 50, 50)
    );

    let mut edited = recorded_model.clone();
    edited.text = edited.text.replacen(
        "name = \"link2\"\nmass_kg = 1.0",
        "name = \"link2\"\nmass_kg = 1.25",
        1,
    );
    assert_ne!(
        edited.text, recorded_model.text,
        "the model names link2 with mass 1.0"
    );
    let diff = check(&rec, edited.load().unwrap(), &config).unwrap();
    let d = diff.difference.unwrap();
    assert_eq!((d.topic, d.sequence, d.cycle), ("disturbance_report", 1, 0));
    assert!(d.field.starts_with("z2_rad_rad_or_rad_m["), "{d}");
    assert_ne!(d.recorded, d.replayed);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_telemetry_each_cycle_took_is_replayed_and_missed_inputs_are_not_compared() {
    let dir = std::env::temp_dir().join(format!("edm-recording-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = ModelSource::resolve("table2_three_link").unwrap();
    let check_of = |path: &std::path::Path| {
        let rec = Recording::open(path).unwrap();
        let meta = rec.metadata();
        let config: ServiceConfig = meta.config.clone().unwrap().load().unwrap();
        check(&rec, meta.model.clone().unwrap().load().unwrap(), &config).unwrap()
    };

    // Telemetry that arrives a cycle after its stamp: replayed at the cycle that took it.
    let late = dir.join("late.mcap");
    let run = Run {
        telemetry_every: Some(3),
        ..Run::default()
    };
    record_run(&late, &model, 60, &run);
    let r = check_of(&late);
    assert_eq!(r.difference, None, "{:?}", r.difference);
    assert_eq!((r.cycles, r.cycles_not_compared), (60, 0));

    // A wheel command and a telemetry sample the recorder missed: the cycles after them are
    // not compared until recorded telemetry re-seeds the wheel state, and nothing differs.
    let gaps = dir.join("gaps.mcap");
    let run = Run {
        telemetry_every: Some(3),
        missed_cycles: vec![20],
        missed_telemetry: vec![31],
    };
    record_run(&gaps, &model, 60, &run);
    let r = check_of(&gaps);
    assert_eq!(r.difference, None, "{:?}", r.difference);
    assert_eq!(r.cycles, 59);
    // Cycle 21 (right after the missed one; 22 takes telemetry and re-seeds), then 31..=33
    // (31 took the unrecorded telemetry; 34 takes the next).
    assert_eq!(r.cycles_not_compared, 1 + 3);
    // Report 20 is recorded, but its cycle is not: the replay offers command 20 with 21.
    assert_eq!(r.reports_not_replayed, 1);
    std::fs::remove_dir_all(&dir).unwrap();
}
