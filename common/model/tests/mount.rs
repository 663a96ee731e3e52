//! `[[mount]]`: URDF robots fixed to a link of a TOML model.
#![allow(clippy::unwrap_used)]

use edm_model::{Problem, load_model, load_toml_str};

const ARM: &str = r#"<robot name="arm">
  <link name="base"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="upper"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="tool_fix" type="fixed"><parent link="upper"/><child link="tool"/><origin xyz="0.4 0 0"/></joint>
</robot>"#;

fn spacecraft(mounts: &str) -> String {
    format!(
        "[model]\nname = \"two_arms\"\n[[link]]\nname = \"spacecraft\"\nmass_kg = 100.0\ninertia_kg_m2 = {{ xx = 10.0, yy = 10.0, zz = 10.0 }}\n{mounts}"
    )
}

#[test]
fn two_prefixed_copies_of_a_urdf_mount_on_one_spacecraft() {
    let dir = std::env::temp_dir().join(format!("edm-mount-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("arm.urdf"), ARM).unwrap();
    let mounts = "[[mount]]\nurdf = \"arm.urdf\"\nparent = \"spacecraft\"\norigin_xyz_m = [1.0, 0.5, 0.0]\nname_prefix = \"left_\"\n\
                  [[mount]]\nurdf = \"arm.urdf\"\nparent = \"spacecraft\"\norigin_xyz_m = [1.0, -0.5, 0.0]\nname_prefix = \"right_\"\n";
    std::fs::write(dir.join("two_arms.toml"), spacecraft(mounts)).unwrap();
    let model = load_model(dir.join("two_arms.toml")).unwrap().model;
    assert_eq!(
        model.joint_names().collect::<Vec<_>>(),
        ["left_shoulder", "right_shoulder"]
    );
    // The robots' base links merge into the spacecraft: 100 + 2 + 2 kg there.
    assert!((model.bodies()[0].inertia.mass - 104.0).abs() < 1e-12);
    // Joint origin = mount origin + the URDF's own origin.
    let o = model.joints()[1].origin.translation.vector;
    assert!((o - nalgebra::Vector3::new(1.0, -0.5, 0.1)).norm() < 1e-15);
    assert!(model.frame_index("right_tool").is_some());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_relative_mount_needs_a_file_and_a_missing_urdf_is_named() {
    let mounts = "[[mount]]\nurdf = \"arm.urdf\"\nparent = \"spacecraft\"\n";
    let err = load_toml_str(&spacecraft(mounts), "inline.toml").unwrap_err();
    assert!(
        matches!(err.problem(), Some(Problem::RelativeMountPath(_))),
        "{err}"
    );
    assert!(err.to_string().contains("mount 'arm.urdf'"), "{err}");
    let mounts = "[[mount]]\nurdf = \"/nonexistent/arm.urdf\"\nparent = \"spacecraft\"\n";
    let err = load_toml_str(&spacecraft(mounts), "inline.toml").unwrap_err();
    assert!(err.to_string().contains("/nonexistent/arm.urdf"), "{err}");
}
