//! One wheel cluster per pipeline: the simulator's wheels must be the disturbance service's.
//!
//! The service announces its cluster in model info (`ModelInfoResponse::wheel_*`: name,
//! and per wheel the spin axis, rotor inertia and limits). With `--feedforward external` the
//! simulator applies the service's wheel commands, one value per wheel of the *service's*
//! cluster, so:
//! - without a cluster of its own choosing, `edm-sim` takes the service's ([`from_info`]);
//! - with one (`--wheels`, or `wheels.cluster` / `[[wheels.wheel]]` in its config), the two
//!   are compared ([`check`]) and a difference is an error naming both clusters.

use edm_msgs::{MAX_WHEELS, ModelInfoResponse, decode_text};
use edm_simulation::SimConfig;
use edm_wheels::WheelClusterConfig;
use edm_wheels::cluster::WheelConfig;

/// Relative tolerance of the comparison (the service's axes were normalised from the same
/// file text, so equal clusters agree to a few ulps).
const TOLERANCE: f64 = 1e-9;

/// Why the service's cluster cannot be used or is not the simulator's.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WheelsError {
    #[error(
        "the disturbance service announces {0} wheels in model info; between 1 and {MAX_WHEELS} \
         are possible"
    )]
    Count(u32),
    #[error(
        "edm-sim's wheel cluster '{ours}' ({ours_count} wheels) is not the disturbance \
         service's '{theirs}' ({theirs_count} wheels): {difference}. Give both processes the \
         same cluster (edm-sim without --wheels takes the service's)"
    )]
    Mismatch {
        ours: String,
        ours_count: usize,
        theirs: String,
        theirs_count: usize,
        difference: String,
    },
}

/// The service's cluster name and wheels, as a simulator config takes them.
pub fn from_info(info: &ModelInfoResponse) -> Result<(String, WheelClusterConfig), WheelsError> {
    let m = info.wheel_count as usize;
    if m == 0 || m > MAX_WHEELS {
        return Err(WheelsError::Count(info.wheel_count));
    }
    let wheels = (0..m)
        .map(|k| WheelConfig {
            name: decode_text(&info.wheel_names[k]),
            axis_b: info.wheel_axis_b[k],
            rotor_inertia_kg_m2: info.wheel_rotor_inertia_kg_m2[k],
            torque_max_nm: info.wheel_torque_max_nm[k],
            torque_min_nm: info.wheel_torque_min_nm[k],
            power_max_w: info.wheel_power_max_w[k],
            speed_max_rad_s: info.wheel_speed_max_rad_s[k],
        })
        .collect();
    Ok((info.wheel_cluster(), WheelClusterConfig { wheels }))
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 0.0 { v.map(|x| x / n) } else { v }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TOLERANCE * a.abs().max(b.abs()).max(1.0)
}

/// The first difference between two clusters (axes compared as unit vectors), if any.
fn difference(ours: &WheelClusterConfig, theirs: &WheelClusterConfig) -> Option<String> {
    if ours.wheels.len() != theirs.wheels.len() {
        return Some(format!(
            "{} wheels against {}",
            ours.wheels.len(),
            theirs.wheels.len()
        ));
    }
    for (k, (a, b)) in ours.wheels.iter().zip(&theirs.wheels).enumerate() {
        let (ua, ub) = (unit(a.axis_b), unit(b.axis_b));
        if !(0..3).all(|i| close(ua[i], ub[i])) {
            return Some(format!(
                "wheel {k} ('{}') spins about {ua:?} here and about {ub:?} in the service",
                a.name
            ));
        }
        for (what, x, y) in [
            (
                "rotor_inertia_kg_m2",
                a.rotor_inertia_kg_m2,
                b.rotor_inertia_kg_m2,
            ),
            ("torque_max_nm", a.torque_max_nm, b.torque_max_nm),
            ("torque_min_nm", a.torque_min_nm, b.torque_min_nm),
            ("power_max_w", a.power_max_w, b.power_max_w),
            ("speed_max_rad_s", a.speed_max_rad_s, b.speed_max_rad_s),
        ] {
            if !close(x, y) {
                return Some(format!(
                    "wheel {k} ('{}') has {what} {x} here and {y} in the service",
                    a.name
                ));
            }
        }
    }
    None
}

