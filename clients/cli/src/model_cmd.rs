//! `edm model …`: check, list and export models.

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use edm_dynamics::{Workspace, disturbance::disturbance_matrix};
use serde_json::json;

use crate::Format;

#[derive(Debug, Subcommand)]
pub(crate) enum ModelCommand {
    /// Load and validate a model; print its bodies, joints, mass, centre of mass and inertia.
    ///
    /// Exits non-zero with the file, the element and the problem if the model is invalid.
    Check(CheckArgs),
    /// List the built-in models.
    List,
    /// Convert a native TOML model to URDF (printed on stdout).
    Export(ExportArgs),
}

#[derive(Debug, Args)]
pub(crate) struct CheckArgs {
    /// A .toml or .urdf file, or a built-in model name.
    path: String,
    /// Refuse the model on any warning (an inertia no rigid body can have, a mimic joint, a
    /// joint that moves no inertia), except a guessed end effector (name it with --ee-frame).
    #[arg(long)]
    strict: bool,
    /// Repair link inertias no rigid body can have as MuJoCo's balanceinertia does (all
    /// principal moments set to their mean), with a warning each.
    #[arg(long)]
    balance_inertia: bool,
    /// The end-effector frame (a link or frame name), overriding the file's `end_effector`
    /// and the tool-link convention; an unknown name is an error listing the frames.
    #[arg(long, value_name = "NAME")]
    ee_frame: Option<String>,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Debug, Args)]
pub(crate) struct ExportArgs {
    /// A .toml file or a built-in model name.
    path: String,
}

pub(crate) fn run(command: ModelCommand) -> anyhow::Result<()> {
    match command {
        ModelCommand::Check(a) => check(&a),
        ModelCommand::List => {
            for name in edm_model::builtin::names() {
                println!("{name}");
            }
            Ok(())
        }
        ModelCommand::Export(a) => export(&a),
    }
}

fn check(args: &CheckArgs) -> anyhow::Result<()> {
    let options = edm_model::LoadOptions {
        strict: args.strict,
        balance_inertia: args.balance_inertia,
        end_effector: args.ee_frame.clone(),
    };
    let out = edm_model::builtin::resolve_with(&args.path, &options)?;
    for w in &out.warnings {
        tracing::warn!("{w}");
    }
    let model = out.model;
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let zeros = vec![0.0; n];
    disturbance_matrix(&model, &mut ws, &zeros).context("evaluating the model at q = 0")?;
    let com = ws.system_com_b();
    let inertia = ws.system_inertia_com_b();
    let ee = &model.frames()[model.end_effector()];
    let ee_body = &model.bodies()[ee.body].name;
    let ee_offset = ee.placement.translation.vector;
    let ee_choice = model.end_effector_choice();
    match args.format {
        Format::Json => {
            let out = json!({
                "name": model.name(),
                "dof": n,
                "bodies": model.bodies().iter().map(|b| json!({
                    "name": b.name,
                    "mass_kg": b.inertia.mass,
                    "com_m": b.inertia.com.as_slice(),
                    "merged_links": b.merged_links,
                })).collect::<Vec<_>>(),
                "joints": model.joints().iter().map(|j| json!({
                    "name": j.name,
                    "type": j.kind.name(),
                    "parent": model.bodies()[j.parent].name,
                    "axis": j.axis.as_slice(),
                    "position_limits": j.limits.position.map(|(l, u)| [l, u]),
                    "velocity_max": j.limits.velocity,
                    "acceleration_max": j.limits.acceleration,
                    "mimics": j.mimics,
                })).collect::<Vec<_>>(),
                "end_effector": ee.name,
                "end_effector_frame": {
                    "name": ee.name,
                    "link": ee_body,
                    "offset_m": ee_offset.as_slice(),
                    "explicit": ee_choice.is_explicit(),
                    "choice": ee_choice.name(),
                },
                "total_mass_kg": model.total_mass(),
                "com_at_zero_m": com.as_slice(),
                "inertia_about_com_at_zero_kg_m2": (0..3).map(|r| (0..3).map(|c| inertia[(r, c)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
            });
            println!("{}", serde_json::to_string_pretty(&out)?);
        }
        Format::Text => {
            println!("model {} — valid", model.name());
            println!("  {} bodies, {} joints", model.bodies().len(), n);
            println!(
                "end effector '{}' on link '{ee_body}', [{:.6}, {:.6}, {:.6}] m from its frame \
                 origin ({}; {})",
                ee.name,
                ee_offset.x,
                ee_offset.y,
                ee_offset.z,
                if ee_choice.is_explicit() {
                    "explicit"
                } else {
                    "implicit"
                },
                ee_choice.name()
            );
            println!("bodies (mass kg, centre of mass m in the body frame):");
            for (i, b) in model.bodies().iter().enumerate() {
                let merged = if b.merged_links.is_empty() {
                    String::new()
                } else {
                    format!("  + merged {}", b.merged_links.join(", "))
                };
                println!(
                    "  {i:>2} {:<24} {:>10.4}  [{:>8.4}, {:>8.4}, {:>8.4}]{merged}",
                    b.name, b.inertia.mass, b.inertia.com.x, b.inertia.com.y, b.inertia.com.z
                );
            }
            println!("joints (in q order):");
            for (j, joint) in model.joints().iter().enumerate() {
                let limits = match joint.limits.position {
                    Some((l, u)) => format!("[{l}, {u}]"),
                    None => "unlimited".into(),
                };
                let mimic = joint
                    .mimics
                    .as_ref()
                    .map(|m| format!("  (mimics {m}, loaded as independent)"))
                    .unwrap_or_default();
                println!(
                    "  {j:>2} {:<24} {:<10} on {:<20} axis [{:.3}, {:.3}, {:.3}]  {limits}{mimic}",
                    joint.name,
                    joint.kind.name(),
                    model.bodies()[joint.parent].name,
                    joint.axis.x,
                    joint.axis.y,
                    joint.axis.z
                );
            }
            println!("total mass: {:.6} kg", model.total_mass());
            println!("at q = 0, spacecraft frame:");
            println!(
                "  centre of mass: [{:.6}, {:.6}, {:.6}] m",
                com.x, com.y, com.z
            );
            println!("  inertia about the centre of mass (kg·m²):");
            for r in 0..3 {
                println!(
                    "    [{:>14.6}, {:>14.6}, {:>14.6}]",
                    inertia[(r, 0)],
                    inertia[(r, 1)],
                    inertia[(r, 2)]
                );
            }
        }
    }
    Ok(())
}

fn export(args: &ExportArgs) -> anyhow::Result<()> {
    let path = std::path::Path::new(&args.path);
    let (text, file) = if path.exists() {
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            bail!("{}: export converts native .toml models to URDF", args.path);
        }
        (
            std::fs::read_to_string(path).with_context(|| format!("reading {}", args.path))?,
            path.file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default(),
        )
    } else {
        let text = edm_model::builtin::text(&args.path)
            .with_context(|| format!("'{}' is neither a file nor a built-in model", args.path))?;
        (text.to_owned(), format!("{}.toml", args.path))
    };
    let description = edm_model::format_toml::parse(&text, &file)?;
    // Export only what loads: a model that is invalid in TOML is invalid in URDF too.
    edm_model::build::build_model(&description)?;
    print!("{}", edm_model::format_urdf::to_urdf_string(&description));
    Ok(())
}
