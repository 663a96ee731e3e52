//! Survey of the zero-disturbance end-effector planner on the 7-DOF arm
//! (`arm7_large_spacecraft`): regular start configurations × 3-D goals 0.15 and 0.3 m away
//! along ±x, ±y, ±z (inertial), held and free floating, through the one planning entry
//! point (`edm_plan::plan`). Each solved path is checked independently: the end effector's
//! 3-D distance from the goal by the kernel's forward kinematics (spacecraft held; free
//! floating: translated so the centre of mass stays put), the disturbance re-integrated from
//! the returned rates. A goal counts as reachable if an unconstrained inverse kinematics
//! (no zero-disturbance constraint: damped Newton on the task's own position map, held or
//! free floating, with a finite-difference Jacobian, kept inside the joint limits) reaches
//! it to 1e-9 m from the start or one of 8 fixed other seeds. Prints one line per problem
//! and a Markdown summary.
//!
//! `cargo run --release -p edm-plan --example ee_survey7 [held|free-floating] [start]`
//! (the optional arguments run one base mode / one start only).
#![allow(clippy::unwrap_used)]

use std::time::Instant;

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_plan::ee::{BaseMode, EeKinematics, EeTask};
use edm_plan::{DurationSpec, Goal, Method, PlanProblem, Profile, SpacecraftPose};
use nalgebra::Vector3;

fn main() {
    let m = edm_model::builtin::resolve("arm7_large_spacecraft")
        .unwrap()
        .model;
    let starts: [[f64; 7]; 3] = [
        [0.0, 0.6, 0.0, -1.0, 0.0, 0.9, 0.0],
        [0.4, -0.5, 0.3, 1.2, -0.2, -0.8, 0.5],
        [-0.6, 0.9, -0.4, -1.4, 0.6, 0.5, -0.3],
    ];
    let dirs = [
        Vector3::x(),
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y(),
        Vector3::z(),
        -Vector3::z(),
    ];
    let args: Vec<String> = std::env::args().skip(1).collect();
    let only_mode = args.first().map(|a| a.as_str());
    let only_start: Option<usize> = args.get(1).map(|a| a.parse().unwrap());
    let mut ws = Workspace::new(&m);
    let mut table: Vec<Row> = Vec::new();
    for mode in [BaseMode::Held, BaseMode::FreeFloating] {
        let name = match mode {
            BaseMode::Held => "held",
            BaseMode::FreeFloating => "free-floating",
        };
        if only_mode.is_some_and(|o| o != name) {
            continue;
        }
        for (si, from) in starts.iter().enumerate() {
            if only_start.is_some_and(|o| o != si) {
                continue;
            }
            let task = EeTask {
                frame: m.end_effector(),
                pose: SpacecraftPose::default(),
                dims: 3,
                mode,
            };
            let x0 = EeKinematics::new(&m, task, from)
                .unwrap()
                .position_n(from)
                .unwrap();
            for r in [0.15, 0.3] {
                for d in &dirs {
                    let goal = x0 + d * r;
                    let reachable = unconstrained_ik(&m, task, from, &goal);
                    if std::env::var_os("EDM_DEBUG_FLOW").is_some() {
                        eprintln!("IK: {reachable:.3?}");
                    }
                    let problem = PlanProblem {
                        method: Method::ZeroDisturbance,
                        from: from.to_vec(),
                        goal: Goal::EndEffector {
                            coordinates: vec![goal.x, goal.y, goal.z],
                            axes: None,
                        },
                        ee_frame: None,
                        base: mode,
                        profile: Profile::MinimumJerk,
                        timing: edm_plan::TimingLaw::Profile,
                        duration: DurationSpec::Seconds(2.0),
                        sample_period_s: 2e-3,
                    };
                    let t0 = Instant::now();
                    let out = edm_plan::plan(&m, &problem);
                    let ms = t0.elapsed().as_secs_f64() * 1e3;
                    let (ok, note, why) = match out {
                        Ok(p) => {
                            let tr = &p.trajectory;
                            let end = tr.q.last().unwrap();
                            let mut kin = EeKinematics::new(&m, task, from).unwrap();
                            let err = (kin.position_n(end).unwrap() - goal).norm();
                            let rate: Vec<f64> = (0..tr.len())
                                .map(|k| {
                                    let s = JointState {
                                        q: &tr.q[k],
                                        qd: &tr.qd[k],
                                        qdd: &tr.qdd[k],
                                    };
                                    evaluate(&m, &mut ws, s).unwrap();
                                    ws.omega_b().norm()
                                })
                                .collect();
                            let dist = edm_plan::metrics::simpson(&tr.t, &rate);
                            let ok = err <= 1e-9 && dist <= 1e-10;
                            (
                                ok,
                                format!(
                                    "error {err:.2e} m, ∫|Z2 q̇| {dist:.1e} rad, {} segment(s), \
                                     {:.2} rad",
                                    p.segments, p.metrics.path_length_rad
                                ),
                                String::new(),
                            )
                        }
                        Err(e) => {
                            let why = match &e {
                                edm_plan::PlanError::OutOfReach { .. }
                                | edm_plan::PlanError::BeyondFreeFloatingReach { .. } => {
                                    "out of reach".into()
                                }
                                edm_plan::PlanError::ZeroDisturbanceNotFound {
                                    best_error_m,
                                    ..
                                } => format!("{:.1}", best_error_m * 1e3),
                                other => format!("{other:?}"),
                            };
                            (false, e.to_string(), why)
                        }
                    };
                    println!(
                        "{mode:?} start {si} r {r} dir [{:.0},{:.0},{:.0}]: {} ({ms:.0} ms) {}{note}",
                        d.x,
                        d.y,
                        d.z,
                        if ok { "solved" } else { "NOT solved" },
                        if reachable.is_some() {
                            ""
                        } else {
                            "[unreachable by unconstrained IK] "
                        },
                    );
                    table.push(Row {
                        mode,
                        r,
                        reachable: reachable.is_some(),
                        ok,
                        ms,
                        why,
                    });
                }
            }
        }
    }
    println!(
        "\n| base | goal distance (m) | problems | unreachable (unconstrained IK) | \
         solved / reachable | not found (closest attempt, mm) | median time solved (ms) | \
         longest (ms) |\n|---|---|---|---|---|---|---|---|"
    );
    for mode in [BaseMode::Held, BaseMode::FreeFloating] {
        for r in [0.15, 0.3] {
            let rows: Vec<&Row> = table
                .iter()
                .filter(|t| t.mode == mode && t.r == r)
                .collect();
            if rows.is_empty() {
                continue;
            }
            let unreachable = rows.iter().filter(|t| !t.reachable).count();
            let reach: Vec<&&Row> = rows.iter().filter(|t| t.reachable).collect();
            let solved = reach.iter().filter(|t| t.ok).count();
            let failed: Vec<&str> = reach
                .iter()
                .filter(|t| !t.ok)
                .map(|t| t.why.as_str())
                .collect();
            let mut times: Vec<f64> = rows.iter().filter(|t| t.ok).map(|t| t.ms).collect();
            times.sort_by(f64::total_cmp);
            let median = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
            let longest = rows.iter().map(|t| t.ms).fold(0.0, f64::max);
            println!(
                "| {mode:?} | {r} | {} | {unreachable} | {solved}/{} | {} | {median:.0} | \
                 {longest:.0} |",
                rows.len(),
                reach.len(),
                if failed.is_empty() {
                    "0".to_string()
                } else {
                    format!("{} ({})", failed.len(), failed.join(", "))
                }
            );
        }
    }
    let reach = table.iter().filter(|t| t.reachable).count();
    let solved = table.iter().filter(|t| t.reachable && t.ok).count();
    let extra = table.iter().filter(|t| !t.reachable && t.ok).count();
    println!(
        "\n{solved}/{reach} reachable goals solved ({} problems; {extra} solved that the \
         unconstrained IK called unreachable)",
        table.len()
    );
}

