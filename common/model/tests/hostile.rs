//! Hostile and generated input for the model loaders: every size a user controls has a
//! limit with a clear error, nothing recurses on the input's depth, nothing that is not
//! kinematics or inertia can stop a URDF load, and seeded random files (valid ones mutated
//! byte by byte, number by number) end in a model or an error, never a panic.
#![allow(clippy::unwrap_used)]

use edm_model::{LoadOptions, MAX_LINKS, ModelWarning, Problem, load_toml_str, load_urdf_str};
use edm_testkit::random::Seeded;

const LINK: &str = r#"<inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;

/// A URDF chain of `links` links; every `movable_every`-th joint is revolute, the rest fixed.
fn urdf_chain(links: usize, movable_every: usize) -> String {
    let mut s = String::from("<robot name=\"chain\">\n<link name=\"l0\">");
    s += LINK;
    s += "</link>\n";
    for i in 1..links {
        let kind = if i % movable_every == 0 || i == 1 {
            "revolute"
        } else {
            "fixed"
        };
        s += &format!(
            "<link name=\"l{i}\">{LINK}</link>\n<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"1 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
            i - 1
        );
    }
    s + "</robot>\n"
}

fn toml_chain(links: usize, movable_every: usize) -> String {
    let mut s = String::from(
        "[model]\nname = \"chain\"\n[[link]]\nname = \"l0\"\nmass_kg = 1.0\ninertia_kg_m2 = { xx = 0.1, yy = 0.1, zz = 0.1 }\n",
    );
    for i in 1..links {
        let kind = if i % movable_every == 0 || i == 1 {
            "revolute"
        } else {
            "fixed"
        };
        s += &format!(
            "[[link]]\nname = \"l{i}\"\nmass_kg = 1.0\ncom_m = [0.5, 0.0, 0.0]\ninertia_kg_m2 = {{ xx = 0.01, yy = 0.1, zz = 0.1 }}\n[[joint]]\nname = \"j{i}\"\ntype = \"{kind}\"\nparent = \"l{}\"\nchild = \"l{i}\"\norigin_xyz_m = [1.0, 0.0, 0.0]\naxis = [0.0, 0.0, 1.0]\n",
            i - 1
        );
    }
    s
}

#[test]
fn a_ten_thousand_link_chain_loads_without_recursion_and_more_is_refused() {
    // 10 000 links deep (the old recursive builder overflowed the stack near 12 000).
    let out = load_urdf_str(&urdf_chain(MAX_LINKS, 11), "deep.urdf").unwrap();
    assert_eq!(out.model.bodies().len(), out.model.dof() + 1);
    assert_eq!(out.model.dof(), MAX_LINKS / 11 + 1);
    let out = load_toml_str(&toml_chain(MAX_LINKS, 11), "deep.toml").unwrap();
    assert_eq!(out.model.dof(), MAX_LINKS / 11 + 1);
    for (text, file) in [
        (urdf_chain(12_000, 11), "big.urdf"),
        (toml_chain(12_000, 11), "big.toml"),
    ] {
        let (err, what) = if file.ends_with("urdf") {
            (load_urdf_str(&text, file), "<link> tags")
        } else {
            (load_toml_str(&text, file), "links")
        };
        let err = err.unwrap_err();
        assert_eq!(
            err.problem(),
            Some(&Problem::TooMany {
                what,
                count: 12_000,
                limit: MAX_LINKS
            }),
            "{err}"
        );
        assert!(err.to_string().starts_with(file), "{err}");
    }
    // Too many movable joints (the kernel's matrices grow with their square).
    let err = load_urdf_str(&urdf_chain(2_000, 1), "wide.urdf").unwrap_err();
    assert!(
        matches!(
            err.problem(),
            Some(Problem::TooMany {
                what: "movable joints",
                ..
            })
        ),
        "{err}"
    );
}

#[test]
fn a_hundred_thousand_link_urdf_is_refused_with_the_limit() {
    let err = load_urdf_str(&urdf_chain(100_000, 100), "huge.urdf").unwrap_err();
    assert!(
        matches!(err.problem(), Some(Problem::TooMany { count: 100_000, .. })),
        "{err}"
    );
}

