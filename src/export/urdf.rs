//! The biped as URDF (spec/07-interoperability.md §7.1–§7.2).

use super::joint::{ANKLE_FRAMES, JOINT_NAMES};
use super::tree::{bodies, text, SLIDES};
use crate::model::ModelSpec;
use std::fmt::Write;

/// Joint limits written for every joint: URDF requires limits on `revolute` and `prismatic`
/// joints, and `continuous` would give Pinocchio nq = 2 per hinge (nq ≠ nv); these are far
/// outside any walk and no dynamics algorithm reads them.
const WIDE_LIMIT: &str = r#"<limit lower="-1000" upper="1000" effort="1e9" velocity="1e9"/>"#;

/// The URDF of `spec`: links `ground`, `hip_x_link`, `hip_z_link` (massless), `trunk`,
/// `R_thigh`, `R_shank`, `R_foot`, `L_…` and the massless `R_ankle_frame`, `L_ankle_frame`;
/// joints `hip_x`, `hip_z` (prismatic), `trunk_angle`, `R_hip`, … (revolute about −y). Inertias
/// about the centres of mass, J − m c², every number the exact decimal of the config.
/// URDF carries no gravity: set it to (0, 0, −g) in the tool (the header comment gives g).
pub fn urdf(spec: &ModelSpec) -> String {
    let mut s = String::new();
    let w = &mut s;
    // Writing to a String cannot fail.
    let _ = writeln!(w, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        w,
        "<!-- The seven-link biped of Blajer & Schiehlen (1992), written by impactless {} \
         (spec/07-interoperability.md).\n     Sagittal plane x (forward) - z (up); hinges turn \
         about -y (counter-clockwise in the paper's figure).\n     Gravity: (0, 0, -{}) m/s^2 \
         (URDF has no gravity element; set it in the tool). -->",
        env!("CARGO_PKG_VERSION"),
        spec.g
    );
    let _ = writeln!(w, r#"<robot name="impactless_biped">"#);
    let _ = writeln!(w, r#"  <link name="ground"/>"#);
    let _ = writeln!(w, r#"  <link name="hip_x_link"/>"#);
    let _ = writeln!(w, r#"  <link name="hip_z_link"/>"#);
    let slide = |w: &mut String, name: &str, parent: &str, child: &str, axis: &str| {
        let _ = writeln!(w, r#"  <joint name="{name}" type="prismatic">"#);
        let _ = writeln!(w, r#"    <parent link="{parent}"/><child link="{child}"/>"#);
        let _ = writeln!(
            w,
            r#"    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="{axis}"/>"#
        );
        let _ = writeln!(w, "    {WIDE_LIMIT}\n  </joint>");
    };
    slide(w, SLIDES[0], "ground", "hip_x_link", "1 0 0");
    slide(w, SLIDES[1], "hip_x_link", "hip_z_link", "0 0 1");
    for b in bodies(spec) {
        let inertia = text(&b.inertia);
        let _ = writeln!(w, r#"  <link name="{}">"#, b.name);
        let _ = writeln!(w, "    <inertial>");
        let _ = writeln!(
            w,
            r#"      <origin xyz="0 0 {}" rpy="0 0 0"/>"#,
            text(&b.com_z)
        );
        let _ = writeln!(w, r#"      <mass value="{}"/>"#, text(&b.mass));
        let _ = writeln!(
            w,
            r#"      <inertia ixx="{inertia}" ixy="0" ixz="0" iyy="{inertia}" iyz="0" izz="{inertia}"/>"#
        );
        let _ = writeln!(w, "    </inertial>");
        // Drawing only: no <collision>, and a visual adds no mass.
        let sign = if b.com_z < 0 { "-" } else { "" };
        let half = text(&(b.drawn.clone() / 2u32));
        let _ = writeln!(w, "    <visual>");
        let _ = writeln!(w, r#"      <origin xyz="0 0 {sign}{half}" rpy="0 0 0"/>"#);
        if b.drawn == 0 {
            // A link drawn to zero length (c_T = 0 or c3 = 0): a ball, not a cylinder of
            // length 0 (as in the MJCF).
            let _ = writeln!(w, r#"      <geometry><sphere radius="0.02"/></geometry>"#);
        } else {
            let _ = writeln!(
                w,
                r#"      <geometry><cylinder radius="0.02" length="{}"/></geometry>"#,
                text(&b.drawn)
            );
        }
        let _ = writeln!(w, "    </visual>");
        let _ = writeln!(w, "  </link>");
        let parent = b.parent.as_deref().unwrap_or("hip_z_link");
        let _ = writeln!(w, r#"  <joint name="{}" type="revolute">"#, b.joint);
        let _ = writeln!(
            w,
            r#"    <parent link="{parent}"/><child link="{}"/>"#,
            b.name
        );
        let _ = writeln!(
            w,
            r#"    <origin xyz="0 0 {}" rpy="0 0 0"/><axis xyz="0 -1 0"/>"#,
            text(&b.origin_z)
        );
        let _ = writeln!(w, "    {WIDE_LIMIT}\n  </joint>");
    }
    for (leg, frame) in ["R", "L"].into_iter().zip(ANKLE_FRAMES) {
        let _ = writeln!(w, r#"  <link name="{frame}"/>"#);
        let _ = writeln!(w, r#"  <joint name="{frame}_fixed" type="fixed">"#);
        let _ = writeln!(
            w,
            r#"    <parent link="{leg}_foot"/><child link="{frame}"/>"#
        );
        let _ = writeln!(w, r#"    <origin xyz="0 0 0" rpy="0 0 0"/>"#);
        let _ = writeln!(w, "  </joint>");
    }
    let _ = writeln!(w, "</robot>");
    debug_assert!(JOINT_NAMES
        .iter()
        .all(|j| s.contains(&format!("name=\"{j}\""))));
    s
}
