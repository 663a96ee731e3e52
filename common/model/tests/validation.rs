//! Every validation rule has a test that checks the message names the file, the element and
//! the problem.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions unwrap too

use edm_model::{LoadOptions, ModelWarning, Problem, load_toml_str, load_urdf_str};

const SPACECRAFT: &str = r#"
[[link]]
name = "spacecraft"
mass_kg = 100.0
inertia_kg_m2 = { xx = 10.0, yy = 10.0, zz = 10.0 }
"#;

fn arm(link: &str, joint: &str) -> String {
    format!(
        "[model]\nname = \"test\"\n{SPACECRAFT}\n[[link]]\nname = \"link1\"\n{link}\n\n[[joint]]\nname = \"joint1\"\nparent = \"spacecraft\"\nchild = \"link1\"\n{joint}\n"
    )
}

const GOOD_LINK: &str =
    "mass_kg = 2.0\ncom_m = [0.5, 0.0, 0.0]\ninertia_kg_m2 = { xx = 0.01, yy = 0.2, zz = 0.2 }";
const GOOD_JOINT: &str = "type = \"revolute\"\naxis = [0.0, 0.0, 1.0]";

/// Loads TOML text that must fail; returns the message and the problem.
fn toml_error(text: &str) -> (String, Problem) {
    let err = load_toml_str(text, "bad.toml").expect_err("the model must be rejected");
    let message = err.to_string();
    assert!(message.starts_with("bad.toml"), "names the file: {message}");
    let problem = err
        .problem()
        .cloned()
        .unwrap_or_else(|| panic!("a validation error: {message}"));
    (message, problem)
}

fn urdf_error(text: &str) -> (String, Problem) {
    let err = load_urdf_str(text, "bad.urdf").expect_err("the model must be rejected");
    let message = err.to_string();
    assert!(message.starts_with("bad.urdf"), "names the file: {message}");
    let problem = err
        .problem()
        .cloned()
        .unwrap_or_else(|| panic!("a validation error: {message}"));
    (message, problem)
}

#[test]
fn a_valid_arm_loads() {
    let out = load_toml_str(&arm(GOOD_LINK, GOOD_JOINT), "good.toml").unwrap();
    assert_eq!(out.model.dof(), 1);
    assert!(physical(&out).is_empty());
}

#[test]
fn negative_link_mass() {
    let (msg, p) = toml_error(&arm(
        "mass_kg = -2.0\ninertia_kg_m2 = { xx = 0.1, yy = 0.1, zz = 0.1 }",
        GOOD_JOINT,
    ));
    assert_eq!(p, Problem::NegativeMass(-2.0));
    assert!(
        msg.contains("link 'link1'") && msg.contains("negative"),
        "{msg}"
    );
    assert!(msg.contains("bad.toml:"), "with a line number: {msg}");
}

#[test]
fn zero_total_mass() {
    let text = "[model]\nname = \"t\"\n[[link]]\nname = \"spacecraft\"\n[[link]]\nname = \"l1\"\n[[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"spacecraft\"\nchild = \"l1\"\n";
    let (msg, p) = toml_error(text);
    assert_eq!(p, Problem::NonPositiveTotalMass(0.0));
    assert!(
        msg.contains("model 't'") && msg.contains("total mass"),
        "{msg}"
    );
}

#[test]
fn non_symmetric_inertia() {
    let link =
        "mass_kg = 2.0\ninertia_kg_m2 = [[0.2, 0.05, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.2]]";
    let (msg, p) = toml_error(&arm(link, GOOD_JOINT));
    assert!(matches!(p, Problem::NonSymmetricInertia { .. }), "{p:?}");
    assert!(
        msg.contains("link 'link1'") && msg.contains("not symmetric"),
        "{msg}"
    );
}

#[test]
fn impossible_inertias_warn_by_default_and_the_error_policy_refuses_them() {
    let strict = LoadOptions {
        strict: true,
        ..LoadOptions::default()
    };
    for (link, kind, amount) in [
        (
            "mass_kg = 2.0\ninertia_kg_m2 = { xx = 0.2, yy = -0.1, zz = 0.2 }",
            "negative by",
            "1.000e-1",
        ),
        (
            "mass_kg = 2.0\ninertia_kg_m2 = { xx = 0.1, yy = 0.1, zz = 0.3 }",
            "triangle inequality",
            "1.000e-1",
        ),
    ] {
        let text = arm(link, GOOD_JOINT);
        // Default: loads, with a warning naming the link and by how much.
        let out = load_toml_str(&text, "cad.toml").unwrap();
        assert_eq!(physical(&out).len(), 1, "{:?}", out.warnings);
        let w = physical(&out)[0].to_string();
        assert!(
            w.contains("cad.toml:") && w.contains("link 'link1'") && w.contains(kind),
            "{w}"
        );
        assert!(w.contains(amount), "states by how much: {w}");
        // Strict: refused, naming the link.
        let desc = edm_model::format_toml::parse(&text, "bad.toml").unwrap();
        let err = edm_model::build::build_model_with(&desc, &strict).unwrap_err();
        assert!(
            matches!(err.problem(), Some(Problem::ImpossibleInertia(_))),
            "{err}"
        );
        let msg = err.to_string();
        assert!(msg.contains("link 'link1'") && msg.contains(kind), "{msg}");
    }
}

