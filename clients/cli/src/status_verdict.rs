//! `edm status`'s verdict: healthy, degraded or not answering, from what it observed (no
//! IPC here, so the rules are tested on their own).

use edm_msgs::{Health, LimitKind, OutputMode, SaturationWarning, Severity};

/// Exit code: the disturbance service answers and nothing below is wrong.
pub(crate) const EXIT_HEALTHY: u8 = 0;
/// Exit code: the service answers, but something is wrong (see [`Verdict::Degraded`]).
pub(crate) const EXIT_DEGRADED: u8 = 3;
/// Exit code: no health or no model information from the service within the timeout.
pub(crate) const EXIT_NOT_ANSWERING: u8 = 4;

/// What one look at the pipeline found.
#[derive(Debug, Clone, Default)]
pub(crate) struct Observation {
    /// The latest health sample, if any arrived.
    pub health: Option<Health>,
    /// Its age when judged (ns).
    pub health_age_ns: u64,
    /// Whether the model-information RPC answered.
    pub info_answered: bool,
    /// The service runs on another host and is seen through this domain's `edm-link`: its
    /// streams (health) cross, its model information (request-response) cannot, so a
    /// missing answer is expected, not a fault (docs/DEPLOYMENT.md).
    pub through_link: bool,
    /// The latest saturation warning per wheel and limit kind (cleared ones included).
    pub saturation: Vec<SaturationWarning>,
    /// Dead iceoryx2 nodes of the domain (`name pid N`), not yet cleaned up.
    pub dead_nodes: Vec<String>,
}

/// Thresholds of the verdict.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Thresholds {
    /// Health older than this means the service stopped publishing (ns).
    pub max_health_age_ns: u64,
    /// Cycle slips as a fraction of the cycles run, above which the service is degraded.
    pub max_slip_fraction: f64,
}

/// The verdict and its reasons (one line each).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Verdict {
    Healthy,
    Degraded(Vec<String>),
    NotAnswering(Vec<String>),
}

impl Verdict {
    /// The process exit code ([`EXIT_HEALTHY`], [`EXIT_DEGRADED`], [`EXIT_NOT_ANSWERING`]).
    pub(crate) fn exit_code(&self) -> u8 {
        match self {
            Verdict::Healthy => EXIT_HEALTHY,
            Verdict::Degraded(_) => EXIT_DEGRADED,
            Verdict::NotAnswering(_) => EXIT_NOT_ANSWERING,
        }
    }

    /// `healthy`, `degraded` or `not_answering`.
    pub(crate) fn name(&self) -> &'static str {
        match self {
            Verdict::Healthy => "healthy",
            Verdict::Degraded(_) => "degraded",
            Verdict::NotAnswering(_) => "not_answering",
        }
    }

    /// Why it is not healthy.
    pub(crate) fn reasons(&self) -> &[String] {
        match self {
            Verdict::Healthy => &[],
            Verdict::Degraded(r) | Verdict::NotAnswering(r) => r,
        }
    }
}

/// Judges one observation.
pub(crate) fn judge(o: &Observation, t: &Thresholds) -> Verdict {
    let mut missing = Vec::new();
    match &o.health {
        None => missing.push("no health from the disturbance service".to_owned()),
        Some(_) if o.health_age_ns > t.max_health_age_ns => missing.push(format!(
            "the last health is {:.3} s old",
            o.health_age_ns as f64 * 1e-9
        )),
        Some(_) => {}
    }
    if !o.info_answered && !o.through_link {
        missing.push("the model-information request was not answered".to_owned());
    }
    if !missing.is_empty() {
        return Verdict::NotAnswering(missing);
    }
    let mut wrong = Vec::new();
    if let Some(h) = &o.health {
        if h.output_mode == OutputMode::SafeZero.code() && h.peers_connected > 0 {
            wrong.push(format!(
                "commands are stale: {} commander(s) connected, output is the safe zero",
                h.peers_connected
            ));
        }
        let slips = h.cycle_slips as f64;
        if h.cycles > 0 && slips > t.max_slip_fraction * h.cycles as f64 {
            wrong.push(format!(
                "{} cycle slips in {} cycles (more than {} of them)",
                h.cycle_slips, h.cycles, t.max_slip_fraction
            ));
        }
    }
    for w in &o.saturation {
        if w.severity >= Severity::Warning.code() {
            let severity = Severity::from_code(w.severity).map_or("?", |s| s.name());
            let kind = LimitKind::from_code(w.kind).map_or("?", |k| k.name());
            wrong.push(format!(
                "wheel {} {kind}: {severity} (margin {:.3})",
                w.wheel, w.margin
            ));
        }
    }
    for d in &o.dead_nodes {
        wrong.push(format!("dead process not cleaned up: {d}"));
    }
    if wrong.is_empty() {
        Verdict::Healthy
    } else {
        Verdict::Degraded(wrong)
    }
}

