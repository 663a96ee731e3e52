//! The simulator as the process sees it, free of IPC: offer it the joint and wheel commands
//! that arrived, step it, read the messages to publish. What the tests drive in-process.
//!
//! Everything is preallocated when the core is built; after the first accepted joint
//! command nothing here allocates (checked by `tests/no_allocation.rs`).

use edm_command::{CommandValidator, JointBounds, LimitSettings, record_rejection};
use edm_model::Model;
use edm_msgs::codes::REJECTION_REASONS;
use edm_msgs::{
    CommandRejection, EventCode, JointCommand, MAX_JOINTS, MAX_WHEELS, OutputMode, Severity,
    WheelCommand,
};
use edm_simulation::{ArmMode, Feedforward, SimConfig, SimError, Simulator};
use serde::Serialize;

use crate::events::{
    EventQueue, FAILED_JOINT_COMMAND, FAILED_WHEEL_COMMAND, Occurrence, STALE_JOINT_COMMANDS,
    STALE_WHEEL_COMMANDS,
};

/// Largest jump (rad or m) between the arm's present position and a new joint command that
/// a prescribed arm accepts; `edm_simulation::Simulator::set_joint_command` snaps the arm
/// onto the command within this tolerance. The process checks it itself *before* handing
/// the command over, so a refused command leaves the simulated motion untouched.
pub const SNAP_TOLERANCE: f64 = 1e-3;

/// Wheel commands remembered by sequence for lockstep matching.
const RING: usize = 64;

/// Why the core could not be built.
#[derive(Debug, thiserror::Error)]
pub enum CoreError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("the model has {0} joints; the messages carry at most {MAX_JOINTS}")]
    TooManyJoints(usize),
    #[error("the wheel cluster has {0} wheels; the messages carry at most {MAX_WHEELS}")]
    TooManyWheels(usize),
}

/// What a step uses when the wheel command it needs is missing (lockstep: not there within
/// the timeout; real time: none for the stale timeout; either: unusable).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeoutAction {
    /// Zero motor torque from outside (the service's own safe output).
    Zero,
    /// The previous step's wheel torque again.
    Hold,
}

impl TimeoutAction {
    pub fn name(self) -> &'static str {
        match self {
            TimeoutAction::Zero => "zero",
            TimeoutAction::Hold => "hold",
        }
    }
}

/// Options of the core.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreOptions {
    pub timeout_action: TimeoutAction,
    /// Rate limit of repeated events of one kind (ns).
    pub event_min_interval_ns: u64,
    /// The joint limits commands are checked against (as the disturbance service's
    /// `[limits]`; default: every check on, the model's limits).
    pub limits: LimitSettings,
}

impl Default for CoreOptions {
    fn default() -> Self {
        CoreOptions {
            timeout_action: TimeoutAction::Zero,
            event_min_interval_ns: 200_000_000,
            limits: LimitSettings::default(),
        }
    }
}

/// Why a joint command was not used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rejection {
    /// Failed the checks every process makes (`edm_command::CommandValidator`: joint count,
    /// finiteness, limits, sequence), or its extrapolation was not finite.
    Invalid(CommandRejection),
    /// A prescribed arm cannot jump: `joint` would move by `jump` (rad or m) at once.
    Discontinuous { joint: usize, jump: f64 },
    /// The simulator refused it (see the log).
    Refused,
}

/// Where a lockstep step's wheel torque came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WheelSource {
    /// The service's wheel command for this very joint command.
    Exact,
    /// A newer one: the service skipped this command (it computes only the newest queued).
    Newer,
    /// None (timeout, no service, or unusable): the [`TimeoutAction`] applied.
    Missing,
}

/// Whether the wheel command for a joint command is there yet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WheelAnswer {
    Exact,
    Newer,
    Pending,
}