#[test]
fn degenerate_link_inertias_load_without_a_word() {
    // A thin rod (a zero moment) and round-off negative moments, as in real URDFs.
    for link in [
        "mass_kg = 2.0\ncom_m = [0.5, 0.0, 0.0]\ninertia_kg_m2 = { xx = 0.0, yy = 0.2, zz = 0.2 }",
        "mass_kg = 0.1\ncom_m = [0.5, 0.0, 0.0]\ninertia_kg_m2 = { xx = -2.2e-22, yy = 3e-6, zz = 3e-6 }",
    ] {
        let out = load_toml_str(&arm(link, GOOD_JOINT), "thin.toml").unwrap();
        assert!(physical(&out).is_empty(), "{:?}", out.warnings);
        assert_eq!(out.model.dof(), 1);
    }
}

#[test]
fn zero_joint_axis() {
    let (msg, p) = toml_error(&arm(
        GOOD_LINK,
        "type = \"revolute\"\naxis = [0.0, 0.0, 0.0]",
    ));
    assert_eq!(p, Problem::ZeroAxis);
    assert!(
        msg.contains("joint 'joint1'") && msg.contains("axis is zero"),
        "{msg}"
    );
}

#[test]
fn unknown_joint_type_in_toml_and_urdf() {
    let (msg, p) = toml_error(&arm(
        GOOD_LINK,
        "type = \"revolut\"\naxis = [0.0, 0.0, 1.0]",
    ));
    assert_eq!(p, Problem::UnknownJointType("revolut".into()));
    assert!(
        msg.contains("joint 'joint1'") && msg.contains("unknown joint type 'revolut'"),
        "{msg}"
    );
    let urdf = urdf_arm("twisty", "<axis xyz=\"0 0 1\"/>");
    let (msg, p) = urdf_error(&urdf);
    assert_eq!(p, Problem::UnknownJointType("twisty".into()));
    assert!(
        msg.contains("bad.urdf:") && msg.contains("joint 'joint1'"),
        "{msg}"
    );
}

#[test]
fn planar_and_floating_joints_are_not_supported_in_the_arm() {
    for t in ["planar", "floating", "spherical"] {
        let (msg, p) = urdf_error(&urdf_arm(t, "<axis xyz=\"0 0 1\"/>"));
        assert_eq!(p, Problem::UnsupportedJointType(t.into()));
        assert!(
            msg.contains("joint 'joint1'") && msg.contains("not supported inside the arm"),
            "{msg}"
        );
        let (_, p) = toml_error(&arm(GOOD_LINK, &format!("type = \"{t}\"")));
        assert_eq!(p, Problem::UnsupportedJointType(t.into()));
    }
}

#[test]
fn duplicate_names() {
    let text = format!(
        "{}\n[[link]]\nname = \"link1\"\n",
        arm(GOOD_LINK, GOOD_JOINT)
    );
    let (msg, p) = toml_error(&text);
    assert_eq!(p, Problem::DuplicateName("link1".into()));
    assert!(
        msg.contains("link 'link1'") && msg.contains("declared more than once"),
        "{msg}"
    );
    let text = format!(
        "{}\n[[link]]\nname = \"link2\"\n[[joint]]\nname = \"joint1\"\ntype = \"fixed\"\nparent = \"link1\"\nchild = \"link2\"\n",
        arm(GOOD_LINK, GOOD_JOINT)
    );
    let (msg, p) = toml_error(&text);
    assert_eq!(p, Problem::DuplicateName("joint1".into()));
    assert!(msg.contains("joint 'joint1'"), "{msg}");
}

