//! One cycle of the disturbance service, free of IPC: offer it the commands and telemetry
//! that arrived, step it, read its outputs. Everything is preallocated; nothing here
//! allocates, locks or prints (proven by `tests/no_allocation.rs`).

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_msgs::codes::REJECTION_REASONS;
use edm_msgs::{
    CommandRejection, DisturbanceReport, EventCode, Health, JointCommand, MAX_JOINTS,
    ModelInfoResponse, OutputMode, SaturationWarning, Severity, WheelCommand, WheelTelemetry,
    encode_text,
};
use edm_wheels::Transition;
use nalgebra::Vector3;

use crate::config::ServiceConfig;
use crate::validation::{CommandValidator, JointBounds, record_rejection};
use crate::wheels::WheelState;
use edm_msgs::{EventQueue, Occurrence};

/// Saturation warnings buffered per cycle (every wheel × kind can change at most once).
pub const WARNING_CAPACITY: usize = edm_msgs::MAX_WHEELS * 4;

/// What a step produced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepOutcome {
    /// A new command was computed: the report is fresh.
    pub report_fresh: bool,
    pub mode: OutputMode,
}

/// The state of the service between cycles.
#[derive(Debug)]
pub struct DisturbanceCycle {
    model: Model,
    ws: Workspace,
    validator: CommandValidator,
    wheels: WheelState,
    /// The cluster's name (announced in model info).
    wheels_name: String,
    events: EventQueue,
    stale_timeout_ns: u64,
    /// The stale timeout also counts from the newest accepted command's stamp.
    stale_from_stamp: bool,
    started_ns: u64,
    /// Two command slots. The newest accepted command waits in one (`pending`) while the
    /// other may hold the command of the last successful computation (`last_computed`, for
    /// [`DisturbanceCycle::rehearse`]); a computation turns its slot into `last_computed`, so
    /// no command is copied on the command → report path but the one copy out of shared
    /// memory ([`JointCommand::copy_used_into`]: the entries in use only).
    commands: [JointCommand; 2],
    /// The slot of the newest accepted command not yet computed.
    pending: Option<usize>,
    /// The slot of the command of the last successful computation, while its results are
    /// the report's.
    last_computed: Option<usize>,
    /// `loop.keep_warm_us` (ns; 0: never), for [`DisturbanceCycle::keep_warm`].
    keep_warm_ns: u64,
    /// When the last rehearsal ran (`CLOCK_MONOTONIC`, ns).
    last_rehearsal_ns: Option<u64>,
    pending_telemetry: Option<WheelTelemetry>,
    last_accept_ns: Option<u64>,
    /// `stamp_ns` of the newest accepted command (`CLOCK_MONOTONIC`, ns).
    last_accept_stamp_ns: Option<u64>,
    last_step_ns: Option<u64>,
    stale: bool,
    last_compute_ok: bool,
    /// `τ_w,b` of the last computed command (N·m).
    feedforward_b: Vector3<f64>,
    report: DisturbanceReport,
    wheel_command: WheelCommand,
    warnings: [SaturationWarning; WARNING_CAPACITY],
    warning_count: usize,
    health: Health,
}