/// Keeps the latest warning per (wheel, kind) in `latest`.
pub(crate) fn keep_latest(latest: &mut Vec<SaturationWarning>, w: &SaturationWarning) {
    match latest
        .iter_mut()
        .find(|l| l.wheel == w.wheel && l.kind == w.kind)
    {
        Some(l) if l.stamp_ns <= w.stamp_ns => *l = *w,
        Some(_) => {}
        None => latest.push(*w),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: Thresholds = Thresholds {
        max_health_age_ns: 1_000_000_000,
        max_slip_fraction: 0.01,
    };

    fn healthy() -> Observation {
        Observation {
            health: Some(Health {
                cycles: 1000,
                output_mode: OutputMode::Feedforward.code(),
                peers_connected: 1,
                ..Health::ZERO
            }),
            health_age_ns: 10_000_000,
            info_answered: true,
            ..Observation::default()
        }
    }

    fn warning(wheel: u8, severity: Severity, stamp_ns: u64) -> SaturationWarning {
        SaturationWarning {
            stamp_ns,
            wheel,
            severity: severity.code(),
            kind: LimitKind::Momentum.code(),
            ..SaturationWarning::ZERO
        }
    }

    #[test]
    fn each_rule_decides_alone() {
        assert_eq!(judge(&healthy(), &T), Verdict::Healthy);
        assert_eq!(judge(&healthy(), &T).exit_code(), 0);

        let silent = Observation::default();
        let v = judge(&silent, &T);
        assert_eq!((v.exit_code(), v.reasons().len()), (EXIT_NOT_ANSWERING, 2));

        let old = Observation {
            health_age_ns: 2_000_000_000,
            ..healthy()
        };
        assert_eq!(judge(&old, &T).exit_code(), EXIT_NOT_ANSWERING);

        let mut stale = healthy();
        if let Some(h) = &mut stale.health {
            h.output_mode = OutputMode::SafeZero.code();
        }
        assert_eq!(judge(&stale, &T).exit_code(), EXIT_DEGRADED);
        // The safe zero with nobody commanding is an idle pipeline, not a fault.
        if let Some(h) = &mut stale.health {
            h.peers_connected = 0;
        }
        assert_eq!(judge(&stale, &T), Verdict::Healthy);

        let mut slipping = healthy();
        if let Some(h) = &mut slipping.health {
            h.cycle_slips = 10; // exactly 1 %: not above
        }
        assert_eq!(judge(&slipping, &T), Verdict::Healthy);
        if let Some(h) = &mut slipping.health {
            h.cycle_slips = 11;
        }
        assert_eq!(judge(&slipping, &T).exit_code(), EXIT_DEGRADED);

        let dead = Observation {
            dead_nodes: vec!["edm-sim pid 7".into()],
            ..healthy()
        };
        assert_eq!(judge(&dead, &T).exit_code(), EXIT_DEGRADED);

        // Through a link the model information cannot answer (request-response does not
        // cross): health alone decides; without health it is still not answering.
        let unanswered = Observation {
            info_answered: false,
            ..healthy()
        };
        assert_eq!(judge(&unanswered, &T).exit_code(), EXIT_NOT_ANSWERING);
        let through_link = Observation {
            through_link: true,
            ..unanswered
        };
        assert_eq!(judge(&through_link, &T), Verdict::Healthy);
        let silent_link = Observation {
            through_link: true,
            ..Observation::default()
        };
        assert_eq!(judge(&silent_link, &T).exit_code(), EXIT_NOT_ANSWERING);
    }

    #[test]
    fn only_the_latest_saturation_warning_per_wheel_and_kind_counts() {
        let mut latest = Vec::new();
        keep_latest(&mut latest, &warning(0, Severity::Saturated, 10));
        keep_latest(&mut latest, &warning(1, Severity::Caution, 11));
        let mut o = Observation {
            saturation: latest.clone(),
            ..healthy()
        };
        let v = judge(&o, &T);
        assert_eq!((v.exit_code(), v.reasons().len()), (EXIT_DEGRADED, 1));
        assert!(
            v.reasons()[0].contains("wheel 0 momentum: saturated"),
            "{v:?}"
        );
        // Cleared later; an older sample arriving after does not bring it back.
        keep_latest(&mut latest, &warning(0, Severity::Info, 20));
        keep_latest(&mut latest, &warning(0, Severity::Warning, 15));
        assert_eq!(latest.len(), 2);
        o.saturation = latest;
        assert_eq!(judge(&o, &T), Verdict::Healthy);
    }
}