#[test]
fn a_link_with_two_parents() {
    let text = format!(
        "{}\n[[link]]\nname = \"link2\"\n[[joint]]\nname = \"joint2\"\ntype = \"fixed\"\nparent = \"link2\"\nchild = \"link1\"\n",
        arm(GOOD_LINK, GOOD_JOINT)
    );
    let (msg, p) = toml_error(&text);
    assert!(
        matches!(&p, Problem::TwoParents { link, .. } if link == "link1"),
        "{p:?}"
    );
    assert!(
        msg.contains("joint 'joint2'") && msg.contains("two parents"),
        "{msg}"
    );
}

#[test]
fn a_cycle() {
    // spacecraft is a root; link1 ↔ link2 form a cycle hanging nowhere.
    let text = format!(
        "[model]\nname = \"t\"\n{SPACECRAFT}\n[[link]]\nname = \"link0\"\n{GOOD_LINK}\n[[joint]]\nname = \"j0\"\ntype = \"revolute\"\nparent = \"spacecraft\"\nchild = \"link0\"\n\
         [[link]]\nname = \"link1\"\n[[link]]\nname = \"link2\"\n\
         [[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"link1\"\nchild = \"link2\"\n\
         [[joint]]\nname = \"j2\"\ntype = \"revolute\"\nparent = \"link2\"\nchild = \"link1\"\n"
    );
    let (msg, p) = toml_error(&text);
    assert!(
        matches!(&p, Problem::Cycle(links) if links.contains(&"link1".to_string())),
        "{p:?}"
    );
    assert!(msg.contains("cycle"), "{msg}");
    // A loop through the root itself leaves no root at all.
    let text = format!(
        "[model]\nname = \"t\"\n{SPACECRAFT}\n[[link]]\nname = \"link1\"\n{GOOD_LINK}\n\
         [[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"spacecraft\"\nchild = \"link1\"\n\
         [[joint]]\nname = \"j2\"\ntype = \"revolute\"\nparent = \"link1\"\nchild = \"spacecraft\"\n"
    );
    let (msg, p) = toml_error(&text);
    assert!(matches!(p, Problem::Cycle(_)), "{p:?}");
    assert!(msg.contains("cycle"), "{msg}");
}

#[test]
fn several_roots() {
    let text = format!(
        "{}\n[[link]]\nname = \"stray\"\nmass_kg = 1.0\n",
        arm(GOOD_LINK, GOOD_JOINT)
    );
    let (msg, p) = toml_error(&text);
    assert_eq!(
        p,
        Problem::SeveralRoots(vec!["spacecraft".into(), "stray".into()])
    );
    assert!(
        msg.contains("link 'stray'") && msg.contains("several root links"),
        "{msg}"
    );
}

#[test]
fn an_unknown_link_or_end_effector() {
    let text = format!(
        "[model]\nname = \"t\"\n{SPACECRAFT}\n[[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"spacecraft\"\nchild = \"nowhere\"\n"
    );
    let (msg, p) = toml_error(&text);
    assert_eq!(p, Problem::UnknownLink("nowhere".into()));
    assert!(msg.contains("joint 'j1'"), "{msg}");
    let text = arm(GOOD_LINK, GOOD_JOINT).replace(
        "name = \"test\"",
        "name = \"test\"\nend_effector = \"gripper\"",
    );
    let (msg, p) = toml_error(&text);
    assert_eq!(
        p,
        Problem::UnknownEndEffector {
            name: "gripper".into(),
            frames: vec!["spacecraft".into(), "link1".into()],
        }
    );
    assert!(msg.contains("end_effector 'gripper'"), "{msg}");
    assert!(msg.contains("its frames: spacecraft, link1"), "{msg}");
}

#[test]
fn no_movable_joint() {
    let (msg, p) = toml_error(&arm(GOOD_LINK, "type = \"fixed\""));
    assert_eq!(p, Problem::NoJoints);
    assert!(msg.contains("no movable joint"), "{msg}");
}

#[test]
fn reversed_or_non_positive_limits() {
    let (msg, p) = toml_error(&arm(
        GOOD_LINK,
        "type = \"revolute\"\naxis = [0.0, 0.0, 1.0]\nposition_min = 1.0\nposition_max = -1.0",
    ));
    assert_eq!(
        p,
        Problem::ReversedLimits {
            lower: 1.0,
            upper: -1.0
        }
    );
    assert!(
        msg.contains("joint 'joint1'") && msg.contains("reversed"),
        "{msg}"
    );
    let (_, p) = toml_error(&arm(
        GOOD_LINK,
        "type = \"revolute\"\naxis = [0.0, 0.0, 1.0]\nvelocity_max = 0.0",
    ));
    assert_eq!(
        p,
        Problem::NonPositiveLimit {
            what: "velocity",
            value: 0.0
        }
    );
}

