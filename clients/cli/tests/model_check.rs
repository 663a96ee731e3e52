//! `edm model check` says which frame is the end effector, where it is and whether the model
//! named it; `--ee-frame` chooses one and an unknown name is refused with the frames.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::Command;

fn edm(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_edm"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8(o.stdout).unwrap(),
        String::from_utf8(o.stderr).unwrap(),
    )
}

fn shipped(file: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs/models")
        .join(file)
        .display()
        .to_string()
}

/// A two-link URDF without a tool link: its default end effector is the elbow's frame.
fn two_link_urdf(test: &str) -> String {
    let dir = std::env::temp_dir().join(format!("edm-model-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("two_link_{test}.urdf"));
    let inertial = r#"<inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;
    std::fs::write(
        &path,
        format!(
            r#"<robot name="two">
  <link name="base"><inertial><mass value="100"/><inertia ixx="10" ixy="0" ixz="0" iyy="10" iyz="0" izz="10"/></inertial></link>
  <link name="link1">{inertial}</link>
  <link name="link2">{inertial}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>
</robot>"#
        ),
    )
    .unwrap();
    path.display().to_string()
}

#[test]
fn check_prints_the_end_effector_its_link_offset_and_choice() {
    let (ok, out, err) = edm(&["model", "check", "table2_three_link"]);
    assert!(ok, "{err}");
    assert!(
        out.contains(
            "end effector 'tip' on link 'link3', [1.000000, 0.000000, 0.000000] m from its frame \
             origin (explicit; model file)"
        ),
        "{out}"
    );
    assert!(
        !err.contains("end effector"),
        "no warning for a built-in: {err}"
    );

    let (ok, out, _) = edm(&["model", "check", "table2_three_link", "--format", "json"]);
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let ee = &v["end_effector_frame"];
    assert_eq!(ee["name"], "tip");
    assert_eq!(ee["link"], "link3");
    assert_eq!(ee["offset_m"], serde_json::json!([1.0, 0.0, 0.0]));
    assert_eq!(ee["explicit"], true);
    assert_eq!(ee["choice"], "model file");
    assert_eq!(v["end_effector"], "tip");
}

#[test]
fn an_implicit_or_ambiguous_urdf_end_effector_is_said_and_ee_frame_chooses() {
    let urdf = two_link_urdf("check");
    let (ok, out, err) = edm(&["model", "check", &urdf]);
    assert!(ok, "{err}");
    assert!(
        out.contains("end effector 'link2' on link 'link2', [0.000000, 0.000000, 0.000000] m")
            && out.contains("(implicit; no tool link, the tip of the longest chain)"),
        "{out}"
    );
    assert!(
        err.contains("no end effector is named") && err.contains("--ee-frame"),
        "{err}"
    );

    let dual = shipped("dual_arm.urdf");
    let (ok, out, err) = edm(&["model", "check", &dual, "--format", "json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["end_effector_frame"]["explicit"], false);
    assert!(err.contains("left_tool, right_tool"), "{err}");

    let (ok, out, err) = edm(&[
        "model",
        "check",
        &dual,
        "--ee-frame",
        "right_tool",
        "--format",
        "json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["end_effector_frame"]["name"], "right_tool");
    assert_eq!(v["end_effector_frame"]["link"], "right_link6");
    assert_eq!(v["end_effector_frame"]["choice"], "load option");
    assert!(
        !err.contains("end effector"),
        "chosen, so no warning: {err}"
    );

    let (ok, _, err) = edm(&["model", "check", &urdf, "--ee-frame", "hand"]);
    assert!(!ok);
    assert!(
        err.contains("end-effector option 'hand'")
            && err.contains("its frames: base, link1, link2"),
        "{err}"
    );
}

#[test]
fn the_readme_to_ee_goal_names_the_same_point_for_a_built_in_and_its_exported_urdf() {
    let (ok, urdf, err) = edm(&["model", "export", "table2_three_link"]);
    assert!(ok, "{err}");
    let dir = std::env::temp_dir().join(format!("edm-export-plan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("table2_three_link.urdf");
    std::fs::write(&path, urdf).unwrap();
    let plan = |model: &str| {
        let (ok, out, err) = edm(&[
            "plan",
            "--model",
            model,
            "--method",
            "zero-disturbance",
            "--from=0.3,0.8,-0.6",
            "--to-ee",
            "1.6,0.9",
            "--duration",
            "2",
            "--profile",
            "half-sine",
            "--format",
            "json",
        ]);
        assert!(ok, "{model}: {err}");
        assert!(!err.contains("end effector"), "{model}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let last = v["trajectory"]["q"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .clone();
        let q: Vec<f64> = serde_json::from_value(last).unwrap();
        (q, v["settings"]["ee_frame"].clone())
    };
    let (toml_q, toml_frame) = plan("table2_three_link");
    let (urdf_q, urdf_frame) = plan(&path.display().to_string());
    assert_eq!(
        (toml_frame.as_str(), urdf_frame.as_str()),
        (Some("tip"), Some("tip"))
    );
    for (a, b) in toml_q.iter().zip(&urdf_q) {
        assert!((a - b).abs() <= 1e-9, "{toml_q:?} vs {urdf_q:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plan_with_ee_says_nothing_about_the_default_end_effector() {
    let urdf = two_link_urdf("plan");
    let plan = |ee: Option<&str>| {
        let mut args = vec![
            "plan",
            "--model",
            urdf.as_str(),
            "--method",
            "straight",
            "--from=0.1,0.5",
            "--to=0.4,0.9",
            "--duration",
            "1",
        ];
        if let Some(ee) = ee {
            args.extend(["--ee", ee]);
        }
        let (ok, _, err) = edm(&args);
        assert!(ok, "{err}");
        err
    };
    assert!(plan(None).contains("no end effector is named"));
    let err = plan(Some("link2"));
    assert!(!err.contains("end effector"), "{err}");
}
