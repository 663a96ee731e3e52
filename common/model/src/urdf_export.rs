//! Writes a [`Description`] as URDF (the native TOML format's twin, `edm model export`).

use crate::build::END_EFFECTOR_LINK;
use crate::description::{Description, JointType};

/// Writes a description as URDF (the native TOML format's twin). Declared frames become
/// massless links on fixed joints, as URDF has no other way to name a frame.
///
/// URDF cannot name an end effector, so the loader finds it by the tool-link convention
/// (`configs/README.md`). When the model names its end effector and the URDF would not lead
/// the loader to that same frame unambiguously (two tool links, or a name that is not a
/// tool-link name), a massless link named `end_effector` is added on a fixed joint at that
/// frame (identity placement): the convention ranks that name first, so the URDF's end
/// effector is the same point as the TOML model's. If the model already uses the name
/// `end_effector` for another frame, nothing is added and the URDF loads with the
/// ambiguity warning.
pub fn to_urdf_string(d: &Description) -> String {
    let plain = write_urdf(d, None);
    let Some(ee) = &d.end_effector else {
        return plain;
    };
    let file = format!("{} (exported)", d.file);
    let same = |text: &str, expected: &str| {
        crate::load_urdf_str(text, &file).is_ok_and(|out| {
            out.model.end_effector_choice() == crate::EndEffectorChoice::Convention
                && out.model.frames()[out.model.end_effector()].name == expected
        })
    };
    if same(&plain, ee) {
        return plain;
    }
    let taken = d
        .links
        .iter()
        .map(|l| &l.name)
        .chain(d.frames.iter().map(|f| &f.name))
        .any(|n| n == END_EFFECTOR_LINK);
    if taken {
        return plain;
    }
    write_urdf(d, Some(ee))
}

/// The URDF text; `end_effector_on`: add an `end_effector` link fixed to that frame.
fn write_urdf(d: &Description, end_effector_on: Option<&str>) -> String {
    use std::fmt::Write;
    fn xyz_rpy(iso: &nalgebra::Isometry3<f64>) -> String {
        let t = iso.translation.vector;
        let (r, p, y) = iso.rotation.euler_angles();
        format!(
            "xyz=\"{:?} {:?} {:?}\" rpy=\"{:?} {:?} {:?}\"",
            t.x + 0.0,
            t.y + 0.0,
            t.z + 0.0,
            r + 0.0,
            p + 0.0,
            y + 0.0
        )
    }
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<!-- Generated from {} by `edm model export`. -->",
        d.file
    );
    let _ = writeln!(s, "<robot name=\"{}\">", d.name);
    for l in &d.links {
        let _ = writeln!(s, "  <link name=\"{}\">", l.name);
        if let Some(i) = &l.inertial {
            let m = &i.inertia;
            let _ = writeln!(s, "    <inertial>");
            let _ = writeln!(s, "      <origin {}/>", xyz_rpy(&i.origin));
            let _ = writeln!(s, "      <mass value=\"{:?}\"/>", i.mass);
            let _ = writeln!(
                s,
                "      <inertia ixx=\"{:?}\" ixy=\"{:?}\" ixz=\"{:?}\" iyy=\"{:?}\" iyz=\"{:?}\" izz=\"{:?}\"/>",
                m[(0, 0)],
                m[(0, 1)],
                m[(0, 2)],
                m[(1, 1)],
                m[(1, 2)],
                m[(2, 2)]
            );
            let _ = writeln!(s, "    </inertial>");
        }
        let _ = writeln!(s, "  </link>");
    }
    for f in &d.frames {
        let _ = writeln!(s, "  <link name=\"{}\"/>", f.name);
    }
    if end_effector_on.is_some() {
        let _ = writeln!(
            s,
            "  <!-- The model's end effector (URDF cannot name one; see configs/README.md). -->"
        );
        let _ = writeln!(s, "  <link name=\"{END_EFFECTOR_LINK}\"/>");
    }
    for j in &d.joints {
        let type_name = match &j.joint_type {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
            JointType::Fixed => "fixed",
            JointType::Unsupported(t) | JointType::Unknown(t) => t.as_str(),
        };
        let _ = writeln!(s, "  <joint name=\"{}\" type=\"{}\">", j.name, type_name);
        let _ = writeln!(s, "    <parent link=\"{}\"/>", j.parent);
        let _ = writeln!(s, "    <child link=\"{}\"/>", j.child);
        let _ = writeln!(s, "    <origin {}/>", xyz_rpy(&j.origin));
        if j.joint_type != JointType::Fixed {
            let _ = writeln!(
                s,
                "    <axis xyz=\"{:?} {:?} {:?}\"/>",
                j.axis.x, j.axis.y, j.axis.z
            );
            let l = &j.limits;
            let mut attrs = Vec::new();
            for (name, value) in [
                ("lower", l.lower),
                ("upper", l.upper),
                ("velocity", l.velocity),
                ("effort", l.effort),
            ] {
                if let Some(v) = value {
                    attrs.push(format!("{name}=\"{v:?}\""));
                }
            }
            if !attrs.is_empty() {
                let _ = writeln!(s, "    <limit {}/>", attrs.join(" "));
            }
            if let Some(m) = &j.mimic {
                let _ = writeln!(s, "    <mimic joint=\"{m}\"/>");
            }
        }
        let _ = writeln!(s, "  </joint>");
    }
    for f in &d.frames {
        let _ = writeln!(s, "  <joint name=\"{}_frame\" type=\"fixed\">", f.name);
        let _ = writeln!(s, "    <parent link=\"{}\"/>", f.link);
        let _ = writeln!(s, "    <child link=\"{}\"/>", f.name);
        let _ = writeln!(s, "    <origin {}/>", xyz_rpy(&f.placement));
        let _ = writeln!(s, "  </joint>");
    }
    if let Some(on) = end_effector_on {
        let _ = writeln!(
            s,
            "  <joint name=\"{END_EFFECTOR_LINK}_frame\" type=\"fixed\">"
        );
        let _ = writeln!(s, "    <parent link=\"{on}\"/>");
        let _ = writeln!(s, "    <child link=\"{END_EFFECTOR_LINK}\"/>");
        let _ = writeln!(s, "  </joint>");
    }
    let _ = writeln!(s, "</robot>");
    s
}