/// One problem's outcome.
struct Row {
    mode: BaseMode,
    r: f64,
    reachable: bool,
    ok: bool,
    ms: f64,
    /// Why not solved: "out of reach", the closest attempt (mm), or the error.
    why: String,
}

/// Unconstrained inverse kinematics on the task's own position map (held: spacecraft fixed;
/// free floating: centre of mass fixed, attitude unchanged) — no zero-disturbance
/// constraint. Damped Newton with a central-difference Jacobian, each iterate clamped into
/// the joint limits, from the start and 8 fixed seeds around it; a configuration within
/// 1e-9 m of the goal, or `None`.
fn unconstrained_ik(
    m: &edm_model::Model,
    task: EeTask,
    from: &[f64; 7],
    goal: &Vector3<f64>,
) -> Option<Vec<f64>> {
    let mut kin = EeKinematics::new(m, task, from).unwrap();
    let limits: Vec<(f64, f64)> = m
        .joints()
        .iter()
        .map(|j| {
            j.limits
                .position
                .unwrap_or((f64::NEG_INFINITY, f64::INFINITY))
        })
        .collect();
    let clamp = |q: &mut [f64]| {
        for (v, (lo, hi)) in q.iter_mut().zip(&limits) {
            *v = v.clamp(*lo, *hi);
        }
    };
    for seed in 0..9 {
        let mut q: Vec<f64> = (0..7)
            .map(|j| {
                let off = if seed == 0 {
                    0.0
                } else {
                    0.8 * ((seed * 7 + j * 3) as f64).sin()
                };
                from[j] + off
            })
            .collect();
        clamp(&mut q);
        for _ in 0..300 {
            let e = goal - kin.position_n(&q).unwrap();
            if e.norm() < 1e-9 {
                return Some(q);
            }
            let mut jac = nalgebra::Matrix3xX::<f64>::zeros(7);
            for c in 0..7 {
                let mut p = q.clone();
                p[c] += 1e-6;
                let a = kin.position_n(&p).unwrap();
                p[c] -= 2e-6;
                let b = kin.position_n(&p).unwrap();
                jac.set_column(c, &((a - b) / 2e-6));
            }
            let lambda2 = (1e-2 * e.norm()).min(1e-1).powi(2);
            let jjt = &jac * jac.transpose() + nalgebra::Matrix3::identity() * lambda2;
            let Some(y) = jjt.try_inverse().map(|inv| inv * e) else {
                break;
            };
            let mut dq = jac.transpose() * y;
            if dq.norm() > 0.3 {
                dq *= 0.3 / dq.norm();
            }
            for (v, d) in q.iter_mut().zip(dq.iter()) {
                *v += d;
            }
            clamp(&mut q);
        }
    }
    None
}