#[test]
fn deep_nesting_and_unknown_elements_cannot_stop_a_urdf_load() {
    let nested = "<a>".repeat(30_000) + &"</a>".repeat(30_000);
    let text = format!(
        r#"<robot name="r">
  <link name="base">{LINK}
    <visual><geometry><mesh/></geometry>{nested}</visual>
    <collision><geometry><cylinder/></geometry></collision>
    <sensor name="s" type="camera"><camera><image width="x"/></camera></sensor>
  </link>
  <link name="arm">{LINK}<visual><geometry><mesh filename=""/><box/></geometry><material/></visual></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1"/><dynamics damping="lots"/><calibration rising="?"/><safety_controller/></joint>
  <transmission name="t"><joint name="j"/><actuator/></transmission>
  <gazebo><plugin filename="x.so"><anything/></plugin></gazebo>
  <custom_vendor_tag attr="1"/>
</robot>"#
    );
    let out = load_urdf_str(&text, "cad.urdf").unwrap();
    assert_eq!(out.model.dof(), 1);
    assert!(physical(&out).is_empty(), "{:?}", out.warnings);
}

#[test]
fn axes_are_normalised_by_direction_whatever_their_scale() {
    for (axis, expect) in [
        ("0 0 1e200", [0.0, 0.0, 1.0]),
        ("1e-300 0 0", [1.0, 0.0, 0.0]),
        ("3 0 4", [0.6, 0.0, 0.8]),
    ] {
        let text = format!(
            r#"<robot name="r"><link name="b">{LINK}</link><link name="a">{LINK}</link>
<joint name="j" type="continuous"><parent link="b"/><child link="a"/><axis xyz="{axis}"/></joint></robot>"#
        );
        let model = load_urdf_str(&text, "axis.urdf").unwrap().model;
        let a = model.joints()[0].axis;
        for k in 0..3 {
            assert!((a[k] - expect[k]).abs() < 1e-15, "{axis}: {a:?}");
        }
    }
}

fn toml_arm(joint_extra: &str, link_extra: &str) -> String {
    format!(
        "[model]\nname = \"t\"\n[[link]]\nname = \"base\"\nmass_kg = 10.0\ninertia_kg_m2 = {{ xx = 1.0, yy = 1.0, zz = 1.0 }}\n[[link]]\nname = \"arm\"\n{link_extra}\n[[joint]]\nname = \"j\"\ntype = \"revolute\"\nparent = \"base\"\nchild = \"arm\"\n{joint_extra}\n"
    )
}

const ARM_LINK: &str =
    "mass_kg = 1.0\ncom_m = [0.5, 0.0, 0.0]\ninertia_kg_m2 = { xx = 0.01, yy = 0.1, zz = 0.1 }";

