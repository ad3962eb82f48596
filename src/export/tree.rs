//! The kinematic tree both exported files describe (spec/07-interoperability.md §7.1), with
//! every number an exact rational formed from the config's decimals.

use crate::model::ModelSpec;
use crate::scalar::Decimal;
use rug::Rational;

/// One moving body: the hinge joining it to its parent, where that hinge sits, its mass
/// and centre of mass.
pub struct Body {
    /// Link / body name (`trunk`, `R_thigh`, ...).
    pub name: String,
    /// The parent body (`None`: the trunk, carried by the base slides).
    pub parent: Option<String>,
    /// The hinge's name (`trunk_angle`, `R_hip`, ...), a column name of the joint CSV.
    pub joint: &'static str,
    /// The hinge's position on the parent's z axis (0 for the hip, −l1 at the knee, −l2 at
    /// the ankle).
    pub origin_z: Rational,
    /// The centre of mass on the body's z axis (+c_T up the trunk, −c_j down a leg link).
    pub com_z: Rational,
    pub mass: Rational,
    /// Moment of inertia about the centre of mass, J − m c² (spec/01-model.md §1.1).
    pub inertia: Rational,
    /// Length drawn by the visual geometry (l1, l2; 2 c for the trunk and the foot).
    pub drawn: Rational,
}

/// Names of the base slides (x forward, z up).
pub const SLIDES: [&str; 2] = ["hip_x", "hip_z"];

/// The exact decimal text of `q` (its denominator has only factors 2 and 5 when `q` is
/// formed from decimals by +, −, ·).
pub fn text(q: &Rational) -> String {
    Decimal::from_rational(q.clone()).text().to_string()
}

/// The seven bodies in tree order: trunk, then thigh, shank, foot of R, then of L.
pub fn bodies(spec: &ModelSpec) -> Vec<Body> {
    let q = |d: &Decimal| d.rational().clone();
    let about_com = |j: &Decimal, m: &Decimal, c: &Decimal| q(j) - q(m) * q(c) * q(c);
    let mut out = vec![Body {
        name: "trunk".into(),
        parent: None,
        joint: "trunk_angle",
        origin_z: Rational::new(),
        com_z: q(&spec.c_t),
        mass: q(&spec.m_t),
        inertia: about_com(&spec.j_t, &spec.m_t, &spec.c_t),
        drawn: q(&spec.c_t) * 2u32,
    }];
    let joints = [
        ["R_hip", "R_knee", "R_ankle"],
        ["L_hip", "L_knee", "L_ankle"],
    ];
    for (leg, names) in ["R", "L"].into_iter().zip(joints) {
        let links = [
            (
                "thigh",
                "trunk".to_string(),
                Rational::new(),
                &spec.m1,
                &spec.j1,
                &spec.c1,
                q(&spec.l1),
            ),
            (
                "shank",
                format!("{leg}_thigh"),
                -q(&spec.l1),
                &spec.m2,
                &spec.j2,
                &spec.c2,
                q(&spec.l2),
            ),
            (
                "foot",
                format!("{leg}_shank"),
                -q(&spec.l2),
                &spec.m3,
                &spec.j3,
                &spec.c3,
                q(&spec.c3) * 2u32,
            ),
        ];
        for ((link, parent, origin_z, m, j, c, drawn), joint) in links.into_iter().zip(names) {
            out.push(Body {
                name: format!("{leg}_{link}"),
                parent: Some(parent),
                joint,
                origin_z,
                com_z: -q(c),
                mass: q(m),
                inertia: about_com(j, m, c),
                drawn,
            });
        }
    }
    out
}
