//! The sines and cosines of one configuration, evaluated once per sample and shared by M, h,
//! C, Ċẏ and D_c (spec/04-numerics.md §4.6).
//!
//! Every entry is the same call the kernels used to make themselves (`sin_cos` of the angle,
//! or of the within-leg difference), so sharing changes no bit of any result.

use super::{Coords, Leg, TH_T};
use crate::scalar::Real;

/// (sin, cos) of one angle.
pub type SinCos<S> = (S, S);

/// Trigonometry of a configuration y: the seven angles and the three within-leg differences.
#[derive(Clone, Debug)]
pub struct Trig<S: Real> {
    /// (sin, cos) of θ_i1, θ_i2, θ_i3, per leg (R, L).
    pub leg: [[SinCos<S>; 3]; 2],
    /// (sin, cos) of θ_i2 − θ_i1, θ_i3 − θ_i1, θ_i3 − θ_i2, per leg: the couplings of M and h.
    pub diff: [[SinCos<S>; 3]; 2],
    /// (sin, cos) of θ_T.
    pub trunk: SinCos<S>,
}

impl<S: Real> Trig<S> {
    /// Evaluates the 13 (sin, cos) pairs of `y`.
    pub fn new(y: &Coords<S>) -> Self {
        let per_leg = |leg: Leg| {
            let [a, b, c] = leg.angles();
            let angles = [a, b, c].map(|i| y[i].sin_cos());
            let d = |j: usize, i: usize| (y[j].clone() - y[i].clone()).sin_cos();
            (angles, [d(b, a), d(c, a), d(c, b)])
        };
        let (r, r_diff) = per_leg(Leg::R);
        let (l, l_diff) = per_leg(Leg::L);
        Trig {
            leg: [r, l],
            diff: [r_diff, l_diff],
            trunk: y[TH_T].sin_cos(),
        }
    }

    /// (sin, cos) of θ_ij (j = 0, 1, 2 for thigh, shank, foot) of `leg`.
    pub fn angle(&self, leg: Leg, j: usize) -> &SinCos<S> {
        &self.leg[leg.index()][j]
    }
}
