//! A TOML model and its URDF twin load to the same model and the same Z2.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions unwrap too

use edm_dynamics::{JointState, Workspace, evaluate};
use edm_model::Model;
use edm_testkit::random::{random_q, rng};
use edm_testkit::{SHIPPED_MODELS, shipped_model, shipped_urdf_model};

fn assert_same_model(a: &Model, b: &Model) {
    let name = a.name();
    assert_eq!(a.dof(), b.dof(), "{name}");
    assert_eq!(a.bodies().len(), b.bodies().len(), "{name}");
    for (x, y) in a.bodies().iter().zip(b.bodies()) {
        assert_eq!(x.name, y.name);
        assert_eq!(x.merged_links, y.merged_links);
        let scale = x.inertia.inertia_com.norm().max(1e-300);
        assert!(
            (x.inertia.mass - y.inertia.mass).abs() <= 1e-15 * x.inertia.mass,
            "{name}: mass of {}",
            x.name
        );
        assert!(
            (x.inertia.com - y.inertia.com).norm() <= 1e-15,
            "{name}: com of {}",
            x.name
        );
        assert!(
            (x.inertia.inertia_com - y.inertia.inertia_com).norm() <= 1e-14 * scale,
            "{name}: inertia of {}",
            x.name
        );
    }
    for (x, y) in a.joints().iter().zip(b.joints()) {
        assert_eq!(
            (&x.name, x.kind, x.parent),
            (&y.name, y.kind, y.parent),
            "{name}"
        );
        assert!((x.axis.into_inner() - y.axis.into_inner()).norm() <= 1e-15);
        assert!(
            (x.origin.to_homogeneous() - y.origin.to_homogeneous()).norm() <= 1e-15,
            "{name}: origin of {}",
            x.name
        );
        // URDF 1.0 cannot carry an acceleration limit; everything else must survive.
        assert_eq!(x.limits.position, y.limits.position);
        assert_eq!(x.limits.velocity, y.limits.velocity);
        assert_eq!(x.limits.effort, y.limits.effort);
    }
    let frames = |m: &Model| {
        m.frames()
            .iter()
            .map(|f| (f.name.clone(), f.body))
            .collect::<Vec<_>>()
    };
    assert_eq!(frames(a), frames(b), "{name}");
    assert_eq!(
        a.frames()[a.end_effector()].name,
        b.frames()[b.end_effector()].name,
        "{name}"
    );
}

#[test]
fn toml_and_urdf_twins_load_to_the_same_model() {
    for name in SHIPPED_MODELS {
        assert_same_model(&shipped_model(name), &shipped_urdf_model(name));
    }
}

#[test]
fn toml_and_urdf_twins_give_the_same_z2() {
    for name in SHIPPED_MODELS {
        let (toml, urdf) = (shipped_model(name), shipped_urdf_model(name));
        let n = toml.dof();
        let (mut wt, mut wu) = (Workspace::new(&toml), Workspace::new(&urdf));
        let mut r = rng(31);
        let zero = vec![0.0; n];
        for _ in 0..25 {
            let q = random_q(&toml, &mut r);
            let state = JointState {
                q: &q,
                qd: &zero,
                qdd: &zero,
            };
            evaluate(&toml, &mut wt, state).unwrap();
            evaluate(&urdf, &mut wu, state).unwrap();
            let diff = (wt.z2() - wu.z2()).amax();
            assert!(
                diff <= 1e-14 * wt.z2().amax(),
                "{name}: Z2 differs by {diff:e}"
            );
        }
    }
}
