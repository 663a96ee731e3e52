//! Reach bounds that refuse a goal at once, before any search: each is a proof (a triangle
//! inequality over rigid offsets), never an estimate, so a goal they refuse is unreachable by
//! any path, zero-disturbance or not, whatever the joint limits.

use edm_dynamics::Workspace;
use edm_dynamics::disturbance::disturbance_matrix;
use edm_model::Model;
use nalgebra::Vector3;

use crate::ee::{BaseMode, EeTask};
use crate::error::PlanError;

use super::task::shoulder_n;

/// Refuses `goal_n` (inertial, m; the task's first `dims` axes) if it lies beyond the bound
/// of the task's base mode: [`PlanError::OutOfReach`] (held) or
/// [`PlanError::BeyondFreeFloatingReach`]. `Ok(())` when within the bound, or when the model
/// has no bound (held: a prismatic joint on the chain; free floating: one without limits).
pub(super) fn refuse_beyond_reach(
    model: &Model,
    task: &EeTask,
    from: &[f64],
    goal_n: &Vector3<f64>,
) -> Result<(), PlanError> {
    let distance = |centre: &Vector3<f64>| {
        (0..task.dims)
            .map(|i| (goal_n[i] - centre[i]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    match task.mode {
        BaseMode::Held => {
            if let Some(reach) = held_reach(model, task) {
                let d = distance(&shoulder_n(model, task));
                if d > reach {
                    return Err(PlanError::OutOfReach {
                        distance_m: d,
                        reach_m: reach,
                    });
                }
            }
        }
        BaseMode::FreeFloating => {
            if let Some(bound) = FreeFloatingReach::of(model, task)? {
                let d = distance(&bound.centre_n(model, task, from)?);
                if d > bound.reach_m {
                    return Err(PlanError::BeyondFreeFloatingReach {
                        distance_m: d,
                        reach_m: bound.reach_m,
                    });
                }
            }
        }
    }
    Ok(())
}

/// An upper bound (m) on the distance from the shoulder to the task frame: the sum of the
/// joint-to-joint offsets along the chain; `None` if the chain has a prismatic joint.
fn held_reach(model: &Model, task: &EeTask) -> Option<f64> {
    let frame = model.frames().get(task.frame)?;
    let mut total = frame.placement.translation.vector.norm();
    let mut body = frame.body;
    while body > 0 {
        let joint = &model.joints()[body - 1];
        if !joint.kind.is_rotational() {
            return None;
        }
        if joint.parent != 0 {
            total += joint.origin.translation.vector.norm();
        }
        body = joint.parent;
    }
    Some(total)
}

/// The free-floating reach at zero momentum with the attitude unchanged (as every
/// zero-disturbance path keeps it), after Vafa & Dubowsky's virtual manipulator.
///
/// The system centre of mass `C` stays put and the spacecraft does not turn, so the end
/// effector is at `x = C + R₀ g(q)` with `g = e − Σᵢ (mᵢ/M) rᵢ` in spacecraft axes (`e` the
/// end effector, `rᵢ` body i's centre of mass, both in the spacecraft frame). Writing every
/// point as a chain of rigid offsets, `g(q) = g_c + Σ_k R_k(q) v_k` over the moving bodies
/// (`R_k` body k's rotation, `v_k` a constant vector of body k: its share of the end
/// effector's chain minus its mass-weighted share of every body's), so
/// `|x − (C + R₀ g_c)| ≤ Σ_k |v_k|` for every `q`. A prismatic joint adds its slide times the
/// share of the points beyond it, bounded by the larger end of its limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeFloatingReach {
    /// `g_c`, spacecraft axes (m).
    pub centre_b: Vector3<f64>,
    /// `Σ_k |v_k|`, plus each prismatic joint's share of its stroke (m).
    pub reach_m: f64,
}

impl FreeFloatingReach {
    /// `None` if a prismatic joint has no position limits.
    pub fn of(model: &Model, task: &EeTask) -> Result<Option<FreeFloatingReach>, PlanError> {
        let frame = model
            .frames()
            .get(task.frame)
            .ok_or(PlanError::UnknownFrame(task.frame))?;
        // A prismatic joint's stroke: the most its slide moves the bodies beyond it.
        let mut stroke = Vec::with_capacity(model.joints().len());
        for j in model.joints() {
            stroke.push(match (j.kind.is_rotational(), j.limits.position) {
                (true, _) => 0.0,
                (false, Some((lo, hi))) => lo.abs().max(hi.abs()),
                (false, None) => return Ok(None),
            });
        }
        let mut v = vec![Vector3::zeros(); model.bodies().len()];
        let mut slide = vec![0.0; model.bodies().len()];
        let mut centre = Vector3::zeros();
        // A point at offset `p` of body `body`, counted with `weight`: `R_b p` on its body,
        // then each joint's origin offset on the parent's rotation, up to the spacecraft
        // (whose rotation is the identity in its own axes: a constant); a prismatic joint
        // adds `weight · a q` on the parent's rotation, bounded by its stroke.
        let mut add = |body: usize, p: Vector3<f64>, weight: f64| {
            let (mut b, mut offset) = (body, p);
            while b > 0 {
                v[b] += weight * offset;
                slide[b] += weight;
                offset = model.joints()[b - 1].origin.translation.vector;
                b = model.joints()[b - 1].parent;
            }
            centre += weight * offset;
        };
        add(frame.body, frame.placement.translation.vector, 1.0);
        let total = model.total_mass();
        for (i, body) in model.bodies().iter().enumerate() {
            add(i, body.inertia.com, -body.inertia.mass / total);
        }
        let rotating: f64 = v.iter().skip(1).map(|x| x.norm()).sum();
        let sliding: f64 = (1..slide.len())
            .map(|b| slide[b].abs() * stroke[b - 1])
            .sum();
        let reach_m = rotating + sliding;
        Ok(Some(FreeFloatingReach {
            centre_b: centre,
            reach_m,
        }))
    }

    /// The bound's centre `C + R₀ g_c` in inertial space (m) for a path starting at `from`
    /// with the task's spacecraft pose.
    pub fn centre_n(
        &self,
        model: &Model,
        task: &EeTask,
        from: &[f64],
    ) -> Result<Vector3<f64>, PlanError> {
        let mut ws = Workspace::new(model);
        disturbance_matrix(model, &mut ws, from)?;
        let com_n = task.pose.to_inertial(ws.system_com_b());
        Ok(com_n + task.pose.attitude * self.centre_b)
    }
}
