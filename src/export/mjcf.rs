//! The biped as MJCF (spec/07-interoperability.md §7.1–§7.2).

use super::joint::ANKLE_FRAMES;
use super::tree::{bodies, text, Body, SLIDES};
use crate::failure::BadInput;
use crate::model::ModelSpec;
use std::fmt::Write;

/// The MJCF of `spec`: the trunk body carries the slides `hip_x`, `hip_z` and the hinge
/// `trunk_angle` (so no massless body moves: MuJoCo refuses those), the legs hang from it; sites
/// `R_ankle_frame`, `L_ankle_frame` at the ankles. Inertias about the centres of mass,
/// J − m c², equal about all three axes (MuJoCo's triangle inequality then holds; only the
/// y value enters planar motion); `inertiafromgeom="false"`, and the geoms (drawing only)
/// neither collide nor add mass. Gravity (0, 0, −g).
///
/// MuJoCo needs every moving body's mass and inertia positive: a config with J = m c² (the
/// validation allows it) is refused here with a one-line reason.
pub fn mjcf(spec: &ModelSpec) -> Result<String, BadInput> {
    let bodies = bodies(spec);
    if let Some(b) = bodies.iter().find(|b| b.inertia == 0) {
        return Err(BadInput(format!(
            "MuJoCo needs a positive moment of inertia about each centre of mass; the {} has \
             J - m c^2 = 0",
            b.name
        )));
    }
    let mut s = String::new();
    let w = &mut s;
    // Writing to a String cannot fail.
    let _ = writeln!(
        w,
        "<!-- The seven-link biped of Blajer & Schiehlen (1992), written by impactless {} \
         (spec/07-interoperability.md).\n     Sagittal plane x (forward) - z (up); hinges turn \
         about -y (counter-clockwise in the paper's figure). -->",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(w, r#"<mujoco model="impactless_biped">"#);
    let _ = writeln!(
        w,
        r#"  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>"#
    );
    let _ = writeln!(
        w,
        r#"  <option gravity="0 0 {}"/>"#,
        text(&-spec.g.rational().clone())
    );
    let _ = writeln!(w, "  <worldbody>");
    write_body(w, &bodies, 0, 2);
    let _ = writeln!(w, "  </worldbody>");
    let _ = writeln!(w, "</mujoco>");
    Ok(s)
}

/// Writes body `i` and its children, indented by `depth` levels.
fn write_body(w: &mut String, bodies: &[Body], i: usize, depth: usize) {
    let b = &bodies[i];
    let pad = "  ".repeat(depth);
    let _ = writeln!(
        w,
        r#"{pad}<body name="{}" pos="0 0 {}">"#,
        b.name,
        text(&b.origin_z)
    );
    if b.parent.is_none() {
        let _ = writeln!(
            w,
            r#"{pad}  <joint name="{}" type="slide" axis="1 0 0"/>"#,
            SLIDES[0]
        );
        let _ = writeln!(
            w,
            r#"{pad}  <joint name="{}" type="slide" axis="0 0 1"/>"#,
            SLIDES[1]
        );
    }
    let _ = writeln!(
        w,
        r#"{pad}  <joint name="{}" type="hinge" axis="0 -1 0"/>"#,
        b.joint
    );
    let inertia = text(&b.inertia);
    let _ = writeln!(
        w,
        r#"{pad}  <inertial pos="0 0 {}" mass="{}" diaginertia="{inertia} {inertia} {inertia}"/>"#,
        text(&b.com_z),
        text(&b.mass)
    );
    let sign = if b.com_z < 0 { "-" } else { "" };
    if b.drawn == 0 {
        // A link drawn to zero length (c_T = 0 or c3 = 0): MuJoCo refuses a capsule whose
        // fromto points coincide, so the link is drawn as a ball at its joint.
        let _ = writeln!(
            w,
            r#"{pad}  <geom type="sphere" pos="0 0 0" size="0.02" contype="0" conaffinity="0"/>"#
        );
    } else {
        let _ = writeln!(
            w,
            r#"{pad}  <geom type="capsule" fromto="0 0 0 0 0 {sign}{}" size="0.02" contype="0" conaffinity="0"/>"#,
            text(&b.drawn)
        );
    }
    if let Some(leg) = b.name.strip_suffix("_foot") {
        let frame = if leg == "R" {
            ANKLE_FRAMES[0]
        } else {
            ANKLE_FRAMES[1]
        };
        let _ = writeln!(w, r#"{pad}  <site name="{frame}" pos="0 0 0"/>"#);
    }
    for (j, c) in bodies.iter().enumerate() {
        if c.parent.as_deref() == Some(b.name.as_str()) {
            write_body(w, bodies, j, depth + 1);
        }
    }
    let _ = writeln!(w, "{pad}</body>");
}
