//! `edm plot FILE --out DIR`: time series of a recording as PNG and SVG.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use edm_msgs::{
    DisturbanceReport, Event, EventCode, Health, SaturationWarning, Severity, SimState,
    WheelCommand,
};
use edm_recording::{Recording, Stamped};
use plotters::style::RGBColor;

use crate::plot_chart::{Band, CURVES, Chart, Curve};

#[derive(Debug, Args)]
pub(crate) struct PlotArgs {
    /// The recording (MCAP).
    file: PathBuf,
    /// Directory for the pictures (created if missing).
    #[arg(long)]
    out: PathBuf,
}

/// Seconds since `origin` (wall-clock ns) of a message's own stamp.
fn t<T>(s: &Stamped<T>, origin: u64) -> f64 {
    s.publish_time_ns.saturating_sub(origin) as f64 * 1e-9
}

fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn curve(name: &str, color: RGBColor, points: Vec<(f64, f64)>) -> Curve {
    Curve {
        name: name.to_owned(),
        color,
        points,
        steps: false,
    }
}

fn per_wheel(
    wheels: &[Stamped<WheelCommand>],
    origin: u64,
    value: impl Fn(&WheelCommand, usize) -> f64,
) -> Vec<Curve> {
    let m = wheels
        .iter()
        .map(|w| (w.value.wheel_count as usize).min(edm_msgs::MAX_WHEELS))
        .max()
        .unwrap_or(0);
    (0..m)
        .map(|k| {
            curve(
                &format!("wheel {k}"),
                CURVES[k % CURVES.len()],
                wheels
                    .iter()
                    .map(|w| (t(w, origin), value(&w.value, k)))
                    .collect(),
            )
        })
        .collect()
}

fn symmetric(label: &str, v: Option<f64>) -> Vec<(String, f64)> {
    v.filter(|v| v.is_finite() && *v > 0.0)
        .map(|v| {
            vec![
                (
                    format!("{label} ±{}", crate::experiments_cmd::plots::sig3(v)),
                    v,
                ),
                (String::new(), -v),
            ]
        })
        .unwrap_or_default()
}

