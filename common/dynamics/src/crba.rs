//! The full floating-base inertia matrix `H` ((6+n)×(6+n)) by the composite-rigid-body
//! algorithm, everything about the spacecraft origin in spacecraft axes:
//! `H = [[A, B], [Bᵀ, D]]` with `D[j, k] = S_j · (Iᶜ_k S_k)` for joint j an ancestor of
//! (or equal to) joint k, where `Iᶜ_k S_k` is column k of `B`. Both triangles are filled.

use edm_model::Model;

use crate::arith::{Fused, Separate};
use crate::error::{KernelError, check_vector};
use crate::kinematics::forward_kinematics_unchecked;
use crate::momentum::momentum_blocks_unchecked;
use crate::spatial::Wrench;
use crate::workspace::Workspace;
use multiversion::multiversion;
use multiversion::target::match_target;

/// Computes `H` at `q` (also `A` and `B`).
pub fn mass_matrix(model: &Model, ws: &mut Workspace, q: &[f64]) -> Result<(), KernelError> {
    ws.check_model(model)?;
    check_vector("q", q, ws.n)?;
    blocks_dispatch(ws, q);
    let n = ws.n;
    ws.h.fixed_view_mut::<6, 6>(0, 0).copy_from(&ws.a);
    for k in 0..n {
        for r in 0..6 {
            let v = ws.b[(r, k)];
            ws.h[(r, 6 + k)] = v;
            ws.h[(6 + k, r)] = v;
        }
        let f = ws.b.column(k);
        let f = Wrench {
            f: f.fixed_rows::<3>(0).into_owned(),
            n: f.fixed_rows::<3>(3).into_owned(),
        };
        // Walk from joint k's body up to the spacecraft: every joint on the way supports k.
        let mut body = k + 1;
        while body != 0 {
            let j = body - 1;
            let d = ws.joint_twist_b[j].dot(&f);
            ws.h[(6 + j, 6 + k)] = d;
            ws.h[(6 + k, 6 + j)] = d;
            body = ws.parent[body];
        }
    }
    Ok(())
}

/// Forward kinematics and `A`, `B`, with fused multiply-adds where the CPU has them (the
/// same arithmetic as the per-cycle evaluation, so `H`'s blocks equal its `A` and `B`).
#[multiversion(targets("x86_64+avx2+fma"))]
fn blocks_dispatch(ws: &mut Workspace, q: &[f64]) {
    match_target! {
        "x86_64+fma" => {
            forward_kinematics_unchecked::<Fused>(ws, q);
            momentum_blocks_unchecked::<Fused>(ws);
        }
        _ => {
            forward_kinematics_unchecked::<Separate>(ws, q);
            momentum_blocks_unchecked::<Separate>(ws);
        }
    }
}
