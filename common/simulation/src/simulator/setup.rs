//! Building a [`Simulator`]: the configuration's checks, the wheel and jet controllers,
//! the initial state vector, and the gains and references set whenever the arm is (re)placed.

use edm_dynamics::{JointState, evaluate};
use edm_wheels::{Thresholds, WheelCluster, WheelPipeline};
use nalgebra::{Matrix3, Vector3};

use super::{Simulator, quat_of};
use crate::config::{ControlMode, SimConfig};
use crate::control::jets::JetController;
use crate::control::wheels::WheelController;
use crate::error::SimError;
use crate::plant::{Layout, Rotors};
use crate::state::Metrics;

fn check(key: &'static str, value: f64, ok: bool, rule: &'static str) -> Result<(), SimError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SimError::BadValue { key, rule, value })
    }
}

pub(super) fn positive(key: &'static str, v: f64) -> Result<(), SimError> {
    check(key, v, v > 0.0, "positive and finite")
}

fn non_negative(key: &'static str, v: f64) -> Result<(), SimError> {
    check(key, v, v >= 0.0, "non-negative and finite")
}

/// Every number of the configuration the simulator relies on, checked once.
pub(super) fn validate(c: &SimConfig) -> Result<(), SimError> {
    positive("integrator.step_s", c.integrator.step_s)?;
    positive("integrator.substeps", f64::from(c.integrator.substeps))?;
    non_negative(
        "arm.tracking_bandwidth_rad_s",
        c.arm.tracking_bandwidth_rad_s,
    )?;
    non_negative("arm.tracking_damping_ratio", c.arm.tracking_damping_ratio)?;
    non_negative(
        "wheels.attitude_bandwidth_rad_s",
        c.wheels.attitude_bandwidth_rad_s,
    )?;
    non_negative(
        "wheels.attitude_damping_ratio",
        c.wheels.attitude_damping_ratio,
    )?;
    let j = &c.jets;
    positive("jets.isp_s", j.isp_s)?;
    positive("jets.moment_arm_m", j.moment_arm_m)?;
    positive("jets.force_max_n", j.force_max_n)?;
    positive("jets.torque_max_nm", j.torque_max_nm)?;
    non_negative("jets.min_impulse_n_s", j.min_impulse_n_s)?;
    non_negative("jets.attitude_bandwidth_rad_s", j.attitude_bandwidth_rad_s)?;
    non_negative("jets.attitude_damping_ratio", j.attitude_damping_ratio)?;
    non_negative("jets.position_bandwidth_rad_s", j.position_bandwidth_rad_s)?;
    non_negative("jets.position_damping_ratio", j.position_damping_ratio)?;
    non_negative("jets.attitude_deadband_rad", j.attitude_deadband_rad)?;
    non_negative(
        "jets.backup_attitude_deadband_rad",
        j.backup_attitude_deadband_rad,
    )?;
    let i = &c.initial;
    for (key, values) in [
        ("initial.attitude_wxyz", &i.attitude_wxyz[..]),
        ("initial.position_n_m", &i.position_n_m[..]),
        ("initial.velocity_b_m_s", &i.velocity_b_m_s[..]),
        (
            "initial.angular_velocity_b_rad_s",
            &i.angular_velocity_b_rad_s[..],
        ),
    ] {
        for v in values {
            check(key, *v, true, "finite")?;
        }
    }
    let qn: f64 = i.attitude_wxyz.iter().map(|v| v * v).sum::<f64>().sqrt();
    positive("initial.attitude_wxyz (norm)", qn)?;
    Ok(())
}

/// The wheel controller and rotors of a mode with wheels (none otherwise), the cluster
/// validated, and the initial rotor speeds' count checked.
pub(super) fn wheels(config: &SimConfig) -> Result<(Option<WheelController>, Rotors), SimError> {
    if !config.control.mode.has_wheels() {
        return Ok((None, Rotors::none()));
    }
    let cluster = WheelCluster::new(&config.wheel_cluster_config()?)?;
    let rotors = Rotors::new(
        cluster.wheels().iter().map(|w| w.axis_b).collect(),
        cluster.wheels().iter().map(|w| w.rotor_inertia).collect(),
    );
    let w = &config.wheels;
    if !w.initial_speeds_rad_s.is_empty() && w.initial_speeds_rad_s.len() != rotors.len() {
        return Err(SimError::WrongLength {
            what: "wheels.initial_speeds_rad_s",
            expected: rotors.len(),
            got: w.initial_speeds_rad_s.len(),
        });
    }
    let thresholds = Thresholds {
        caution: w.monitor_caution_fraction,
        warning: w.monitor_warning_fraction,
        saturated: w.monitor_saturated_fraction,
        hysteresis: w.monitor_hysteresis_fraction,
    };
    let ctl = WheelController::new(
        WheelPipeline::new(cluster, thresholds),
        Matrix3::zeros(),
        Matrix3::zeros(),
        w.attitude_feedback,
    );
    Ok((Some(ctl), rotors))
}