#[test]
fn wrong_models_once_accepted_silently_are_errors() {
    let cases: [(String, &str); 6] = [
        (
            toml_arm("axis = [0.0, 0.0, 1.0, 5.0]", ARM_LINK),
            "3 numbers",
        ),
        (toml_arm("axis = [0.0, 1.0]", ARM_LINK), "3 numbers"),
        (
            toml_arm("position_min = -1.0", ARM_LINK),
            "lower position limit is given without the upper one",
        ),
        (
            toml_arm("position_max = 1.0", ARM_LINK),
            "upper position limit is given without the lower one",
        ),
        (
            toml_arm("", "mass_kg = 1.0\ninertia_kg_m2 = [1.0, 2.0, 3.0]"),
            "3×3 matrix",
        ),
        (
            toml_arm("origin_xyz_m = [1.0, 2.0, 3.0, 4.0]", ARM_LINK),
            "3 numbers",
        ),
    ];
    for (text, expected) in cases {
        let err = load_toml_str(&text, "bad.toml").unwrap_err().to_string();
        assert!(
            err.starts_with("bad.toml") && err.contains(expected),
            "{err}"
        );
    }
    for (axis, expected) in [
        ("0 0 1 0", "more were given"),
        ("0 1", "three numbers"),
        ("0 x 1", "three numbers"),
    ] {
        let text = format!(
            r#"<robot name="r"><link name="b">{LINK}</link><link name="a">{LINK}</link>
<joint name="j" type="continuous"><parent link="b"/><child link="a"/><axis xyz="{axis}"/></joint></robot>"#
        );
        let err = load_urdf_str(&text, "bad.urdf").unwrap_err().to_string();
        assert!(
            err.starts_with("bad.urdf:2: joint 'j'")
                && err.contains("<axis> xyz")
                && err.contains(expected),
            "{err}"
        );
    }
    // A mimic of a joint that does not exist: a warning of its own (real robots have it,
    // Pinocchio loads them); strict loading refuses it.
    let text = toml_arm("mimic = \"ghost\"", ARM_LINK);
    let out = load_toml_str(&text, "m.toml").unwrap();
    assert!(
        matches!(&physical(&out)[..], [ModelWarning::MimicOfUnknownJoint { mimics, .. }] if mimics == "ghost"),
        "{:?}",
        out.warnings
    );
    let d = edm_model::format_toml::parse(&text, "m.toml").unwrap();
    let strict = LoadOptions {
        strict: true,
        ..LoadOptions::default()
    };
    let err = edm_model::build::build_model_with(&d, &strict).unwrap_err();
    assert_eq!(
        err.problem(),
        Some(&Problem::UnknownMimicJoint("ghost".into()))
    );
}

#[test]
fn impossible_inertias_are_repaired_on_request_and_massless_joints_warn() {
    let text = toml_arm(
        "",
        "mass_kg = 1.0\ncom_m = [0.5, 0.0, 0.0]\ninertia_kg_m2 = { xx = 0.1, yy = 0.1, zz = 0.3 }",
    );
    let d = edm_model::format_toml::parse(&text, "cad.toml").unwrap();
    let balance = LoadOptions {
        balance_inertia: true,
        ..LoadOptions::default()
    };
    let out = edm_model::build::build_model_with(&d, &balance).unwrap();
    assert!(
        matches!(
            &physical(&out)[..],
            [ModelWarning::ImpossibleInertia { balanced: true, .. }]
        ),
        "{:?}",
        out.warnings
    );
    // The arm body: mean moment 0.5/3 about its centre of mass, on every axis.
    let i = out.model.bodies()[1].inertia.inertia_com;
    assert!(
        (i - nalgebra::Matrix3::identity() * (0.5 / 3.0)).norm() < 1e-15,
        "{i}"
    );
    // Strict + balance: the repair was asked for, so it loads.
    let both = LoadOptions {
        strict: true,
        balance_inertia: true,
        ..LoadOptions::default()
    };
    assert!(edm_model::build::build_model_with(&d, &both).is_ok());

    // A massless link on a joint: loads (Z2 needs only A), with a warning naming the joint.
    let text = toml_arm("", "");
    let out = load_toml_str(&text, "massless.toml").unwrap();
    let w: Vec<String> = physical(&out).iter().map(ToString::to_string).collect();
    assert!(
        w.len() == 1 && w[0].contains("joint 'j'") && w[0].contains("no inertia about its axis"),
        "{w:?}"
    );
}

const VALID_URDF: &str = r#"<?xml version="1.0"?>
<robot name="r">
  <link name="base"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="l1"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0" rpy="0 0.3 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.5"/></joint>
</robot>
"#;

const VALID_TOML: &str = "[model]\nname = \"t\"\n[[link]]\nname = \"base\"\nmass_kg = 10.0\ninertia_kg_m2 = { xx = 1.0, yy = 1.0, zz = 1.0 }\n[[link]]\nname = \"l1\"\nmass_kg = 1.0\ncom_m = [0.5, 0.0, 0.0]\ninertia_kg_m2 = [[0.01, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]]\n[[joint]]\nname = \"j1\"\ntype = \"revolute\"\nparent = \"base\"\nchild = \"l1\"\norigin_xyz_m = [1.0, 0.0, 0.0]\naxis = [0.0, 0.0, 1.0]\nposition_min = -1.0\nposition_max = 1.0\n";