/// Counters of one run (also in the `--stats-json` summary).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Counters {
    /// Simulator steps taken.
    pub steps: u64,
    pub commands_received: u64,
    pub commands_accepted: u64,
    /// Rejected joint commands by [`CommandRejection`] code (the same reasons as the
    /// service's `Health`; [`CommandRejection::Discontinuous`] is the simulator's own).
    pub rejected_by_reason: [u64; REJECTION_REASONS],
    /// Commands the simulator itself refused.
    pub commands_refused: u64,
    /// Lockstep steps that used the wheel command of their own joint command.
    pub wheel_exact: u64,
    /// Lockstep steps that used a newer wheel command (the service skipped theirs).
    pub wheel_newer: u64,
    /// Real-time steps that used the newest wheel command (fresh within the stale timeout).
    pub wheel_latest: u64,
    /// Steps that used the timeout action (no wheel command in time, no service, unusable).
    pub wheel_missing: u64,
    /// Wheel commands that were unusable (wrong wheel count, non-finite torque).
    pub wheel_unusable: u64,
    /// Real-time steps whose wheel command was the service's safe (zero) output.
    pub wheel_safe_zero: u64,
    /// Clip episodes of the simulated wheels' own limits.
    pub clip_episodes: u64,
    /// Times the arm was stopped and held because joint commands went stale (real time).
    pub arm_holds: u64,
}

impl Counters {
    pub fn rejected(&self) -> u64 {
        self.rejected_by_reason.iter().sum()
    }
}

/// A wheel command kept for lockstep matching.
#[derive(Debug, Clone, Copy)]
struct Slot {
    used: bool,
    command: WheelCommand,
}

/// The simulator between steps, with command checks, wheel-command matching and the
/// outgoing messages.
#[derive(Debug)]
pub struct SimCore {
    sim: Simulator,
    options: CoreOptions,
    dof: usize,
    wheel_count: usize,
    uses_wheel_commands: bool,
    prescribed: bool,
    validator: CommandValidator,
    /// The sequence of the last accepted command, kept across commander changes (for the
    /// state message).
    last_accepted_sequence: u64,
    /// Wheel commands by `command_sequence % RING` (lockstep), feedforward ones only.
    ring: Vec<Slot>,
    newest_feedforward: Option<u64>,
    /// The newest wheel command of any output mode and when it arrived (real time).
    latest: Option<(WheelCommand, u64)>,
    wheels_stale: bool,
    /// Per-wheel motor torque from outside for the next step (N·m).
    external: Vec<f64>,
    /// The last joint command's accepted (possibly extrapolated) values.
    cmd_q: Vec<f64>,
    cmd_qd: Vec<f64>,
    cmd_qdd: Vec<f64>,
    zeros: Vec<f64>,
    last_accept_ns: Option<u64>,
    holding: bool,
    clips_seen: usize,
    events: EventQueue,
    counters: Counters,
    state_msg: edm_msgs::SimState,
    telemetry_msg: edm_msgs::WheelTelemetry,
}

