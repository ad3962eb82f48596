//! Kinematics of the knee and ankle joints (spec/01-model.md §1–2). (The certification suite
//! computes body kinematics independently, in tests/common.)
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
    /// The right leg.
    R,
    /// The left leg.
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
