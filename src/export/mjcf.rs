//! The biped as MJCF (spec/07-interoperability.md §7.1–§7.2).

use super::joint::ANKLE_FRAMES;
use super::tree::{bodies, text, Body, SLIDES};
use crate::failure::BadInput;
use crate::model::ModelSpec;
use crate::scalar::Decimal;
use std::fmt::Write;

/// The feet that touch (`impactless export --format mjcf --contact`, spec/07 §7.8): the sole
/// of each foot from `heel` behind the ankle to `toe` ahead of it (m), the ankle on the sole,
/// and the Coulomb friction `mu` of sole on ground.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// Ankle to heel, m (`[foot] heel`).
    pub heel: Decimal,
    /// Ankle to toe, m (`[foot] toe`).
    pub toe: Decimal,
    /// Friction coefficient (`[ground] mu`).
    pub mu: Decimal,
}

/// MuJoCo's step, s, of the contact file: small enough for the stiff contact below (MuJoCo
/// keeps a contact's time constant at least two steps, spec/07 §7.8).
pub const CONTACT_TIMESTEP: &str = "0.0005";
/// `solref` of the soles and the ground: time constant 2 steps (the stiffest MuJoCo allows
/// at [`CONTACT_TIMESTEP`]), damping ratio 1 (critically damped, no bounce).
pub const CONTACT_SOLREF: &str = "0.001 1";
/// `solimp`: impedance 0.99 at first touch rising to 0.999 over 1 mm of penetration (a
/// nearly hard constraint; MuJoCo's default is 0.9–0.95).
pub const CONTACT_SOLIMP: &str = "0.99 0.999 0.001 0.5 2";
/// Radius of the heel and toe spheres, m: their lowest points are the sole's ends, on the
/// ankle's level when the foot is flat.
pub const CONTACT_RADIUS: &str = "0.005";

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
    mjcf_with(spec, None)
}

/// [`mjcf`] with feet that touch the ground (spec/07 §7.8): a ground plane at z = 0; on each
/// foot two contact spheres `i_heel`, `i_toe` whose lowest points, with the foot flat, are
/// `heel` behind and `toe` ahead of the ankle on its level (the ankle is on the sole); friction
/// `mu` (condim 3, elliptic cone); stiff contact ([`CONTACT_SOLREF`], [`CONTACT_SOLIMP`],
/// [`CONTACT_TIMESTEP`]). The spheres carry no mass (`inertiafromgeom` is off) and collide
/// only with the ground (contype 1 / conaffinity 0 against the plane's 0 / 1), so M and h
/// are those of [`mjcf`].
pub fn mjcf_with(spec: &ModelSpec, contact: Option<&Contact>) -> Result<String, BadInput> {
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
    let gravity = text(&-spec.g.rational().clone());
    match contact {
        None => {
            let _ = writeln!(w, r#"  <option gravity="0 0 {gravity}"/>"#);
        }
        Some(c) => {
            let _ = writeln!(
                w,
                "  <!-- Feet that touch (spec/07-interoperability.md 7.8): sole from {} m \
                 behind to {} m ahead of the ankle, mu = {}. -->",
                c.heel, c.toe, c.mu
            );
            let _ = writeln!(
                w,
                r#"  <option gravity="0 0 {gravity}" timestep="{CONTACT_TIMESTEP}" cone="elliptic"/>"#
            );
        }
    }
    let _ = writeln!(w, "  <worldbody>");
    if let Some(c) = contact {
        let _ = writeln!(
            w,
            r#"    <geom name="ground" type="plane" size="0 0 1" contype="0" conaffinity="1" condim="3" friction="{} 0 0" solref="{CONTACT_SOLREF}" solimp="{CONTACT_SOLIMP}"/>"#,
            c.mu
        );
    }
    write_body(w, &bodies, 0, 2, contact);
    let _ = writeln!(w, "  </worldbody>");
    let _ = writeln!(w, "</mujoco>");
    Ok(s)
}

/// Writes body `i` and its children, indented by `depth` levels.
fn write_body(w: &mut String, bodies: &[Body], i: usize, depth: usize, contact: Option<&Contact>) {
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
        if let Some(c) = contact {
            // The foot's frame: −z along the foot (forward when flat, θ3 = π/2), +x up.
            let r = CONTACT_RADIUS;
            for (end, z) in [("heel", c.heel.to_string()), ("toe", format!("-{}", c.toe))] {
                let _ = writeln!(
                    w,
                    r#"{pad}  <geom name="{leg}_{end}" type="sphere" pos="{r} 0 {z}" size="{r}" contype="1" conaffinity="0" condim="3" friction="{} 0 0" solref="{CONTACT_SOLREF}" solimp="{CONTACT_SOLIMP}"/>"#,
                    c.mu
                );
            }
        }
    }
    for (j, c) in bodies.iter().enumerate() {
        if c.parent.as_deref() == Some(b.name.as_str()) {
            write_body(w, bodies, j, depth + 1, contact);
        }
    }
    let _ = writeln!(w, "{pad}</body>");
}