#[test]
fn syntax_errors_and_unknown_keys_name_the_file() {
    let err = load_toml_str(
        "[model]\nname = \"t\"\n[[link]]\nname = \"a\"\nmass = 3.0\n",
        "bad.toml",
    )
    .unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.starts_with("bad.toml") && msg.contains("mass"),
        "unknown key named: {msg}"
    );
    let err = load_urdf_str("<robot name=\"x\"><link name=\"a\"></robot>", "bad.urdf").unwrap_err();
    assert!(err.to_string().starts_with("bad.urdf"), "{err}");
}

fn urdf_arm(joint_type: &str, extra: &str) -> String {
    format!(
        r#"<robot name="r">
  <link name="spacecraft"><inertial><mass value="100"/><inertia ixx="10" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/></inertial></link>
  <link name="link1"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="joint1" type="{joint_type}">
    <parent link="spacecraft"/><child link="link1"/>{extra}
  </joint>
</robot>"#
    )
}

#[test]
fn urdf_visuals_gazebo_and_transmissions_are_ignored_and_mimic_warns() {
    let text = r#"<robot name="r">
  <link name="spacecraft">
    <inertial><mass value="100"/><inertia ixx="10" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/></inertial>
    <visual><geometry><mesh filename="package://x/meshes/base.dae"/></geometry></visual>
    <collision><geometry><box size="1 1 1"/></geometry></collision>
  </link>
  <link name="finger1"><inertial><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="finger2"><inertial><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="dummy"/>
  <joint name="f1" type="prismatic"><parent link="spacecraft"/><child link="finger1"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="10" velocity="0.2"/></joint>
  <joint name="f2" type="prismatic"><parent link="spacecraft"/><child link="finger2"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="10" velocity="0.2"/><mimic joint="f1"/></joint>
  <joint name="d" type="fixed"><parent link="finger1"/><child link="dummy"/><origin xyz="0 0 0.05"/></joint>
  <transmission name="t1"><type>transmission_interface/SimpleTransmission</type><joint name="f1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint></transmission>
  <gazebo reference="finger1"><material>Gazebo/Grey</material></gazebo>
</robot>"#;
    let out = load_urdf_str(text, "gripper.urdf").unwrap();
    assert_eq!(out.model.dof(), 2);
    assert_eq!(physical(&out).len(), 1);
    let ModelWarning::MimicLoadedAsIndependent { at, mimics } = &physical(&out)[0] else {
        panic!("a mimic warning: {:?}", out.warnings);
    };
    assert_eq!(mimics, "f1");
    assert!(physical(&out)[0].to_string().contains("joint 'f2'") && at.line.is_some());
    // The merged dummy link keeps its frame, on finger1's body, 5 cm up.
    let frame = &out.model.frames()[out.model.frame_index("dummy").unwrap()];
    assert_eq!(out.model.bodies()[frame.body].name, "finger1");
    assert!((frame.placement.translation.vector.z - 0.05).abs() < 1e-15);
    // Limits survive; the default end effector is the tip of the longest chain.
    assert_eq!(out.model.joints()[0].limits.position, Some((0.0, 0.04)));
    assert_eq!(out.model.frames()[out.model.end_effector()].name, "dummy");
}

#[test]
fn thirty_two_joint_trees_load() {
    // Two 16-joint arms on one spacecraft.
    let mut s = format!("[model]\nname = \"tree\"\n{SPACECRAFT}\n");
    for arm in ["a", "b"] {
        for i in 1..=16 {
            let parent = if i == 1 {
                "spacecraft".to_string()
            } else {
                format!("{arm}{}", i - 1)
            };
            s += &format!(
                "[[link]]\nname = \"{arm}{i}\"\n{GOOD_LINK}\n[[joint]]\nname = \"{arm}j{i}\"\ntype = \"revolute\"\nparent = \"{parent}\"\nchild = \"{arm}{i}\"\norigin_xyz_m = [0.5, 0.0, 0.0]\naxis = [0.0, {}, 1.0]\n",
                i % 2
            );
        }
    }
    let model = load_toml_str(&s, "tree.toml").unwrap().model;
    assert_eq!(model.dof(), 32);
    // Depth-first order: arm a's joints, then arm b's; b1 hangs from the spacecraft.
    assert_eq!(model.joints()[16].name, "bj1");
    assert_eq!(model.joints()[16].parent, 0);
    assert_eq!(model.subtree_end(1), 17);
}

/// The warnings about the model itself, without those about its end-effector choice.
fn physical(out: &edm_model::BuildOutput) -> Vec<ModelWarning> {
    out.warnings
        .iter()
        .filter(|w| !w.is_end_effector_choice())
        .cloned()
        .collect()
}