impl SimCore {
    /// Builds the simulator for `model` and `config` (arm at `q = 0` until the first joint
    /// command places it).
    pub fn new(
        model: Model,
        config: &SimConfig,
        options: CoreOptions,
    ) -> Result<SimCore, CoreError> {
        let dof = model.dof();
        if dof > MAX_JOINTS {
            return Err(CoreError::TooManyJoints(dof));
        }
        let validator = CommandValidator::new(JointBounds::new(&model, &options.limits));
        let sim = Simulator::new(model, config)?;
        let wheel_count = sim.state().wheel_speed_rad_s.len();
        if wheel_count > MAX_WHEELS {
            return Err(CoreError::TooManyWheels(wheel_count));
        }
        let uses_wheel_commands =
            sim.mode().has_wheels() && config.wheels.feedforward == Feedforward::External;
        let mut state_msg = edm_msgs::SimState::ZERO;
        state_msg.dof = dof as u32;
        state_msg.wheel_count = wheel_count as u32;
        let mut telemetry_msg = edm_msgs::WheelTelemetry::ZERO;
        telemetry_msg.wheel_count = wheel_count as u32;
        let mut core = SimCore {
            prescribed: sim.arm_mode() == ArmMode::Prescribed,
            sim,
            options,
            dof,
            wheel_count,
            uses_wheel_commands,
            validator,
            last_accepted_sequence: 0,
            ring: vec![
                Slot {
                    used: false,
                    command: WheelCommand::ZERO,
                };
                RING
            ],
            newest_feedforward: None,
            latest: None,
            wheels_stale: false,
            external: vec![0.0; wheel_count],
            cmd_q: vec![0.0; dof],
            cmd_qd: vec![0.0; dof],
            cmd_qdd: vec![0.0; dof],
            zeros: vec![0.0; dof],
            last_accept_ns: None,
            holding: false,
            clips_seen: 0,
            events: EventQueue::new(edm_msgs::Source::Simulator, options.event_min_interval_ns),
            counters: Counters::default(),
            state_msg,
            telemetry_msg,
        };
        core.fill_state(0, 0);
        Ok(core)
    }

    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }
    pub fn dof(&self) -> usize {
        self.dof
    }
    pub fn wheel_count(&self) -> usize {
        self.wheel_count
    }
    /// True when the wheels take their feedforward from the service's wheel commands
    /// (`wheels` or `wheels+jets` mode with `wheels.feedforward = "external"`); only then does
    /// lockstep wait for them.
    pub fn uses_wheel_commands(&self) -> bool {
        self.uses_wheel_commands
    }
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    /// When the last joint command was accepted (ns, `CLOCK_MONOTONIC`), if any.
    pub fn last_accept_ns(&self) -> Option<u64> {
        self.last_accept_ns
    }
    /// True while the arm is held because joint commands went stale.
    pub fn holding(&self) -> bool {
        self.holding
    }
    /// The sequence of the last accepted joint command.
    pub fn last_sequence(&self) -> Option<u64> {
        self.validator.last_sequence()
    }

    /// Checks a joint command — the checks every process makes (`edm-command`), then the
    /// simulator's own — and hands it to the simulator. `extrapolate_s` (s) moves it
    /// along its own constant-acceleration motion first (`q + q̇ s + ½ q̈ s²`): real time uses
    /// it to bring a command stamped at the commander's time to the simulation's present;
    /// lockstep passes 0. A prescribed arm accepts only commands within [`SNAP_TOLERANCE`]
    /// of its present position once it has stepped. Rejections are counted and reported as
    /// (rate-limited) events.
    pub fn offer_joint_command(
        &mut self,
        cmd: &JointCommand,
        now_ns: u64,
        extrapolate_s: f64,
    ) -> Result<(), Rejection> {
        self.counters.commands_received += 1;
        let outcome = self.check_and_apply(cmd, extrapolate_s);
        match outcome {
            Ok(()) => {
                self.counters.commands_accepted += 1;
                self.validator.accept(cmd);
                self.last_accepted_sequence = cmd.sequence;
                self.last_accept_ns = Some(now_ns);
                if self.holding {
                    self.holding = false;
                    self.events.push(
                        now_ns,
                        Occurrence::new(EventCode::CommandsResumed, Severity::Info)
                            .detail(STALE_JOINT_COMMANDS)
                            .sequence(cmd.sequence),
                    );
                }
            }
            Err(Rejection::Invalid(reason)) => self.reject(now_ns, reason, cmd.sequence),
            Err(Rejection::Discontinuous { .. }) => {
                self.reject(now_ns, CommandRejection::Discontinuous, cmd.sequence)
            }
            Err(Rejection::Refused) => {
                self.counters.commands_refused += 1;
                self.events.push_rate_limited(
                    now_ns,
                    Occurrence::new(EventCode::ComputeFailed, Severity::Warning)
                        .detail(FAILED_JOINT_COMMAND)
                        .sequence(cmd.sequence),
                );
            }
        }
        outcome
    }

    /// The one rejection path (`edm_command::record_rejection`): counter, then event.
    fn reject(&mut self, now_ns: u64, reason: CommandRejection, sequence: u64) {
        let counts = &mut self.counters.rejected_by_reason;
        record_rejection(counts, &mut self.events, now_ns, reason, sequence);
    }

    fn check_and_apply(&mut self, cmd: &JointCommand, s: f64) -> Result<(), Rejection> {
        self.validator.check(cmd).map_err(Rejection::Invalid)?;
        let (q, qd, qdd) = (cmd.q(), cmd.qd(), cmd.qdd());
        let s = if s.is_finite() { s } else { 0.0 };
        for j in 0..self.dof {
            self.cmd_q[j] = q[j] + qd[j] * s + 0.5 * qdd[j] * s * s;
            self.cmd_qd[j] = qd[j] + qdd[j] * s;
            self.cmd_qdd[j] = qdd[j];
        }
        if !self.cmd_q.iter().chain(&self.cmd_qd).all(|v| v.is_finite()) {
            return Err(Rejection::Invalid(CommandRejection::NonFinite));
        }
        if self.prescribed && self.sim.steps() > 0 {
            let present = &self.sim.state().q;
            for j in 0..self.dof {
                let jump = (self.cmd_q[j] - present[j]).abs();
                if jump > SNAP_TOLERANCE {
                    return Err(Rejection::Discontinuous { joint: j, jump });
                }
            }
        }
        self.sim
            .set_joint_command(edm_simulation::JointCommand {
                q: &self.cmd_q,
                qd: &self.cmd_qd,
                qdd: &self.cmd_qdd,
            })
            .map_err(|_| Rejection::Refused)
    }

    /// A new commander may start its sequence again (the previous one left or died); the
    /// wheel commands remembered for the old sequence are forgotten.
    pub fn reset_sequence(&mut self) {
        self.validator.reset_sequence();
        for slot in &mut self.ring {
            slot.used = false;
        }
        self.newest_feedforward = None;
    }

    /// Stops the arm where it is (`q̇ = q̈ = 0`): joint commands went stale in real time.
    /// Reported once per stale period.
    pub fn hold_arm(&mut self, now_ns: u64) -> Result<(), SimError> {
        if self.holding {
            return Ok(());
        }
        self.cmd_q.copy_from_slice(&self.sim.state().q);
        self.sim.set_joint_command(edm_simulation::JointCommand {
            q: &self.cmd_q,
            qd: &self.zeros,
            qdd: &self.zeros,
        })?;
        self.holding = true;
        self.counters.arm_holds += 1;
        let since = self
            .last_accept_ns
            .map_or(0.0, |t| now_ns.saturating_sub(t) as f64 * 1e-9);
        self.events.push(
            now_ns,
            Occurrence::new(EventCode::CommandsStale, Severity::Warning)
                .detail(STALE_JOINT_COMMANDS)
                .sequence(self.last_sequence().unwrap_or(0))
                .value(since),
        );
        Ok(())
    }

    /// A wheel command that arrived: remembered as the latest (real time) and, if it is a
    /// feedforward output, by its command sequence (lockstep).
    pub fn offer_wheel_command(&mut self, wc: &WheelCommand, now_ns: u64) {
        self.latest = Some((*wc, now_ns));
        if wc.output_mode != OutputMode::Feedforward.code() {
            return;
        }
        let seq = wc.command_sequence;
        self.ring[(seq % RING as u64) as usize] = Slot {
            used: true,
            command: *wc,
        };
        if self.newest_feedforward.is_none_or(|n| seq > n) {
            self.newest_feedforward = Some(seq);
        }
    }

    fn slot(&self, sequence: u64) -> Option<&WheelCommand> {
        let slot = &self.ring[(sequence % RING as u64) as usize];
        (slot.used && slot.command.command_sequence == sequence).then_some(&slot.command)
    }

    /// Lockstep: is the wheel command for joint command `sequence` there? `Newer` when only
    /// a later one is: the service computes commands in order, so this one will not come.
    pub fn wheel_answer(&self, sequence: u64) -> WheelAnswer {
        if self.slot(sequence).is_some() {
            WheelAnswer::Exact
        } else if self.newest_feedforward.is_some_and(|n| n > sequence) {
            WheelAnswer::Newer
        } else {
            WheelAnswer::Pending
        }
    }

    /// Lockstep: sets the next step's wheel torque from the wheel command for joint command
    /// `sequence` (or the newest after it); if there is none — `waited_s` passed, or no
    /// service publishes wheel commands — applies the [`TimeoutAction`] and reports it.
    pub fn use_wheel_answer(&mut self, sequence: u64, now_ns: u64, waited_s: f64) -> WheelSource {
        if !self.uses_wheel_commands {
            return WheelSource::Missing;
        }
        let (found, source) = match self.wheel_answer(sequence) {
            WheelAnswer::Exact => (self.slot(sequence).copied(), WheelSource::Exact),
            WheelAnswer::Newer => (
                self.newest_feedforward.and_then(|n| self.slot(n).copied()),
                WheelSource::Newer,
            ),
            WheelAnswer::Pending => (None, WheelSource::Missing),
        };
        if let Some(wc) = found
            && self.take_torque(&wc, now_ns)
        {
            match source {
                WheelSource::Exact => self.counters.wheel_exact += 1,
                _ => self.counters.wheel_newer += 1,
            }
            return source;
        }
        self.missing_wheel_command(now_ns, sequence, waited_s);
        WheelSource::Missing
    }

    /// Real time: sets the next step's wheel torque from the newest wheel command, unless
    /// none arrived within `stale_ns` (then the [`TimeoutAction`], reported once per stale
    /// period).
    pub fn use_latest_wheel_command(&mut self, now_ns: u64, stale_ns: u64) {
        if !self.uses_wheel_commands {
            return;
        }
        let fresh = self
            .latest
            .filter(|(_, at)| now_ns.saturating_sub(*at) <= stale_ns)
            .map(|(wc, _)| wc);
        if let Some(wc) = fresh
            && self.take_torque(&wc, now_ns)
        {
            self.counters.wheel_latest += 1;
            if wc.output_mode != OutputMode::Feedforward.code() {
                self.counters.wheel_safe_zero += 1;
            }
            if self.wheels_stale {
                self.wheels_stale = false;
                self.events.push(
                    now_ns,
                    Occurrence::new(EventCode::CommandsResumed, Severity::Info)
                        .detail(STALE_WHEEL_COMMANDS)
                        .sequence(wc.command_sequence),
                );
            }
            return;
        }
        self.counters.wheel_missing += 1;
        self.apply_timeout_action();
        if !self.wheels_stale {
            self.wheels_stale = true;
            let age = self
                .latest
                .map_or(0.0, |(_, at)| now_ns.saturating_sub(at) as f64 * 1e-9);
            self.events.push(
                now_ns,
                Occurrence::new(EventCode::CommandsStale, Severity::Warning)
                    .detail(STALE_WHEEL_COMMANDS)
                    .value(age),
            );
        }
    }

    /// Copies the applied torques of `wc` if usable; reports it otherwise.
    fn take_torque(&mut self, wc: &WheelCommand, now_ns: u64) -> bool {
        let applied = wc.applied();
        let usable =
            wc.wheel_count as usize == self.wheel_count && applied.iter().all(|v| v.is_finite());
        if usable {
            self.external.copy_from_slice(applied);
        } else {
            self.counters.wheel_unusable += 1;
            self.events.push_rate_limited(
                now_ns,
                Occurrence::new(EventCode::ComputeFailed, Severity::Warning)
                    .detail(FAILED_WHEEL_COMMAND)
                    .sequence(wc.command_sequence),
            );
        }
        usable
    }

    fn missing_wheel_command(&mut self, now_ns: u64, sequence: u64, waited_s: f64) {
        self.counters.wheel_missing += 1;
        self.apply_timeout_action();
        self.events.push_rate_limited(
            now_ns,
            Occurrence::new(EventCode::CommandsStale, Severity::Warning)
                .detail(STALE_WHEEL_COMMANDS)
                .sequence(sequence)
                .value(waited_s),
        );
    }

    fn apply_timeout_action(&mut self) {
        if self.options.timeout_action == TimeoutAction::Zero {
            self.external.fill(0.0);
        }
    }

    /// One simulator step with the wheel torque set by the last `use_*` call.
    pub fn step(&mut self, now_ns: u64) -> Result<(), SimError> {
        if self.uses_wheel_commands {
            self.sim.set_wheel_torque_command(&self.external)?;
        }
        self.sim.step()?;
        self.counters.steps += 1;
        let episodes = self.sim.clip_episodes();
        if episodes.len() > self.clips_seen {
            let newest = episodes[episodes.len() - 1];
            self.counters.clip_episodes += (episodes.len() - self.clips_seen) as u64;
            self.clips_seen = episodes.len();
            self.events.push_rate_limited(
                now_ns,
                Occurrence::new(EventCode::WheelClipped, Severity::Caution)
                    .detail(newest.wheel as u8)
                    .sequence(self.last_sequence().unwrap_or(0)),
            );
        }
        Ok(())
    }

    /// The state message after the last step; `lag_ns` as measured by the loop (0 in
    /// lockstep).
    pub fn state_message(&mut self, stamp_ns: u64, lag_ns: i64) -> &edm_msgs::SimState {
        self.fill_state(stamp_ns, lag_ns);
        &self.state_msg
    }

    fn fill_state(&mut self, stamp_ns: u64, lag_ns: i64) {
        let s = self.sim.state();
        let m = &mut self.state_msg;
        let (n, w) = (self.dof, self.wheel_count);
        m.stamp_ns = stamp_ns;
        m.step = self.sim.steps();
        m.commands_accepted = self.counters.commands_accepted;
        m.command_sequence = self.last_accepted_sequence;
        m.sim_time_s = s.time_s;
        m.lag_ns = lag_ns;
        m.attitude_wxyz = s.attitude_wxyz;
        m.position_n_m = s.position_n_m;
        m.velocity_b_m_s = s.velocity_b_m_s;
        m.omega_b_rad_s = s.angular_velocity_b_rad_s;
        m.q[..n].copy_from_slice(&s.q);
        m.qd[..n].copy_from_slice(&s.qd);
        m.wheel_speed_rad_s[..w].copy_from_slice(&s.wheel_speed_rad_s);
        m.wheel_momentum_nms[..w].copy_from_slice(&s.wheel_momentum_n_m_s);
        m.fuel_rotational_kg = s.fuel.rotational_kg;
        m.fuel_translational_kg = s.fuel.translational_kg;
        m.linear_momentum_n = s.linear_momentum_n;
        m.angular_momentum_n = s.angular_momentum_n;
        m.kinetic_energy_j = s.kinetic_energy_j;
    }

    /// The wheel telemetry after the last step: rotor speeds (rad/s, relative to the
    /// spacecraft) and momenta `J Ω` (N·m·s) at the end of the step.
    pub fn telemetry_message(&mut self, stamp_ns: u64) -> &edm_msgs::WheelTelemetry {
        let s = self.sim.state();
        let t = &mut self.telemetry_msg;
        let w = self.wheel_count;
        t.stamp_ns = stamp_ns;
        t.speed_rad_s[..w].copy_from_slice(&s.wheel_speed_rad_s);
        t.momentum_nms[..w].copy_from_slice(&s.wheel_momentum_n_m_s);
        &self.telemetry_msg
    }

    /// Events since the last [`SimCore::clear_events`].
    pub fn events(&self) -> &[edm_msgs::Event] {
        self.events.pending()
    }
    pub fn clear_events(&mut self) {
        self.events.clear();
    }
    pub fn dropped_events(&self) -> u64 {
        self.events.dropped()
    }
    pub fn push_event(&mut self, now_ns: u64, o: Occurrence) {
        self.events.push(now_ns, o);
    }
    pub fn push_event_rate_limited(&mut self, now_ns: u64, o: Occurrence) {
        self.events.push_rate_limited(now_ns, o);
    }
}
