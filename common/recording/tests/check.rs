//! The replay check on recordings made in process: the disturbance cycle's own outputs
//! written with the recording writer, then checked with the same and with an edited model.

#![allow(clippy::unwrap_used)]

use edm_disturbance::{DisturbanceCycle, ServiceConfig};
use edm_msgs::{EventCode, JointCommand, Occurrence, Severity, Topic};
use edm_recording::codec::bytes_of;
use edm_recording::{
    ConfigSource, ModelSource, Recording, RecordingMetadata, RecordingWriter, check,
};

const START_NS: u64 = 1_000_000_000;
const PERIOD_NS: u64 = 1_000_000;

/// Runs `steps` cycles of a slow joint motion as the service would and records them.
fn record(path: &std::path::Path, model: &ModelSource, steps: u64) {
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
        let outcome = cycle.step(t + 1000);
        if outcome.report_fresh {
            w.write(Topic::DisturbanceReport, t, t, bytes_of(cycle.report()))
                .unwrap();
        }
        w.write(Topic::WheelCommand, t, t, bytes_of(cycle.wheel_command()))
            .unwrap();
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
