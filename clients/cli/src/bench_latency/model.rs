//! The service's model, asked for over the `model_info` RPC, and the commands built for it.

use std::path::Path;
use std::time::Duration;

use edm_bus::Bus;
use edm_model::Model;
use edm_msgs::{JointCommand, ModelInfoRequest, ModelInfoResponse, decode_text};
use edm_os::now_ns;

use super::children::Service;

/// Commands the commander cycles through (a smooth sweep inside the joint limits).
const COMMANDS: usize = 1_000;

/// Asks the disturbance service on `prefix` for its model; waits up to 10 s for one to
/// answer (a service started by us: stops early, with its log, if it exits).
pub(crate) fn ask(
    bus: &Bus<'_>,
    prefix: &str,
    started: &mut Option<(Service, &Path)>,
) -> anyhow::Result<ModelInfoResponse> {
    let client = bus.model_info_client()?;
    let give_up = now_ns() + 10_000_000_000;
    loop {
        if client.server_count() > 0
            && let Ok(info) = client.call(ModelInfoRequest { reserved: 0 }, Duration::from_secs(2))
        {
            return Ok(info);
        }
        if let Some((service, log)) = started.as_mut()
            && let Some(status) = service.exited()
        {
            let text = std::fs::read_to_string(log).unwrap_or_default();
            anyhow::bail!("edm-disturbance exited ({status}) before answering: {text}");
        }
        anyhow::ensure!(
            now_ns() < give_up,
            "no disturbance service answers model_info on prefix {prefix:?} within 10 s \
             (start one, e.g. `edm-disturbance --prefix {prefix} --mode on-command`, or use \
             --transport both)"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The service's model name; an explicit `--model` must be the same model.
pub(crate) fn check(explicit: Option<&str>, info: &ModelInfoResponse) -> anyhow::Result<String> {
    let served = decode_text(&info.model_name);
    if let Some(spec) = explicit {
        let ours = crate::load_model(spec)?;
        anyhow::ensure!(
            ours.name() == served && ours.dof() == info.dof as usize,
            "--model {spec} is {} ({} joints) but the service runs {served} ({} joints): \
             drop --model to use the service's",
            ours.name(),
            ours.dof(),
            info.dof
        );
    }
    Ok(served)
}

fn sweep(dof: usize, lo: impl Fn(usize) -> f64, hi: impl Fn(usize) -> f64) -> Vec<JointCommand> {
    let zeros = vec![0.0; dof];
    (0..COMMANDS)
        .filter_map(|k| {
            let t = k as f64 * 1e-3;
            let q: Vec<f64> = (0..dof)
                .map(|j| {
                    let (a, b) = (lo(j), hi(j));
                    let v = 0.2 * (t + j as f64).sin();
                    if a <= b { v.clamp(a, b) } else { v }
                })
                .collect();
            JointCommand::new(0, 0, &q, &zeros, &zeros)
        })
        .collect()
}

/// Commands for the service's model, inside the limits it reported.
pub(crate) fn commands(info: &ModelInfoResponse) -> Vec<JointCommand> {
    let n = (info.dof as usize).min(info.position_min.len());
    sweep(n, |j| info.position_min[j], |j| info.position_max[j])
}

/// Commands for a model loaded here (the socket baseline): the limits the service's cycle
/// would report for it.
pub(crate) fn commands_for(model: Model) -> anyhow::Result<Vec<JointCommand>> {
    let config = edm_disturbance::ServiceConfig::builtin()?;
    let cycle = edm_disturbance::DisturbanceCycle::new(model, &config, now_ns())?;
    Ok(commands(&cycle.model_info()))
}
