//! Which frame is the end effector: named by the file or the load option, found by the
//! tool-link convention, or guessed with a warning (`configs/README.md`, "The end effector").
#![allow(clippy::unwrap_used)]

use edm_model::{
    BuildOutput, EndEffectorChoice, LoadOptions, Model, ModelWarning, Problem, load_model,
    load_toml_str, load_urdf_str, load_urdf_str_with,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

const INERTIAL: &str = r#"<inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;

/// A planar two-link URDF (links 1 m long); `extra` adds links and joints.
fn two_link(extra: &str) -> String {
    format!(
        r#"<robot name="two">
  <link name="base"><inertial><mass value="100"/><inertia ixx="10" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/></inertial></link>
  <link name="link1">{INERTIAL}</link>
  <link name="link2">{INERTIAL}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>
  {extra}
</robot>"#
    )
}

/// A massless link `name` on a fixed joint from `parent`, `x` m along its x axis.
fn tool(name: &str, parent: &str, x: f64) -> String {
    format!(
        r#"<link name="{name}"/><joint name="{name}_fix" type="fixed"><parent link="{parent}"/><child link="{name}"/><origin xyz="{x} 0 0"/></joint>"#
    )
}

fn ee_name(out: &BuildOutput) -> &str {
    &out.model.frames()[out.model.end_effector()].name
}

fn ee_warnings(out: &BuildOutput) -> Vec<&ModelWarning> {
    out.warnings
        .iter()
        .filter(|w| w.is_end_effector_choice())
        .collect()
}

#[test]
fn a_urdf_without_a_tool_link_warns_that_its_end_effector_is_the_last_joint() {
    let out = load_urdf_str(&two_link(""), "two.urdf").unwrap();
    assert_eq!(ee_name(&out), "link2");
    assert_eq!(
        out.model.end_effector_choice(),
        EndEffectorChoice::LongestChain
    );
    assert!(!out.model.end_effector_choice().is_explicit());
    let [w] = ee_warnings(&out)[..] else {
        panic!("one end-effector warning: {:?}", out.warnings);
    };
    let ModelWarning::ImplicitEndEffector {
        frame,
        body,
        offset_m,
        ..
    } = w
    else {
        panic!("an implicit end effector: {w:?}");
    };
    assert_eq!((frame.as_str(), body.as_str()), ("link2", "link2"));
    assert_eq!(*offset_m, [0.0; 3]);
    let text = w.to_string();
    for part in [
        "two.urdf: model 'two'",
        "'link2'",
        "on its joint axis, not a tool point",
        "--ee-frame",
        "end_effector",
    ] {
        assert!(text.contains(part), "{part}: {text}");
    }
}

#[test]
fn a_tool_link_on_a_fixed_joint_is_the_end_effector_without_a_warning() {
    for name in [
        "tool0",
        "Tool0",
        "ee_link",
        "arm_tcp",
        "flange",
        "tip",
        "end_effector",
        "left_tool",
        "gripper_ee",
    ] {
        let out = load_urdf_str(&two_link(&tool(name, "link2", 1.0)), "t.urdf").unwrap();
        assert_eq!(ee_name(&out), name);
        assert_eq!(
            out.model.end_effector_choice(),
            EndEffectorChoice::Convention,
            "{name}"
        );
        assert!(out.warnings.is_empty(), "{name}: {:?}", out.warnings);
        // The tool point: on link 2's body, 1 m out.
        let f = &out.model.frames()[out.model.end_effector()];
        assert_eq!(out.model.bodies()[f.body].name, "link2");
        assert!((f.placement.translation.vector - Vector3::x()).norm() < 1e-15);
    }
    // Not tool names (a marker must be the whole name or follow a `_`), and a tool name on a
    // movable joint is a link, not a tool link.
    for name in ["tooling", "stip", "flanges", "tool0x"] {
        let out = load_urdf_str(&two_link(&tool(name, "link2", 1.0)), "t.urdf").unwrap();
        assert_eq!(
            out.model.end_effector_choice(),
            EndEffectorChoice::LongestChain,
            "{name}"
        );
        assert_eq!(ee_name(&out), name);
        assert_eq!(ee_warnings(&out).len(), 1, "{name}");
    }
    let moving_tip = two_link("").replace("link2", "tip");
    let out = load_urdf_str(&moving_tip, "t.urdf").unwrap();
    assert_eq!(
        out.model.end_effector_choice(),
        EndEffectorChoice::LongestChain
    );
}

#[test]
fn nested_tool_links_take_the_outermost_and_end_effector_outranks_the_others() {
    // ROS-Industrial: flange on the last link, tool0 on the flange.
    let extra = tool("flange", "link2", 1.0) + &tool("tool0", "flange", 0.1);
    let out = load_urdf_str(&two_link(&extra), "ur.urdf").unwrap();
    assert_eq!(ee_name(&out), "tool0");
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
    // Two tools on branches, but one is named end_effector: it wins, silently.
    let extra = tool("tool0", "link2", 1.0) + &tool("end_effector", "link1", 0.5);
    let out = load_urdf_str(&two_link(&extra), "t.urdf").unwrap();
    assert_eq!(ee_name(&out), "end_effector");
    assert_eq!(
        out.model.end_effector_choice(),
        EndEffectorChoice::Convention
    );
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
}

#[test]
fn several_tool_links_on_branches_warn_naming_them() {
    // A tool on link 1 and one on link 2: the longer chain (link 2's) is taken.
    let extra = tool("elbow_tool", "link1", 0.5) + &tool("tool0", "link2", 1.0);
    let out = load_urdf_str(&two_link(&extra), "two_tools.urdf").unwrap();
    assert_eq!(ee_name(&out), "tool0");
    assert_eq!(
        out.model.end_effector_choice(),
        EndEffectorChoice::Ambiguous
    );
    let [w] = ee_warnings(&out)[..] else {
        panic!("one end-effector warning: {:?}", out.warnings);
    };
    assert!(
        matches!(w, ModelWarning::AmbiguousEndEffector { chosen, candidates, .. }
            if chosen == "tool0" && candidates == &["elbow_tool", "tool0"]),
        "{w:?}"
    );
    let text = w.to_string();
    assert!(
        text.contains("two_tools.urdf")
            && text.contains("elbow_tool, tool0")
            && text.contains("using 'tool0'")
            && text.contains("--ee-frame"),
        "{text}"
    );
    // Two tools on the same link: ambiguous too (equal chains: the first declared).
    let extra = tool("a_tcp", "link2", 1.0) + &tool("b_tcp", "link2", 1.0);
    let out = load_urdf_str(&two_link(&extra), "t.urdf").unwrap();
    assert_eq!(ee_name(&out), "a_tcp");
    assert_eq!(
        out.model.end_effector_choice(),
        EndEffectorChoice::Ambiguous
    );
    // Strict loading concerns the physics: it does not refuse an end-effector guess.
    let strict = LoadOptions {
        strict: true,
        ..LoadOptions::default()
    };
    let out = load_urdf_str_with(&two_link(&extra), "t.urdf", &strict).unwrap();
    assert_eq!(ee_warnings(&out).len(), 1);
}

#[test]
fn the_load_option_chooses_and_an_unknown_name_is_refused_with_the_frames() {
    let extra = tool("elbow_tool", "link1", 0.5) + &tool("tool0", "link2", 1.0);
    let urdf = two_link(&extra);
    let choose = |name: &str| LoadOptions {
        end_effector: Some(name.into()),
        ..LoadOptions::default()
    };
    for name in ["elbow_tool", "link1", "tool0"] {
        let out = load_urdf_str_with(&urdf, "t.urdf", &choose(name)).unwrap();
        assert_eq!(ee_name(&out), name);
        assert_eq!(out.model.end_effector_choice(), EndEffectorChoice::Option);
        assert!(out.warnings.is_empty(), "{:?}", out.warnings);
    }
    let err = load_urdf_str_with(&urdf, "t.urdf", &choose("hand")).unwrap_err();
    let frames: Vec<String> = ["base", "link1", "link2", "elbow_tool", "tool0"]
        .map(String::from)
        .into();
    assert_eq!(
        err.problem(),
        Some(&Problem::UnknownEndEffector {
            name: "hand".into(),
            frames,
        })
    );
    let msg = err.to_string();
    assert!(
        msg.starts_with("t.urdf: end-effector option 'hand'")
            && msg.contains("its frames: base, link1, link2, elbow_tool, tool0"),
        "{msg}"
    );
    // The option overrides a TOML model's own end_effector too.
    let toml = toml_arm("end_effector = \"tip\"");
    let out = edm_model::build::build_model_with(
        &edm_model::format_toml::parse(&toml, "arm.toml").unwrap(),
        &choose("link1"),
    )
    .unwrap();
    assert_eq!(ee_name(&out), "link1");
}

/// A one-joint TOML arm with a massless `tip` link 1 m out; `model_extra` goes in `[model]`.
fn toml_arm(model_extra: &str) -> String {
    format!(
        "[model]\nname = \"arm\"\n{model_extra}\n[[link]]\nname = \"spacecraft\"\nmass_kg = 100.0\ninertia_kg_m2 = {{ xx = 10.0, yy = 10.0, zz = 10.0 }}\n\
         [[link]]\nname = \"link1\"\nmass_kg = 1.0\ncom_m = [0.5, 0.0, 0.0]\ninertia_kg_m2 = {{ xx = 0.001, yy = 0.1, zz = 0.1 }}\n\
         [[link]]\nname = \"tip\"\n\
         [[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"spacecraft\"\nchild = \"link1\"\naxis = [0.0, 0.0, 1.0]\n\
         [[joint]]\nname = \"tip_mount\"\ntype = \"fixed\"\nparent = \"link1\"\nchild = \"tip\"\norigin_xyz_m = [1.0, 0.0, 0.0]\n"
    )
}

#[test]
fn toml_models_name_their_end_effector_or_are_warned() {
    let out = load_toml_str(&toml_arm("end_effector = \"link1\""), "arm.toml").unwrap();
    assert_eq!(ee_name(&out), "link1");
    assert_eq!(out.model.end_effector_choice(), EndEffectorChoice::File);
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
    // No end_effector: the same convention (a fixed `tip`) …
    let out = load_toml_str(&toml_arm(""), "arm.toml").unwrap();
    assert_eq!(ee_name(&out), "tip");
    assert_eq!(
        out.model.end_effector_choice(),
        EndEffectorChoice::Convention
    );
    // … or a declared [[frame]] with a tool name …
    let text = toml_arm("").replace("\"tip\"", "\"stub\"")
        + "[[frame]]\nname = \"tcp\"\nlink = \"link1\"\nxyz_m = [1.1, 0.0, 0.0]\n";
    let out = load_toml_str(&text, "arm.toml").unwrap();
    assert_eq!(ee_name(&out), "tcp");
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
    // … else the implicit-choice warning.
    let text = toml_arm("").replace("\"tip\"", "\"stub\"");
    let out = load_toml_str(&text, "arm.toml").unwrap();
    assert_eq!(ee_name(&out), "stub");
    let [ModelWarning::ImplicitEndEffector { body, offset_m, .. }] = &ee_warnings(&out)[..] else {
        panic!("an implicit end effector: {:?}", out.warnings);
    };
    assert_eq!((body.as_str(), *offset_m), ("link1", [1.0, 0.0, 0.0]));
    assert!(
        out.warnings[0]
            .to_string()
            .contains("[1, 0, 0] m from the frame origin of link 'link1'"),
        "{}",
        out.warnings[0]
    );
}

#[test]
fn built_in_models_name_their_end_effector_and_load_without_warnings() {
    for name in edm_model::builtin::names() {
        let out = edm_model::builtin::resolve(name).unwrap();
        assert_eq!(
            out.model.end_effector_choice(),
            EndEffectorChoice::File,
            "{name}"
        );
        assert!(out.warnings.is_empty(), "{name}: {:?}", out.warnings);
    }
}

/// Forward kinematics, fixed base: every body's pose in the spacecraft frame at `q`.
fn body_poses(m: &Model, q: &[f64]) -> Vec<Isometry3<f64>> {
    let mut pose = vec![Isometry3::identity(); m.bodies().len()];
    for (j, joint) in m.joints().iter().enumerate() {
        let motion = if joint.kind.is_rotational() {
            Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&joint.axis, q[j]),
            )
        } else {
            Isometry3::translation(0.0, 0.0, 0.0)
                * Translation3::from(joint.axis.into_inner() * q[j])
        };
        pose[j + 1] = pose[joint.parent] * joint.origin * motion;
    }
    pose
}

