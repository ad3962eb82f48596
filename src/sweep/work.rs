//! Positive mechanical work of the joints and the cost of transport (spec/05 §5.3), from the
//! walk's rows: joint j's power is P_j = τ_j ω_j, ω = the relative angular velocities B ẏ
//! (the joint velocities of [`crate::export::to_joint`], on which τ acts alone:
//! [`crate::export::joint_torques`]); W⁺ = Σ_j ∫ max(P_j, 0) dt by the trapezoidal rule over
//! the rows (a switch's two rows share their t and add nothing); the cost of transport is
//! W⁺ / (m g Δx_H), Δx_H the hip's travel from the first row to the last.

use crate::export::{joint_torques, to_joint};
use crate::walk::Sample;

/// The work accumulated over the rows seen so far.
#[derive(Clone, Debug, Default)]
pub struct PositiveWork {
    /// The previous row's time and positive joint powers.
    last: Option<(f64, [f64; 6])>,
    /// The first row's hip x and the latest.
    x: Option<(f64, f64)>,
    total: f64,
}

impl PositiveWork {
    /// Takes the next row (rows in time order).
    pub fn add(&mut self, s: &Sample<f64>) {
        let v = to_joint(&s.state.motion.yd);
        let tau = joint_torques(&s.state.tau);
        let p: [f64; 6] = std::array::from_fn(|j| (tau[3 + j] * v[3 + j]).max(0.0));
        if let Some((t0, p0)) = self.last {
            let h = s.t - t0;
            self.total += (0..6).map(|j| 0.5 * (p0[j] + p[j]) * h).sum::<f64>();
        }
        self.last = Some((s.t, p));
        let x = s.state.motion.y[0];
        self.x = Some(self.x.map_or((x, x), |(x0, _)| (x0, x)));
    }

    /// W⁺, J.
    pub fn total(&self) -> f64 {
        self.total
    }

    /// W⁺ / (`weight` Δx_H), `weight` = m g in N (infinite for a walk that does not travel).
    pub fn cost_of_transport(&self, weight: f64) -> f64 {
        let dx = self.x.map_or(0.0, |(a, b)| b - a);
        self.total / (weight * dx)
    }
}