/// The jet controller of a mode with jets (gains set when the arm is placed).
pub(super) fn jets(config: &SimConfig) -> Option<JetController> {
    let mode = config.control.mode;
    mode.has_jets().then(|| {
        let j = &config.jets;
        JetController {
            kp_att: Matrix3::zeros(),
            kd_att: Matrix3::zeros(),
            kp_pos: 0.0,
            kd_pos: 0.0,
            force_max: j.force_max_n,
            torque_max: j.torque_max_nm,
            min_impulse: j.min_impulse_n_s,
            moment_arm: j.moment_arm_m,
            isp: j.isp_s,
            deadband: if mode == ControlMode::WheelsJets {
                j.backup_attitude_deadband_rad
            } else {
                j.attitude_deadband_rad
            },
        }
    })
}

/// The state vector at the start: `config.initial` (attitude normalised), the arm at
/// `q = 0`, the rotors at their initial speeds (rad/s).
pub(super) fn initial_state(config: &SimConfig, layout: Layout) -> Result<Vec<f64>, SimError> {
    let mut x = vec![0.0; layout.len()];
    let i = &config.initial;
    let qn: f64 = i.attitude_wxyz.iter().map(|v| v * v).sum::<f64>().sqrt();
    for c in 0..4 {
        x[Layout::QUAT + c] = i.attitude_wxyz[c] / qn;
    }
    x[Layout::POS..Layout::POS + 3].copy_from_slice(&i.position_n_m);
    x[Layout::VEL..Layout::VEL + 3].copy_from_slice(&i.velocity_b_m_s);
    x[Layout::OMEGA..Layout::OMEGA + 3].copy_from_slice(&i.angular_velocity_b_rad_s);
    let speeds0 = &config.wheels.initial_speeds_rad_s;
    if config.control.mode.has_wheels() && !speeds0.is_empty() {
        if let Some(k) = speeds0.iter().position(|v| !v.is_finite()) {
            return Err(SimError::NonFinite {
                what: "wheels.initial_speeds_rad_s",
                index: k,
            });
        }
        x[layout.speeds()..layout.speeds() + layout.m].copy_from_slice(speeds0);
    }
    Ok(x)
}

impl Simulator {
    /// Gains from the configuration at the present `q`, the references, the initial
    /// momentum; called before the first step whenever the arm is (re)placed.
    pub(super) fn initialise(&mut self) -> Result<(), SimError> {
        let l = self.plant.layout;
        let n = l.n;
        self.cmd_q
            .copy_from_slice(&self.x[Layout::Q..Layout::Q + n]);
        self.cmd_qd.fill(0.0);
        self.cmd_qdd.fill(0.0);
        evaluate(
            &self.model,
            &mut self.ff_ws,
            JointState {
                q: &self.cmd_q,
                qd: &self.cmd_qd,
                qdd: &self.cmd_qdd,
            },
        )?;
        let s0 = *self.ff_ws.system_inertia_com_b();
        let mass = self.ff_ws.total_mass();
        if let Some(w) = &mut self.wheels {
            let (wn, z) = (
                self.config.wheels.attitude_bandwidth_rad_s,
                self.config.wheels.attitude_damping_ratio,
            );
            w.kp = s0 * (wn * wn);
            w.kd = s0 * (2.0 * z * wn);
        }
        if let Some(j) = &mut self.jets {
            let c = &self.config.jets;
            let (wn, z) = (c.attitude_bandwidth_rad_s, c.attitude_damping_ratio);
            j.kp_att = s0 * (wn * wn);
            j.kd_att = s0 * (2.0 * z * wn);
            let (wn, z) = (c.position_bandwidth_rad_s, c.position_damping_ratio);
            j.kp_pos = mass * wn * wn;
            j.kd_pos = mass * 2.0 * z * wn;
        }
        let rot = quat_of(&self.x).to_rotation_matrix();
        self.centroid_ref_n = self.position_n() + rot * self.spacecraft_com_b;
        self.evaluate_end(self.time())?;
        self.p0 = Vector3::from(self.state.linear_momentum_n);
        self.l0 = Vector3::from(self.state.angular_momentum_n);
        self.metrics = Metrics::default();
        self.record_metrics();
        Ok(())
    }
}
