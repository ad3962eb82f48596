//! Kinematics of joints and centres of mass (spec/01-model.md §1–2).
//!
//! Leg angles are absolute, from the downward vertical, counter-clockwise positive, with
//! e(θ) = (sin θ, −cos θ): knee K = H + l1 e(θ1), ankle A = K + l2 e(θ2), foot CoM
//! A + c3 e(θ3). The trunk angle is from the upward vertical, clockwise positive: trunk CoM
//! H + c_T (sin θ_T, cos θ_T).

use super::{Coords, Model};
use crate::scalar::Real;
use nalgebra::Vector2;

/// Index of x_H in y.
pub const X_H: usize = 0;
/// Index of y_H in y.
pub const Y_H: usize = 1;
/// Index of θ_T in y.
pub const TH_T: usize = 8;
/// Indices of (θ_i1, θ_i2, θ_i3) in y, per leg.
pub const LEG_ANGLES: [[usize; 3]; 2] = [[2, 3, 4], [5, 6, 7]];

/// A leg of the biped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Leg {
    R,
    L,
}

impl Leg {
    /// Both legs, R first (the order of τ and of the coordinates).
    pub const BOTH: [Leg; 2] = [Leg::R, Leg::L];

    /// The other leg.
    pub fn other(self) -> Leg {
        match self {
            Leg::R => Leg::L,
            Leg::L => Leg::R,
        }
    }
    /// 0 for R, 1 for L.
    pub fn index(self) -> usize {
        match self {
            Leg::R => 0,
            Leg::L => 1,
        }
    }
    /// Indices (θ_i1, θ_i2, θ_i3) of this leg in y.
    pub fn angles(self) -> [usize; 3] {
        LEG_ANGLES[self.index()]
    }
    /// `R` or `L`.
    pub fn name(self) -> &'static str {
        match self {
            Leg::R => "R",
            Leg::L => "L",
        }
    }
}

/// (θ_i1, θ_i2, θ_i3) of `leg`.
pub fn leg_angles<S: Real>(y: &Coords<S>, leg: Leg) -> [S; 3] {
    let [a, b, c] = leg.angles();
    [y[a].clone(), y[b].clone(), y[c].clone()]
}

/// Knee position of `leg`.
pub fn knee<S: Real>(model: &Model<S>, y: &Coords<S>, leg: Leg) -> Vector2<S> {
    let [t1, _, _] = leg_angles(y, leg);
    Vector2::new(
        y[X_H].clone() + model.l1.clone() * t1.sin(),
        y[Y_H].clone() - model.l1.clone() * t1.cos(),
    )
}

/// Ankle position of `leg`.
pub fn ankle<S: Real>(model: &Model<S>, y: &Coords<S>, leg: Leg) -> Vector2<S> {
    let [_, t2, _] = leg_angles(y, leg);
    let k = knee(model, y, leg);
    Vector2::new(
        k.x.clone() + model.l2.clone() * t2.sin(),
        k.y.clone() - model.l2.clone() * t2.cos(),
    )
}

/// One rigid body: centre of mass, absolute orientation (CCW from its reference direction),
/// mass and moment of inertia about its centre of mass (Steiner: J_proximal − m c²).
#[derive(Clone, Debug)]
pub struct BodyFrame<S: Real> {
    pub com: Vector2<S>,
    /// CCW-positive absolute angle (θ for leg links, −θ_T for the trunk).
    pub angle: S,
    pub mass: S,
    pub inertia_com: S,
}

/// Number of bodies: trunk and, per leg, thigh, shank and foot.
pub const BODY_COUNT: usize = 7;

/// The seven bodies: R thigh, shank, foot, L thigh, shank, foot, trunk.
pub fn body_frames<S: Real>(model: &Model<S>, y: &Coords<S>) -> [BodyFrame<S>; BODY_COUNT] {
    let link = |origin: &Vector2<S>, theta: &S, c: &S, m: &S, j: &S| BodyFrame {
        com: Vector2::new(
            origin.x.clone() + c.clone() * theta.sin(),
            origin.y.clone() - c.clone() * theta.cos(),
        ),
        angle: theta.clone(),
        mass: m.clone(),
        inertia_com: j.clone() - m.clone() * c.sq(),
    };
    let hip = Vector2::new(y[X_H].clone(), y[Y_H].clone());
    let leg = |leg: Leg| {
        let [t1, t2, t3] = leg_angles(y, leg);
        let k = knee(model, y, leg);
        let a = ankle(model, y, leg);
        [
            link(&hip, &t1, &model.c1, &model.m1, &model.j1),
            link(&k, &t2, &model.c2, &model.m2, &model.j2),
            link(&a, &t3, &model.c3, &model.m3, &model.j3),
        ]
    };
    let [r1, r2, r3] = leg(Leg::R);
    let [l1, l2, l3] = leg(Leg::L);
    let th_t = y[TH_T].clone();
    let trunk = BodyFrame {
        com: Vector2::new(
            hip.x.clone() + model.c_t.clone() * th_t.sin(),
            hip.y.clone() + model.c_t.clone() * th_t.cos(),
        ),
        angle: -th_t,
        mass: model.m_t.clone(),
        inertia_com: model.j_t.clone() - model.m_t.clone() * model.c_t.sq(),
    };
    [r1, r2, r3, l1, l2, l3, trunk]
}