impl DisturbanceCycle {
    /// Builds the cycle for a model and a validated configuration; `now_ns` is the start.
    pub fn new(
        model: Model,
        config: &ServiceConfig,
        now_ns: u64,
    ) -> Result<DisturbanceCycle, CycleError> {
        if model.dof() > MAX_JOINTS {
            return Err(CycleError::TooManyJoints(model.dof()));
        }
        let ws = Workspace::new(&model);
        let bounds = JointBounds::new(&model, &config.limits);
        let mut health = Health::ZERO;
        health.pid = std::process::id();
        health.period_ns = match config.loop_settings.mode {
            crate::config::LoopMode::Timer => config.loop_settings.period_ns,
            _ => 0,
        };
        health.output_mode = OutputMode::SafeZero.code();
        let mut wheel_command = WheelCommand::ZERO;
        wheel_command.wheel_count = config.wheels.len() as u32;
        wheel_command.output_mode = OutputMode::SafeZero.code();
        Ok(DisturbanceCycle {
            ws,
            validator: CommandValidator::new(bounds),
            wheels: WheelState::new(
                config.wheels.clone(),
                &config.initial_momentum_nms,
                &config.saturation,
            ),
            wheels_name: config.wheels_name.clone(),
            events: EventQueue::new(
                edm_msgs::Source::Disturbance,
                config.loop_settings.event_min_interval_ns,
            ),
            stale_timeout_ns: config.loop_settings.stale_timeout_ns,
            stale_from_stamp: config.loop_settings.stale_from_stamp,
            started_ns: now_ns,
            commands: [JointCommand::ZERO; 2],
            pending: None,
            last_computed: None,
            keep_warm_ns: config.loop_settings.keep_warm_ns,
            last_rehearsal_ns: None,
            pending_telemetry: None,
            last_accept_ns: None,
            last_accept_stamp_ns: None,
            last_step_ns: None,
            stale: false,
            last_compute_ok: true,
            feedforward_b: Vector3::zeros(),
            report: DisturbanceReport::ZERO,
            wheel_command,
            warnings: [SaturationWarning::ZERO; WARNING_CAPACITY],
            warning_count: 0,
            health,
            model,
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Validates a command that arrived; the newest accepted one is computed at the next step.
    pub fn offer_command(&mut self, cmd: &JointCommand, now_ns: u64) {
        match self.validator.admit(cmd) {
            Ok(()) => {
                // Not the slot whose command a rehearsal re-runs.
                let slot = match self.last_computed {
                    Some(kept) => 1 - kept,
                    None => 0,
                };
                cmd.copy_used_into(&mut self.commands[slot]);
                self.pending = Some(slot);
                self.last_accept_ns = Some(now_ns);
                self.last_accept_stamp_ns = Some(cmd.stamp_ns);
                self.health.commands_accepted += 1;
            }
            Err(reason) => record_rejection(
                &mut self.health.rejected_by_reason,
                &mut self.events,
                now_ns,
                reason,
                cmd.sequence,
            ),
        }
    }

    /// Measured wheel state: at the next step the momentum estimates take it over (after the
    /// applied torque was integrated up to now, so the measurement is not added onto).
    pub fn offer_telemetry(&mut self, telemetry: &WheelTelemetry) {
        self.pending_telemetry = Some(*telemetry);
    }

    /// Runs one cycle at `now_ns`: [`DisturbanceCycle::step_report`], then
    /// [`DisturbanceCycle::step_wheels`] (what a loop that publishes the report between the
    /// two does, with the same result).
    pub fn step(&mut self, now_ns: u64) -> StepOutcome {
        let report_fresh = self.step_report(now_ns);
        let mode = self.step_wheels(now_ns);
        StepOutcome { report_fresh, mode }
    }

    /// The first half of a cycle at `now_ns`: the staleness of the commands and the
    /// computation of the newest accepted one. Returns true when the report is fresh — it
    /// depends on nothing [`DisturbanceCycle::step_wheels`] does, so a loop publishes it
    /// at once and reads the wheel telemetry only afterwards (off the command → report path).
    pub fn step_report(&mut self, now_ns: u64) -> bool {
        let age_ns = self.command_age_ns(now_ns);
        let stale_now = age_ns > self.stale_timeout_ns;
        if stale_now && !self.stale {
            self.stale = true;
            self.health.stale_events += 1;
            // The sequence is not forgotten: a commander that paused keeps its numbering
            // (only a commander that leaves or dies frees it, see reset_command_sequence).
            self.events.push(
                now_ns,
                Occurrence::new(EventCode::CommandsStale, Severity::Warning)
                    .sequence(self.report.command_sequence)
                    .value(age_ns as f64 * 1e-9),
            );
        }

        let mut report_fresh = false;
        if let Some(slot) = self.pending.take() {
            // A new command resumes only if it is itself fresh (by receipt and stamp).
            if self.stale && !stale_now {
                self.stale = false;
                self.events.push(
                    now_ns,
                    Occurrence::new(EventCode::CommandsResumed, Severity::Info)
                        .sequence(self.commands[slot].sequence),
                );
            }
            report_fresh = self.compute(slot, now_ns);
        }
        report_fresh
    }

    /// The second half of a cycle at `now_ns`, after [`DisturbanceCycle::step_report`]:
    /// integrates the wheel estimate up to now, takes over the telemetry offered since the
    /// last step, and commands the wheels (the feedforward torque, or the safe output when
    /// commands are stale or the computation failed). Returns the output mode.
    pub fn step_wheels(&mut self, now_ns: u64) -> OutputMode {
        self.warning_count = 0;
        if let Some(last) = self.last_step_ns {
            self.wheels
                .integrate(now_ns.saturating_sub(last) as f64 * 1e-9);
        }
        // Which telemetry this cycle used, so a replay offers exactly that one.
        self.wheel_command.telemetry_stamp_ns = 0;
        if let Some(t) = self.pending_telemetry.take() {
            self.wheels.follow(&t);
            self.wheel_command.telemetry_stamp_ns = t.stamp_ns;
        }
        self.last_step_ns = Some(now_ns);
        self.health.cycles += 1;
        // The feedforward torque holds between commands; the limits and the saturation
        // monitor see it every cycle at the present wheel speeds.
        let mode = if self.stale || self.last_accept_ns.is_none() || !self.last_compute_ok {
            OutputMode::SafeZero
        } else {
            OutputMode::Feedforward
        };
        let torque = match mode {
            OutputMode::Feedforward => self.feedforward_b,
            OutputMode::SafeZero => Vector3::zeros(),
        };
        self.command_wheels(&torque, now_ns);
        if self.stale {
            self.health.stale_cycles += 1;
        }
        self.finish_wheel_command(now_ns, mode);
        self.health.output_mode = mode.code();
        mode
    }

    /// How old the newest accepted command is at `now_ns` (ns): since its receipt (since the
    /// start before the first) and, with `stale_from_stamp`, since its own stamp, whichever
    /// is older. A stamp ahead of `now_ns` counts as age 0.
    fn command_age_ns(&self, now_ns: u64) -> u64 {
        let since_receipt = now_ns.saturating_sub(self.last_accept_ns.unwrap_or(self.started_ns));
        match self.last_accept_stamp_ns {
            Some(stamp) if self.stale_from_stamp => since_receipt.max(now_ns.saturating_sub(stamp)),
            _ => since_receipt,
        }
    }

    /// Kernel evaluation and the wheel command for the accepted command in `slot`. Returns
    /// false (and leaves the safe output) if the kernel fails or produces a non-finite number.
    fn compute(&mut self, slot: usize, now_ns: u64) -> bool {
        let t0 = edm_os::now_ns();
        let ok = self.evaluate_into_report(slot);
        self.last_compute_ok = ok;
        if !ok {
            self.last_computed = None;
            // Counted every time (the event below is rate-limited).
            self.health.commands_failed += 1;
            self.events.push_rate_limited(
                now_ns,
                Occurrence::new(EventCode::ComputeFailed, Severity::Warning)
                    .sequence(self.commands[slot].sequence),
            );
            return false;
        }
        self.report.compute_stamp_ns = edm_os::now_ns();
        self.report.compute_time_ns = self.report.compute_stamp_ns.saturating_sub(t0);
        self.feedforward_b = *self.ws.wheel_torque_b();
        let cmd = &self.commands[slot];
        self.wheel_command.command_sequence = cmd.sequence;
        self.wheel_command.command_stamp_ns = cmd.stamp_ns;
        self.last_computed = Some(slot);
        true
    }

    /// The kernel on the command in `slot`, its results into the report; false if the
    /// kernel failed or a result is not finite.
    fn evaluate_into_report(&mut self, slot: usize) -> bool {
        let cmd = &self.commands[slot];
        let state = JointState {
            q: cmd.q(),
            qd: cmd.qd(),
            qdd: cmd.qdd(),
        };
        let (sequence, stamp_ns) = (cmd.sequence, cmd.stamp_ns);
        evaluate(&self.model, &mut self.ws, state).is_ok() && self.fill_report(sequence, stamp_ns)
    }

    /// Runs the last successful computation again, on the same command, into the same
    /// workspace and report: the same operations on the same inputs, so every value they
    /// write is the one already there, bit for bit, and no output, counter or event changes.
    /// A busy-polling loop calls it when idle (`loop.keep_warm_us`), so that the code and data
    /// of the next real cycle are in the core's caches rather than evicted during the wait
    /// (BENCHMARKS.md §3b). Does nothing before the first computation or after a failed one.
    /// Allocation-free.
    pub fn rehearse(&mut self) {
        let Some(slot) = self.last_computed else {
            return;
        };
        // It succeeded on these inputs before, so it succeeds again with the same values.
        self.evaluate_into_report(slot);
    }

    /// What a polling loop calls when no command is there, at `now_ns`: rehearses
    /// ([`DisturbanceCycle::rehearse`]) once `loop.keep_warm_us` has passed since the last
    /// step and the last rehearsal, and says whether it did. Never with `keep_warm_us = 0`,
    /// nor before the first successful computation.
    pub fn keep_warm(&mut self, now_ns: u64) -> bool {
        let busy = self
            .last_step_ns
            .unwrap_or(self.started_ns)
            .max(self.last_rehearsal_ns.unwrap_or(0));
        if self.keep_warm_ns == 0
            || self.last_computed.is_none()
            || now_ns.saturating_sub(busy) <= self.keep_warm_ns
        {
            return false;
        }
        self.last_rehearsal_ns = Some(now_ns);
        self.rehearse();
        true
    }

    /// Copies the kernel's results into the report; false if any value is not finite (then
    /// nothing is published from it).
    fn fill_report(&mut self, command_sequence: u64, command_stamp_ns: u64) -> bool {
        let ws = &self.ws;
        let n = self.model.dof();
        let r = &mut self.report;
        r.command_sequence = command_sequence;
        r.command_stamp_ns = command_stamp_ns;
        r.dof = n as u32;
        r.rank = ws.rank() as u32;
        r.nullity = ws.nullity() as u32;
        r.output_mode = OutputMode::Feedforward.code();
        let z2 = ws.z2();
        for axis in 0..3 {
            for j in 0..n {
                r.z2[axis][j] = z2[(axis, j)];
            }
        }
        r.singular_values = [0.0; 3];
        r.singular_values[..ws.singular_values().len()].copy_from_slice(ws.singular_values());
        r.sigma_max = r.singular_values[0];
        let basis = ws.null_basis();
        for k in 0..ws.nullity() {
            for j in 0..n {
                r.null_basis[k][j] = basis[(j, k)];
            }
        }
        r.omega_b_rad_s = (*ws.omega_b()).into();
        r.wheel_momentum_b_nms = (*ws.wheel_momentum_b()).into();
        r.wheel_torque_b_nm = (*ws.wheel_torque_b()).into();
        // Only the entries written above: the rest stay as `DisturbanceReport::ZERO` left
        // them (the interface marks them invalid), and the full rows are 96 + 32·nullity
        // values where a 7-joint arm writes 21 + 7·nullity.
        let finite = r.z2.iter().all(|row| all_finite(&row[..n]))
            && all_finite(&r.singular_values)
            && r.null_basis[..ws.nullity()]
                .iter()
                .all(|row| all_finite(&row[..n]))
            && r.omega_b_rad_s
                .iter()
                .chain(&r.wheel_momentum_b_nms)
                .chain(&r.wheel_torque_b_nm)
                .all(|x| x.is_finite());
        if !finite {
            *r = DisturbanceReport::ZERO;
        }
        finite
    }

    fn command_wheels(&mut self, torque_b: &Vector3<f64>, now_ns: u64) {
        let warnings = &mut self.warnings;
        let count = &mut self.warning_count;
        self.wheels.command(torque_b, |t: Transition| {
            if *count < WARNING_CAPACITY {
                warnings[*count] = SaturationWarning {
                    stamp_ns: now_ns,
                    margin: t.margin,
                    time_to_saturation_s: t.time_to_saturation_s,
                    severity: t.to.code(),
                    kind: t.kind.code(),
                    wheel: t.wheel as u8,
                    reserved: [0; 5],
                };
                *count += 1;
            }
        });
    }

    fn finish_wheel_command(&mut self, now_ns: u64, mode: OutputMode) {
        let w = &mut self.wheel_command;
        let m = self.wheels.cluster().len();
        w.compute_stamp_ns = now_ns;
        w.cycle = self.health.cycles;
        w.output_mode = mode.code();
        w.torque_b_nm = (*self.wheels.torque_b()).into();
        w.commanded_nm[..m].copy_from_slice(self.wheels.commanded());
        w.applied_nm[..m].copy_from_slice(self.wheels.applied());
        for k in 0..m {
            w.limit_flags[k] = self.wheels.flags()[k].0;
            w.speed_rad_s[k] = self.wheels.speed(k);
        }
        w.momentum_nms[..m].copy_from_slice(self.wheels.momentum());
    }

    /// Events since the last [`DisturbanceCycle::clear_events`].
    pub fn events(&self) -> &[edm_msgs::Event] {
        self.events.pending()
    }
    pub fn clear_events(&mut self) {
        self.events.clear();
    }
    /// Queues an event from the loop (peer died, …).
    pub fn push_event(&mut self, now_ns: u64, o: Occurrence) {
        self.events.push(now_ns, o);
    }
    /// Queues a rate-limited event from the loop (slips, …).
    pub fn push_event_rate_limited(&mut self, now_ns: u64, o: Occurrence) {
        self.events.push_rate_limited(now_ns, o);
    }
    /// Saturation warnings raised by the last step.
    pub fn warnings(&self) -> &[SaturationWarning] {
        &self.warnings[..self.warning_count]
    }
    pub fn report(&self) -> &DisturbanceReport {
        &self.report
    }
    pub fn wheel_command(&self) -> &WheelCommand {
        &self.wheel_command
    }
    /// A commander went away (left or died): the next one may restart its sequence. The
    /// only reset: the sequence rule holds for a commander's whole life.
    pub fn reset_command_sequence(&mut self) {
        self.validator.reset_sequence();
    }

    /// Health counters the loop owns.
    pub fn note_timing(&mut self, exec_ns: u64, slips: u64) {
        self.health.last_exec_ns = exec_ns;
        self.health.max_exec_ns = self.health.max_exec_ns.max(exec_ns);
        self.health.cycle_slips += slips;
    }
    pub fn note_peers(&mut self, connected: usize, newly_seen: usize) {
        self.health.peers_connected = connected as u32;
        self.health.peers_seen += newly_seen as u32;
    }
    pub fn health(&mut self, now_ns: u64) -> &Health {
        self.health.stamp_ns = now_ns;
        &self.health
    }

    /// The model-info answer.
    pub fn model_info(&self) -> ModelInfoResponse {
        let mut info = ModelInfoResponse::ZERO;
        let b = self.validator.bounds();
        info.period_ns = self.health.period_ns;
        info.pid = std::process::id();
        info.dof = self.model.dof() as u32;
        info.wheel_count = self.wheels.cluster().len() as u32;
        info.wheel_cluster = encode_text(&self.wheels_name);
        for (k, w) in self.wheels.cluster().wheels().iter().enumerate() {
            info.wheel_names[k] = encode_text(&w.name);
            info.wheel_axis_b[k] = w.axis_b.into();
            info.wheel_rotor_inertia_kg_m2[k] = w.rotor_inertia;
            info.wheel_torque_max_nm[k] = w.torque_max;
            info.wheel_torque_min_nm[k] = w.torque_min;
            info.wheel_power_max_w[k] = w.power_max;
            info.wheel_speed_max_rad_s[k] = w.speed_max;
        }
        info.model_name = encode_text(self.model.name());
        for (j, name) in self.model.joint_names().enumerate() {
            info.joint_names[j] = encode_text(name);
            info.position_min[j] = b.position_min[j];
            info.position_max[j] = b.position_max[j];
            info.velocity_max[j] = b.velocity_max[j];
            info.acceleration_max[j] = b.acceleration_max[j];
        }
        info
    }
}

/// Why the cycle could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CycleError {
    #[error("the model has {0} joints; the messages carry at most {MAX_JOINTS}")]
    TooManyJoints(usize),
}

const _: () = assert!(REJECTION_REASONS == CommandRejection::ALL.len());

/// Every value finite; no early exit, so the check is a branch-free pass over `xs`.
fn all_finite(xs: &[f64]) -> bool {
    xs.iter().fold(true, |ok, x| ok & x.is_finite())
}
