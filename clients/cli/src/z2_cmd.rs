//! `edm z2`: the disturbance matrix and what follows from it for one joint state.

use anyhow::Context;
use clap::Args;
use edm_dynamics::{JointState, Workspace, evaluate};
use nalgebra::{DMatrix, Vector3};
use serde_json::json;

use crate::Format;
use crate::values::{ensure_finite, largest, parse_joint_vector};

#[derive(Debug, Args)]
pub(crate) struct Z2Args {
    /// Model: a .toml or .urdf file, or a built-in name.
    #[arg(long, default_value = edm_model::builtin::DEFAULT_MODEL)]
    model: String,
    /// Joint positions, comma separated in the model's joint order (rad or m), e.g. --q -0.5,1,0.2
    #[arg(long, allow_hyphen_values = true)]
    q: String,
    /// Joint rates (rad/s or m/s); default zero.
    #[arg(long, allow_hyphen_values = true)]
    qd: Option<String>,
    /// Joint accelerations (rad/s² or m/s²); default zero.
    #[arg(long, allow_hyphen_values = true)]
    qdd: Option<String>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| m.row(r).iter().copied().collect())
        .collect()
}

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

pub(crate) fn run(args: Z2Args) -> anyhow::Result<()> {
    let model = crate::load_model(&args.model)?;
    let n = model.dof();
    let names: Vec<&str> = model.joint_names().collect();
    let q = parse_joint_vector("--q", &args.q, n, &names)?;
    let zeros = vec![0.0; n];
    let qd = match &args.qd {
        Some(t) => parse_joint_vector("--qd", t, n, &names)?,
        None => zeros.clone(),
    };
    let qdd = match &args.qdd {
        Some(t) => parse_joint_vector("--qdd", t, n, &names)?,
        None => zeros,
    };
    let mut ws = Workspace::new(&model);
    evaluate(
        &model,
        &mut ws,
        JointState {
            q: &q,
            qd: &qd,
            qdd: &qdd,
        },
    )
    .context("evaluating the kernel")?;
    let inputs = format!(
        "{}, {} or {}",
        largest("--q", &q),
        largest("--qd", &qd),
        largest("--qdd", &qdd)
    );
    ensure_finite(
        ws.z()
            .iter()
            .map(|&v| ("Z matrix", v))
            .chain(ws.singular_values().iter().map(|&v| ("singular value", v))),
        &inputs,
    )?;
    ensure_finite(
        [
            ("ω disturbance", ws.omega_b()),
            ("wheel momentum", ws.wheel_momentum_b()),
            ("wheel torque", ws.wheel_torque_b()),
        ]
        .into_iter()
        .flat_map(|(what, v)| v.iter().map(move |&x| (what, x)).collect::<Vec<_>>()),
        &inputs,
    )?;
    let z2 = ws.z2().into_owned();
    let null = ws.null_basis().into_owned();
    let null_vectors: Vec<Vec<f64>> = null
        .column_iter()
        .map(|c| c.iter().copied().collect())
        .collect();
    match args.format {
        Format::Json => {
            let out = json!({
                "model": model.name(),
                "dof": n,
                "joint_names": names,
                "q": q, "qd": qd, "qdd": qdd,
                "z": rows(ws.z()),
                "z2": rows(&z2),
                "singular_values": ws.singular_values(),
                "rank": ws.rank(),
                "nullity": ws.nullity(),
                "null_basis": null_vectors,
                "omega_disturbance": v3(ws.omega_b()),
                "wheel_momentum": v3(ws.wheel_momentum_b()),
                "wheel_torque": v3(ws.wheel_torque_b()),
                "units": {
                    "z": "rows vx, vy, vz (m/s per joint rate) and wx, wy, wz (rad/s per joint rate) of the spacecraft frame origin, body axes",
                    "omega_disturbance": "rad/s, body axes", "wheel_momentum": "N·m·s, body axes", "wheel_torque": "N·m, body axes (motor torque on the rotors; the spacecraft feels the opposite)"
                }
            });
            println!("{}", serde_json::to_string_pretty(&out)?);
        }
        Format::Text => {
            println!(
                "model {} ({} joints: {})",
                model.name(),
                n,
                names.join(", ")
            );
            println!("Z2 (rad of spacecraft rotation per unit joint motion, body axes):");
            for (r, axis) in ["x", "y", "z"].iter().enumerate() {
                let row: Vec<String> = (0..n)
                    .map(|c| format!("{:>12.6e}", z2[(r, c)] + 0.0))
                    .collect();
                println!("  {axis}: {}", row.join(" "));
            }
            let sv: Vec<String> = ws
                .singular_values()
                .iter()
                .map(|s| format!("{s:.6e}"))
                .collect();
            println!("singular values: {}", sv.join(", "));
            println!(
                "rank {}, nullity {} (zero-disturbance joint motions)",
                ws.rank(),
                ws.nullity()
            );
            for (i, v) in null_vectors.iter().enumerate() {
                let c: Vec<String> = v.iter().map(|x| format!("{x:>9.5}")).collect();
                println!("  null {}: [{}]", i + 1, c.join(", "));
            }
            let w = ws.omega_b();
            let h = ws.wheel_momentum_b();
            let t = ws.wheel_torque_b();
            println!(
                "ω disturbance:  [{:.6e}, {:.6e}, {:.6e}] rad/s",
                w.x, w.y, w.z
            );
            println!(
                "wheel momentum: [{:.6e}, {:.6e}, {:.6e}] N·m·s",
                h.x, h.y, h.z
            );
            println!(
                "wheel torque:   [{:.6e}, {:.6e}, {:.6e}] N·m",
                t.x, t.y, t.z
            );
        }
    }
    Ok(())
}
