//! The latency table (text) or document (JSON): per transport the percentiles of the whole
//! command → report time and of its three parts; for two transports the ratio per
//! percentile (uds / iceoryx2: above 1 means iceoryx2 is faster).

use hdrhistogram::Histogram;
use serde_json::{Value, json};

use super::{LatencyArgs, Measured, PACING_STALL_NS, PacingClass, PacingSplit, Transport};
use crate::Format;

const LEVELS: [(&str, f64); 4] = [("p50", 0.5), ("p90", 0.9), ("p99", 0.99), ("p999", 0.999)];

fn name(t: Transport) -> &'static str {
    match t {
        Transport::Iceoryx2 => "iceoryx2",
        Transport::Uds => "uds",
        Transport::Both => "both",
    }
}

/// min, p50, p90, p99, p99.9, max in µs (all 0 when nothing was received).
fn percentiles_us(h: &Histogram<u64>) -> Value {
    let us = |ns: u64| ns as f64 / 1000.0;
    if h.is_empty() {
        return json!({"min": 0.0, "p50": 0.0, "p90": 0.0, "p99": 0.0, "p999": 0.0, "max": 0.0});
    }
    let mut v = json!({"min": us(h.min()), "max": us(h.max())});
    for (k, q) in LEVELS {
        v[k] = json!(us(h.value_at_quantile(q)));
    }
    v
}

fn transport_json(m: &Measured) -> Value {
    json!({
        "latency_us": percentiles_us(&m.total),
        "sent": m.sent,
        "received": m.received,
        "parts_us": {
            "to_service": percentiles_us(&m.to_service),
            "compute": percentiles_us(&m.compute),
            "back": percentiles_us(&m.back),
        },
        "pacing": m.pacing.as_ref().map(pacing_json),
    })
}

/// The spinning pacer's split: the samples sent after a stall of the commander's CPU and
/// the others, each with its count, latency and time to the service.
fn pacing_json(p: &PacingSplit) -> Value {
    let class = |c: &PacingClass| {
        json!({
            "samples": c.total.len(),
            "latency_us": percentiles_us(&c.total),
            "to_service_us": percentiles_us(&c.to_service),
        })
    };
    json!({
        "stall_threshold_us": PACING_STALL_NS as f64 / 1000.0,
        "after_stall": class(&p.after_stall),
        "clean": class(&p.clean),
    })
}

pub(super) fn print(
    args: &LatencyArgs,
    model: &str,
    pin: Option<(usize, usize)>,
    results: &[(Transport, Measured)],
) -> anyhow::Result<()> {
    let mut doc = json!({
        "mode": args.mode.name(),
        "rate_hz": args.rate,
        "samples": args.samples,
        "model": model,
        "pin": pin.map(|(c, s)| json!({"commander": c, "service": s})),
    });
    for (t, m) in results {
        doc[name(*t)] = transport_json(m);
    }
    if let [(_, iox), (_, uds)] = results
        && !iox.total.is_empty()
        && !uds.total.is_empty()
    {
        let mut ratio = json!({
            "min": uds.total.min() as f64 / iox.total.min().max(1) as f64,
            "max": uds.total.max() as f64 / iox.total.max().max(1) as f64,
        });
        for (k, q) in LEVELS {
            ratio[k] = json!(
                uds.total.value_at_quantile(q) as f64
                    / iox.total.value_at_quantile(q).max(1) as f64
            );
        }
        doc["ratio_uds_over_iceoryx2"] = ratio;
    }
    match args.format {
        Format::Json => println!("{}", serde_json::to_string_pretty(&doc)?),
        Format::Text => print_text(&doc, results),
    }
    Ok(())
}

fn row(label: &str, v: &Value) -> String {
    let keys = ["min", "p50", "p90", "p99", "p999", "max"];
    let cells: Vec<String> = keys
        .iter()
        .map(|k| format!("{:>9.2}", v[*k].as_f64().unwrap_or(f64::NAN)))
        .collect();
    format!("{label:<26}{}", cells.join(""))
}

fn print_text(doc: &Value, results: &[(Transport, Measured)]) {
    println!(
        "command → report latency, {} mode, {} Hz (0 = back to back), model {}, pin {}",
        doc["mode"].as_str().unwrap_or("?"),
        doc["rate_hz"],
        doc["model"].as_str().unwrap_or("?"),
        doc["pin"]
    );
    println!(
        "{:<26}{:>9}{:>9}{:>9}{:>9}{:>9}{:>9}   (µs)",
        "", "min", "p50", "p90", "p99", "p99.9", "max"
    );
    for (t, m) in results {
        let v = &doc[name(*t)];
        println!(
            "{}",
            row(
                &format!("{} ({}/{})", name(*t), m.received, m.sent),
                &v["latency_us"]
            )
        );
        for part in ["to_service", "compute", "back"] {
            println!("{}", row(&format!("  {part}"), &v["parts_us"][part]));
        }
        let pacing = &v["pacing"];
        for (class, label) in [("clean", "no stall"), ("after_stall", "after a stall")] {
            if pacing.is_object() {
                let c = &pacing[class];
                println!(
                    "{}",
                    row(&format!("  {label} ({})", c["samples"]), &c["latency_us"])
                );
            }
        }
    }
    if let Some(r) = doc.get("ratio_uds_over_iceoryx2") {
        let keys = ["min", "p50", "p90", "p99", "p999", "max"];
        let cells: Vec<String> = keys
            .iter()
            .map(|k| format!("{:>8.2}×", r[*k].as_f64().unwrap_or(f64::NAN)))
            .collect();
        println!("{:<26}{}", "uds / iceoryx2", cells.join(""));
    }
}