/// The pictures of a recording; returns the file stems written.
pub(crate) fn plot(
    recording: &Recording,
    out: &std::path::Path,
) -> anyhow::Result<Vec<&'static str>> {
    let reports = recording.typed::<DisturbanceReport>()?;
    let wheels = recording.typed::<WheelCommand>()?;
    let sims = recording.typed::<SimState>()?;
    let warnings = recording.typed::<SaturationWarning>()?;
    let events = recording.typed::<Event>()?;
    let health = recording.typed::<Health>()?;
    let origin = [
        reports.first().map(|s| s.publish_time_ns),
        wheels.first().map(|s| s.publish_time_ns),
        sims.first().map(|s| s.publish_time_ns),
        health.first().map(|s| s.publish_time_ns),
        events.first().map(|s| s.publish_time_ns),
    ]
    .into_iter()
    .flatten()
    .filter(|v| *v > 0)
    .min()
    .unwrap_or(0);
    // Wheel limits from the recorded service configuration, when it has one.
    let cluster = recording
        .metadata()
        .config
        .as_ref()
        .and_then(|c| c.load().ok())
        .map(|c| c.wheels);
    let limit = |f: fn(&edm_wheels::WheelSpec) -> f64| {
        cluster
            .as_ref()
            .and_then(|c| c.wheels().iter().map(f).reduce(f64::min))
    };
    let mut charts: Vec<(&'static str, Chart)> = Vec::new();

    charts.push((
        "attitude_error",
        Chart {
            title: "Spacecraft attitude error (simulator)".into(),
            y_label: "rotation from the start (rad)".into(),
            curves: vec![curve(
                "attitude error",
                CURVES[0],
                sims.iter()
                    .map(|s| {
                        let q = &s.value.attitude_wxyz;
                        let v = (q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
                        (t(s, origin), 2.0 * v.atan2(q[0].abs()))
                    })
                    .collect(),
            )],
            ..Chart::default()
        },
    ));
    charts.push((
        "disturbance_rate",
        Chart {
            title: "Disturbance rate |Z2 q̇| the service computed".into(),
            y_label: "|ω_b| (rad/s)".into(),
            curves: vec![curve(
                "|Z2 q̇|",
                CURVES[1],
                reports
                    .iter()
                    .map(|r| (t(r, origin), norm(&r.value.omega_b_rad_s)))
                    .collect(),
            )],
            ..Chart::default()
        },
    ));
    charts.push((
        "sigma_max",
        Chart {
            title: "σmax of Z2 (hot-spot index)".into(),
            y_label: "σmax (rad/rad)".into(),
            curves: vec![curve(
                "σmax",
                CURVES[2],
                reports
                    .iter()
                    .map(|r| (t(r, origin), r.value.sigma_max))
                    .collect(),
            )],
            ..Chart::default()
        },
    ));
    charts.push((
        "body_torque",
        Chart {
            title: "Body torque on the rotors (wheel command, after the limits)".into(),
            y_label: "τ_w,b (N·m)".into(),
            curves: (0..3)
                .map(|a| {
                    curve(
                        ["x", "y", "z"][a],
                        CURVES[a],
                        wheels
                            .iter()
                            .map(|w| (t(w, origin), w.value.torque_b_nm[a]))
                            .collect(),
                    )
                })
                .collect(),
            ..Chart::default()
        },
    ));
    charts.push((
        "wheel_torque",
        Chart {
            title: "Per-wheel torque applied".into(),
            y_label: "torque (N·m)".into(),
            curves: per_wheel(&wheels, origin, |w, k| w.applied_nm[k]),
            limits: symmetric("torque limit", limit(|w| w.torque_max)),
            ..Chart::default()
        },
    ));
    charts.push((
        "wheel_momentum",
        Chart {
            title: "Wheel momentum (service estimate)".into(),
            y_label: "h (N·m·s)".into(),
            curves: per_wheel(&wheels, origin, |w, k| w.momentum_nms[k]),
            limits: symmetric(
                "momentum limit",
                limit(edm_wheels::WheelSpec::momentum_capacity),
            ),
            ..Chart::default()
        },
    ));
    charts.push((
        "wheel_speed",
        Chart {
            title: "Wheel speed relative to the spacecraft".into(),
            y_label: "speed (rad/s)".into(),
            curves: per_wheel(&wheels, origin, |w, k| w.speed_rad_s[k]),
            limits: symmetric("speed limit", limit(|w| w.speed_max)),
            ..Chart::default()
        },
    ));
    charts.push(("saturation", saturation_chart(&warnings, origin)));
    charts.push(("rejections", rejection_chart(&events, origin)));
    charts.push((
        "loop_timing",
        Chart {
            title: "Service loop: execution time and cycle slips (health)".into(),
            y_label: "µs  |  slips (count)".into(),
            curves: vec![
                curve(
                    "last execution time (µs)",
                    CURVES[0],
                    health
                        .iter()
                        .map(|h| (t(h, origin), h.value.last_exec_ns as f64 * 1e-3))
                        .collect(),
                ),
                curve(
                    "largest execution time so far (µs)",
                    CURVES[1],
                    health
                        .iter()
                        .map(|h| (t(h, origin), h.value.max_exec_ns as f64 * 1e-3))
                        .collect(),
                ),
                Curve {
                    steps: true,
                    ..curve(
                        "cycle slips since start",
                        CURVES[2],
                        health
                            .iter()
                            .map(|h| (t(h, origin), h.value.cycle_slips as f64))
                            .collect(),
                    )
                },
            ],
            ..Chart::default()
        },
    ));

    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut written = Vec::new();
    for (stem, chart) in &charts {
        chart.write(out, stem)?;
        written.push(*stem);
    }
    Ok(written)
}

fn saturation_chart(warnings: &[Stamped<SaturationWarning>], origin: u64) -> Chart {
    // Per wheel, the worst severity over its limit kinds as it changes.
    let mut per_kind: BTreeMap<(u8, u8), u8> = BTreeMap::new();
    let mut curves: BTreeMap<u8, Vec<(f64, f64)>> = BTreeMap::new();
    for w in warnings {
        let v = &w.value;
        per_kind.insert((v.wheel, v.kind), v.severity);
        let worst = per_kind
            .iter()
            .filter(|((wheel, _), _)| *wheel == v.wheel)
            .map(|(_, s)| *s)
            .max()
            .unwrap_or(0);
        let points = curves.entry(v.wheel).or_default();
        if points.is_empty() {
            points.push((0.0, 0.0));
        }
        points.push((t(w, origin), f64::from(worst)));
    }
    let level = |s: Severity| f64::from(s.code());
    let band = |s: Severity, color: RGBColor| Band {
        from: level(s) - 0.5,
        to: level(s) + 0.5,
        color,
        label: s.name().to_owned(),
    };
    Chart {
        title: "Wheel saturation severity (saturation warnings)".into(),
        y_label: "severity (0 info … 3 saturated)".into(),
        curves: curves
            .into_iter()
            .map(|(k, points)| Curve {
                steps: true,
                ..curve(
                    &format!("wheel {k}"),
                    CURVES[k as usize % CURVES.len()],
                    points,
                )
            })
            .collect(),
        bands: vec![
            band(Severity::Caution, RGBColor(255, 200, 0)),
            band(Severity::Warning, RGBColor(255, 120, 0)),
            band(Severity::Saturated, RGBColor(220, 0, 0)),
        ],
        ..Chart::default()
    }
}

fn rejection_chart(events: &[Stamped<Event>], origin: u64) -> Chart {
    let mut total = 0.0;
    let mut points = vec![(0.0, 0.0)];
    for e in events
        .iter()
        .filter(|e| e.value.code == EventCode::CommandRejected.code())
    {
        // A rate-limited event stands for `value` occurrences.
        total += e.value.value.max(1.0);
        points.push((t(e, origin), total));
    }
    let end = events.last().map_or(0.0, |e| t(e, origin));
    points.push((end, total));
    Chart {
        title: "Rejected joint commands (events)".into(),
        y_label: "rejected since start (count)".into(),
        curves: vec![Curve {
            steps: true,
            ..curve("command_rejected", CURVES[1], points)
        }],
        ..Chart::default()
    }
}

pub(crate) fn run(args: PlotArgs) -> anyhow::Result<()> {
    let recording = Recording::open(&args.file)?;
    let written = plot(&recording, &args.out)?;
    for stem in written {
        println!("{}", args.out.join(format!("{stem}.png")).display());
    }
    Ok(())
}