/// The end effector's position in the spacecraft frame at `q` (m).
fn ee_position(m: &Model, q: &[f64]) -> Vector3<f64> {
    let f = &m.frames()[m.end_effector()];
    (body_poses(m, q)[f.body] * f.placement).translation.vector
}

/// A few configurations within ±2.5 rad (or m), not symmetric.
fn configurations(n: usize) -> Vec<Vec<f64>> {
    (0..4)
        .map(|k| {
            (0..n)
                .map(|j| 2.5 * ((k * 7 + j * 3 + 1) as f64).sin() * if k == 0 { 0.0 } else { 1.0 })
                .collect()
        })
        .collect()
}

#[test]
fn a_urdf_exported_from_a_built_in_names_the_same_end_effector_point() {
    for name in edm_model::builtin::names() {
        let toml = edm_model::builtin::resolve(name).unwrap().model;
        let d = edm_model::format_toml::parse(
            edm_model::builtin::text(name).unwrap(),
            &format!("{name}.toml"),
        )
        .unwrap();
        let urdf = edm_model::format_urdf::to_urdf_string(&d);
        let out = load_urdf_str(&urdf, &format!("{name}.urdf")).unwrap();
        assert!(out.warnings.is_empty(), "{name}: {:?}", out.warnings);
        assert_eq!(
            out.model.end_effector_choice(),
            EndEffectorChoice::Convention,
            "{name}"
        );
        for q in configurations(toml.dof()) {
            let (a, b) = (ee_position(&toml, &q), ee_position(&out.model, &q));
            assert!((a - b).norm() <= 1e-12, "{name} at {q:?}: {a} vs {b}");
        }
    }
    // dual_arm's two tools would be ambiguous in URDF: the export adds an `end_effector`
    // link at the left tool; the others need nothing added.
    let export = |name: &str| {
        edm_model::format_urdf::to_urdf_string(
            &edm_model::format_toml::parse(edm_model::builtin::text(name).unwrap(), "x.toml")
                .unwrap(),
        )
    };
    assert!(export("dual_arm").contains("<link name=\"end_effector\"/>"));
    assert!(!export("table2_three_link").contains("end_effector"));
}