/// Checks the simulator's cluster (`ours`, named `ours_name`) against the service's.
pub fn check(
    ours_name: &str,
    ours: &WheelClusterConfig,
    info: &ModelInfoResponse,
) -> Result<(), WheelsError> {
    let (theirs_name, theirs) = from_info(info)?;
    match difference(ours, &theirs) {
        None => Ok(()),
        Some(difference) => Err(WheelsError::Mismatch {
            ours: ours_name.to_owned(),
            ours_count: ours.wheels.len(),
            theirs: theirs_name,
            theirs_count: theirs.wheels.len(),
            difference,
        }),
    }
}

/// The name a simulator config gives its cluster (for messages).
pub fn config_cluster_name(config: &SimConfig) -> String {
    if config.wheels.wheel.is_some() {
        "inline".into()
    } else {
        config
            .wheels
            .cluster
            .clone()
            .unwrap_or_else(|| "three_orthogonal".into())
    }
}

/// Makes `config` use the service's wheels (inline tables replace the named cluster).
pub fn adopt(config: &mut SimConfig, wheels: WheelClusterConfig) {
    config.wheels.cluster = None;
    config.wheels.wheel = Some(wheels.wheels);
}

#[cfg(test)]
mod tests {
    use super::*;
    use edm_msgs::encode_text;

    fn builtin(name: &str) -> WheelClusterConfig {
        let mut c = SimConfig::default();
        c.wheels.cluster = Some(name.into());
        c.wheels.wheel = None;
        c.wheel_cluster_config().unwrap()
    }

    /// What the service puts in model info for `cluster` (edm-disturbance fills it from its
    /// validated cluster: unit axes).
    fn info(name: &str, cluster: &WheelClusterConfig) -> ModelInfoResponse {
        let mut i = ModelInfoResponse::ZERO;
        i.wheel_count = cluster.wheels.len() as u32;
        i.wheel_cluster = encode_text(name);
        for (k, w) in cluster.wheels.iter().enumerate() {
            i.wheel_names[k] = encode_text(&w.name);
            i.wheel_axis_b[k] = unit(w.axis_b);
            i.wheel_rotor_inertia_kg_m2[k] = w.rotor_inertia_kg_m2;
            i.wheel_torque_max_nm[k] = w.torque_max_nm;
            i.wheel_torque_min_nm[k] = w.torque_min_nm;
            i.wheel_power_max_w[k] = w.power_max_w;
            i.wheel_speed_max_rad_s[k] = w.speed_max_rad_s;
        }
        i
    }

    #[test]
    fn the_services_cluster_round_trips_and_matches_itself() {
        let pyramid = builtin("pyramid4");
        let announced = info("pyramid4", &pyramid);
        let (name, taken) = from_info(&announced).unwrap();
        assert_eq!(name, "pyramid4");
        assert_eq!(taken.wheels.len(), 4);
        assert_eq!(check("pyramid4", &pyramid, &announced), Ok(()));
        assert_eq!(check("pyramid4", &taken, &announced), Ok(()));
        let mut c = SimConfig::default();
        adopt(&mut c, taken.clone());
        assert_eq!(c.wheel_cluster_config().unwrap(), taken);
        assert_eq!(config_cluster_name(&c), "inline");
    }

    #[test]
    fn a_different_cluster_is_an_error_naming_both() {
        let announced = info("pyramid4", &builtin("pyramid4"));
        let e = check("three_orthogonal", &builtin("three_orthogonal"), &announced).unwrap_err();
        let text = e.to_string();
        assert!(
            text.starts_with(
                "edm-sim's wheel cluster 'three_orthogonal' (3 wheels) is not the disturbance \
                 service's 'pyramid4' (4 wheels): 3 wheels against 4"
            ),
            "{text}"
        );
        // Same count, one limit off.
        let mut other = builtin("pyramid4");
        other.wheels[2].speed_max_rad_s *= 2.0;
        let e = check("mine.toml", &other, &announced).unwrap_err();
        assert!(
            e.to_string()
                .contains("wheel 2 ('rw_3') has speed_max_rad_s 800 here and 400 in the service"),
            "{e}"
        );
        // An axis, written unnormalised but pointing the same way, is the same axis.
        let mut scaled = builtin("pyramid4");
        scaled.wheels[0].axis_b = scaled.wheels[0].axis_b.map(|x| 3.0 * x);
        assert_eq!(check("scaled", &scaled, &announced), Ok(()));
        scaled.wheels[0].axis_b[1] += 1e-3;
        assert!(check("scaled", &scaled, &announced).is_err());
        assert_eq!(
            from_info(&ModelInfoResponse::ZERO).unwrap_err(),
            WheelsError::Count(0)
        );
    }
}
