//! Survey of the zero-disturbance end-effector planner on the 7-DOF arm
//! (`arm7_large_spacecraft`): regular start configurations × 3-D goals 0.15 and 0.3 m away
//! along ±x, ±y, ±z (inertial), held and free floating, through the one planning entry
//! point (`edm_plan::plan`). Each solved path is checked independently: the end effector's
//! 3-D distance from the goal by the kernel's forward kinematics (spacecraft held; free
//! floating: translated so the centre of mass stays put), the disturbance re-integrated from
//! the returned rates. Prints one line per problem and a Markdown summary.
//!
//! `cargo run --release -p edm-plan --example ee_survey7`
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
    let mut ws = Workspace::new(&m);
    let mut table: Vec<(BaseMode, f64, bool)> = Vec::new();
    for mode in [BaseMode::Held, BaseMode::FreeFloating] {
        for (si, from) in starts.iter().enumerate() {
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
                        duration: DurationSpec::Seconds(2.0),
                        sample_period_s: 2e-3,
                    };
                    let t0 = Instant::now();
                    let out = edm_plan::plan(&m, &problem);
                    let ms = t0.elapsed().as_secs_f64() * 1e3;
                    let (ok, note) = match out {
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
                            let ok = err < 1e-6 && dist < 1e-6;
                            (
                                ok,
                                format!(
                                    "error {err:.2e} m, ∫|Z2 q̇| {dist:.1e} rad, {} segment(s), \
                                     {:.2} rad",
                                    p.segments, p.metrics.path_length_rad
                                ),
                            )
                        }
                        Err(e) => (false, e.to_string()),
                    };
                    println!(
                        "{mode:?} start {si} r {r} dir [{:.0},{:.0},{:.0}]: {} ({ms:.0} ms) {note}",
                        d.x,
                        d.y,
                        d.z,
                        if ok { "solved" } else { "NOT solved" }
                    );
                    table.push((mode, r, ok));
                }
            }
        }
    }
    println!("\n| base | goal distance (m) | solved |\n|---|---|---|");
    for mode in [BaseMode::Held, BaseMode::FreeFloating] {
        for r in [0.15, 0.3] {
            let rows: Vec<_> = table.iter().filter(|t| t.0 == mode && t.1 == r).collect();
            let solved = rows.iter().filter(|t| t.2).count();
            println!("| {mode:?} | {r} | {solved}/{} |", rows.len());
        }
    }
    let solved = table.iter().filter(|t| t.2).count();
    println!("\n{solved}/{} solved", table.len());
}