#[test]
fn the_shipped_urdf_twins_name_the_same_end_effector_point() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/models");
    for name in edm_model::builtin::names() {
        let toml = load_model(dir.join(format!("{name}.toml"))).unwrap().model;
        let urdf = load_model(dir.join(format!("{name}.urdf"))).unwrap();
        // dual_arm.urdf has two tools (warned, the longest chain's: the left one).
        let expected = if name == "dual_arm" {
            EndEffectorChoice::Ambiguous
        } else {
            EndEffectorChoice::Convention
        };
        assert_eq!(urdf.model.end_effector_choice(), expected, "{name}");
        for q in configurations(toml.dof()) {
            let (a, b) = (ee_position(&toml, &q), ee_position(&urdf.model, &q));
            assert!((a - b).norm() <= 1e-12, "{name} at {q:?}: {a} vs {b}");
        }
    }
}

#[test]
fn a_toml_that_mounts_a_urdf_names_the_end_effector() {
    let dir = std::env::temp_dir().join(format!("edm-ee-mount-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("arm.urdf"),
        two_link("").replace("\"base\"", "\"arm_base\""),
    )
    .unwrap();
    let wrapper = |model_extra: &str| {
        format!(
            "[model]\nname = \"mounted\"\n{model_extra}\n[[link]]\nname = \"spacecraft\"\nmass_kg = 100.0\ninertia_kg_m2 = {{ xx = 10.0, yy = 10.0, zz = 10.0 }}\n\
             [[link]]\nname = \"left_tool\"\n\
             [[joint]]\nname = \"left_tool_mount\"\ntype = \"fixed\"\nparent = \"left_link2\"\nchild = \"left_tool\"\norigin_xyz_m = [1.0, 0.0, 0.0]\n\
             [[mount]]\nurdf = \"arm.urdf\"\nparent = \"spacecraft\"\nname_prefix = \"left_\"\n"
        )
    };
    // The wrapper adds a tool link to the URDF's last link and names it.
    std::fs::write(
        dir.join("named.toml"),
        wrapper("end_effector = \"left_tool\""),
    )
    .unwrap();
    let out = load_model(dir.join("named.toml")).unwrap();
    assert_eq!(ee_name(&out), "left_tool");
    assert_eq!(out.model.end_effector_choice(), EndEffectorChoice::File);
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
    let f = &out.model.frames()[out.model.end_effector()];
    assert_eq!(out.model.bodies()[f.body].name, "left_link2");
    // An unknown name in the wrapper is refused at its line, with the frames.
    std::fs::write(
        dir.join("wrong.toml"),
        wrapper("end_effector = \"left_tool0\""),
    )
    .unwrap();
    let msg = load_model(dir.join("wrong.toml")).unwrap_err().to_string();
    assert!(
        msg.contains("wrong.toml:3: end_effector 'left_tool0'")
            && msg.contains(
                "its frames: spacecraft, left_tool, left_arm_base, left_link1, left_link2"
            ),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