/// Replacement tokens a mutation splices in: numbers out of range, empty and broken values.
const TOKENS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0",
    "nan",
    "inf",
    "-1",
    "",
    " ",
    "1 2 3 4",
    "x",
    "\"",
    "<",
    ">",
    "</link>",
    "<a>",
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    "\n",
    "1e200 0 0",
    "0 0 0",
];

fn mutate(rng: &mut Seeded, text: &str) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for _ in 0..1 + rng.below(3) {
        let at = rng.below(s.len());
        let len = rng.below(8).min(s.len() - at);
        let token: Vec<char> = TOKENS[rng.below(TOKENS.len())].chars().collect();
        s.splice(at..at + len, token);
    }
    s.into_iter().collect()
}

/// Whatever comes out is finite: a model that loads has finite inertias and placements.
fn check_outcome(out: Result<edm_model::BuildOutput, edm_model::ModelError>, file: &str) {
    match out {
        Ok(out) => {
            for b in out.model.bodies() {
                let i = &b.inertia;
                assert!(i.mass.is_finite() && i.com.iter().all(|x| x.is_finite()));
                assert!(i.inertia_com.iter().all(|x| x.is_finite()));
            }
            for j in out.model.joints() {
                assert!(
                    j.axis.iter().all(|x| x.is_finite()) && (j.axis.norm() - 1.0).abs() < 1e-12
                );
                assert!(j.origin.translation.vector.iter().all(|x| x.is_finite()));
            }
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.starts_with(file), "names the file: {msg}");
            assert!(msg.len() < 2_000, "a short message: {msg}");
        }
    }
}

#[test]
fn generated_mutations_of_valid_files_load_or_fail_cleanly() {
    assert!(load_urdf_str(VALID_URDF, "gen.urdf").is_ok());
    assert!(load_toml_str(VALID_TOML, "gen.toml").is_ok());
    let mut rng = Seeded::new(0x5eed_0014);
    for _ in edm_testkit::fuzz::cases(1500) {
        check_outcome(
            load_urdf_str(&mutate(&mut rng, VALID_URDF), "gen.urdf"),
            "gen.urdf",
        );
        check_outcome(
            load_toml_str(&mutate(&mut rng, VALID_TOML), "gen.toml"),
            "gen.toml",
        );
    }
}

#[test]
fn generated_random_numbers_in_every_field_load_or_fail_cleanly() {
    let mut rng = Seeded::new(0x5eed_0015);
    let number = |rng: &mut Seeded| -> String {
        match rng.below(6) {
            0 => format!("{:e}", f64::from_bits(rng.word())),
            1 => format!("{}", (rng.word() % 2001) as f64 / 100.0 - 10.0),
            2 => "0".into(),
            3 => format!("1e{}", rng.below(617) as i32 - 308),
            4 => format!("-1e{}", rng.below(617) as i32 - 308),
            _ => format!("{}", rng.word() as f64 / u64::MAX as f64),
        }
    };
    for _ in edm_testkit::fuzz::cases(400) {
        let mut n = || number(&mut rng);
        let text = format!(
            r#"<robot name="g"><link name="b"><inertial><origin xyz="{} {} {}" rpy="{} {} {}"/><mass value="{}"/><inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial></link>
<link name="a"><inertial><mass value="{}"/><inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial></link>
<joint name="j" type="revolute"><parent link="b"/><child link="a"/><origin xyz="{} {} {}"/><axis xyz="{} {} {}"/><limit lower="{}" upper="{}" velocity="{}" effort="{}"/></joint></robot>"#,
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n(),
            n()
        );
        check_outcome(load_urdf_str(&text, "num.urdf"), "num.urdf");
    }
}

/// The warnings about the model itself, without those about its end-effector choice.
fn physical(out: &edm_model::BuildOutput) -> Vec<ModelWarning> {
    out.warnings
        .iter()
        .filter(|w| !w.is_end_effector_choice())
        .cloned()
        .collect()
}
