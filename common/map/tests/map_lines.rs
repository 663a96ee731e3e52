#![allow(clippy::unwrap_used)]
//! Traced lines and surfaces checked against the kernel, independently of the tracer.

use edm_dynamics::disturbance::disturbance_matrix;
use edm_dynamics::{JointState, Workspace, evaluate};
use edm_lines::{MapSlice, TraceOptions};
use edm_map::{FamilyOptions, NoProgress, SurfaceOptions, trace_family, zero_disturbance_surface};
use edm_testkit::shipped_model;

#[test]
fn two_link_lines_are_tangent_to_the_kernel_null_vector() {
    let m = shipped_model("table1_two_link");
    let slice = MapSlice::within_limits(&m, &[0, 1], vec![0.0; 2], std::f64::consts::PI).unwrap();
    let lines = trace_family(
        &m,
        &slice,
        FamilyOptions::default(),
        TraceOptions::for_slice(&slice),
        None,
        &NoProgress,
    )
    .unwrap();
    assert!(lines.len() > 10);
    let mut ws = Workspace::new(&m);
    let z = [0.0; 2];
    let (mut worst_z2t, mut worst_cross) = (0.0f64, 0.0f64);
    for line in &lines {
        for w in line.points.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let l = dx.hypot(dy);
            if l < 1e-9 {
                continue;
            }
            let t = [dx / l, dy / l];
            let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
            evaluate(
                &m,
                &mut ws,
                JointState {
                    q: &mid,
                    qd: &z,
                    qdd: &z,
                },
            )
            .unwrap();
            let z2 = ws.z2();
            let v = (0..3)
                .map(|r| (z2[(r, 0)] * t[0] + z2[(r, 1)] * t[1]).powi(2))
                .sum::<f64>()
                .sqrt();
            worst_z2t = worst_z2t.max(v / ws.singular_values()[0]);
            let nb = ws.null_basis();
            worst_cross = worst_cross.max((t[0] * nb[(1, 0)] - t[1] * nb[(0, 0)]).abs());
        }
    }
    println!("worst |Z2 t|/σmax = {worst_z2t:.2e}, worst |t × null| = {worst_cross:.2e}");
    // Chords of adaptive steps (up to 1/100 of the diagonal) deviate from the tangent at
    // their midpoint by O(h² κ): this bounds that, not the integration error.
    assert!(worst_z2t < 5e-3, "{worst_z2t}");
    assert!(worst_cross < 5e-3, "{worst_cross}");
}

#[test]
fn surface_vertices_are_reached_by_zero_disturbance_curves() {
    let m = shipped_model("table2_three_link");
    let slice =
        MapSlice::within_limits(&m, &[0, 1, 2], vec![0.0; 3], std::f64::consts::PI).unwrap();
    let opts = SurfaceOptions {
        half_counts: [12, 12],
        ..SurfaceOptions::default()
    };
    let mesh = zero_disturbance_surface(&m, &slice, [0.3, 1.0, 0.8], opts, &NoProgress).unwrap();
    assert!(mesh.triangles.len() > 100);
    let mut ws = Workspace::new(&m);
    // ∫|Z2 dq| along grid edges (midpoint chord rule): along spine and ribs ≈ 0 (curve
    // edges), across ribs small but not zero (Ker(Z2) is not integrable).
    let mut edge = |a: [f64; 3], b: [f64; 3]| {
        let mid = [
            0.5 * (a[0] + b[0]),
            0.5 * (a[1] + b[1]),
            0.5 * (a[2] + b[2]),
        ];
        disturbance_matrix(&m, &mut ws, &mid).unwrap();
        let z2 = ws.z2();
        (0..3)
            .map(|r| {
                (0..3)
                    .map(|j| z2[(r, j)] * (b[j] - a[j]))
                    .sum::<f64>()
                    .powi(2)
            })
            .sum::<f64>()
            .sqrt()
    };
    let [ni, nj] = mesh.grid_size;
    let (mut rib, mut across, mut len) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..ni {
        for j in 0..nj - 1 {
            if let (Some(a), Some(b)) = (mesh.node(i, j), mesh.node(i, j + 1)) {
                rib = rib.max(edge(a, b));
            }
            if i + 1 < ni
                && let (Some(a), Some(b)) = (mesh.node(i, j), mesh.node(i + 1, j))
            {
                across = across.max(edge(a, b));
                len = len.max(((0..3).map(|k| (b[k] - a[k]).powi(2)).sum::<f64>()).sqrt());
            }
        }
    }
    println!(
        "max |Z2 Δq| per edge: along ribs {rib:.2e} rad, across ribs {across:.2e} rad (edge ≤ {len:.3} rad)"
    );
    assert!(rib < 1e-5, "{rib}");
    assert!(across < 0.1 * len);
}
