//! What differs between a simulated plant and the controller's nominal walk
//! (spec/06-feedback-and-simulation.md §6.11): the `[perturbation]` section of the
//! configuration, which the closed loop (`crate::simulation`) applies. Its ranges are the
//! parameter table's (`config/table.rs`). All numbers are exact decimals, like the model.

use crate::scalar::{dec, Decimal};
use rug::Rational;

/// What differs between the plant and the controller's nominal walk.
#[derive(Clone, Debug, PartialEq)]
pub struct Perturbation {
    /// Hip x offset at t = 0, m (the standing leg re-solved onto its footprint).
    pub hip_offset: Decimal,
    /// Trunk angle offset at t = 0, degrees (θ_T clockwise positive: + leans forward).
    pub trunk_offset_deg: Decimal,
    /// Plant trunk mass m_T = scale · (the controller's m_T).
    pub trunk_mass_scale: Decimal,
    /// Horizontal force on the trunk centre of mass, N (+ forward).
    pub push_force: Decimal,
    /// Start of the push, s; `None` = mid-walk (t_end / 2, exact).
    pub push_start: Option<Decimal>,
    /// Duration of the push, s.
    pub push_duration: Decimal,
    /// Standard deviation of the measurement noise on y, m or rad.
    pub noise_y: Decimal,
    /// Standard deviation of the measurement noise on ẏ, m/s or rad/s.
    pub noise_yd: Decimal,
    /// Standard deviation of the measurement noise on λ_b, N or N·m.
    pub noise_lambda: Decimal,
}

impl Default for Perturbation {
    /// No perturbation (the `nominal` scenario).
    fn default() -> Self {
        Perturbation {
            hip_offset: dec("0"),
            trunk_offset_deg: dec("0"),
            trunk_mass_scale: dec("1"),
            push_force: dec("0"),
            push_start: None,
            push_duration: dec("0"),
            noise_y: dec("0"),
            noise_yd: dec("0"),
            noise_lambda: dec("0"),
        }
    }
}

impl Perturbation {
    /// The push's [start, end) when there is a push at all (a force over a positive
    /// duration), in a walk that ends at `t_end`; the start left out is mid-walk, t_end / 2,
    /// exact.
    pub fn push_window(&self, t_end: &Rational) -> Option<(Rational, Rational)> {
        let on = self
            .push_start
            .as_ref()
            .map(|d| d.rational().clone())
            .unwrap_or_else(|| Rational::from(t_end / 2u32));
        let off = Rational::from(&on + self.push_duration.rational());
        (self.push_force.rational() != &0 && off > on).then_some((on, off))
    }

    /// Whether the measurement is noisy.
    pub fn noisy(&self) -> bool {
        [&self.noise_y, &self.noise_yd, &self.noise_lambda]
            .iter()
            .any(|d| d.to_f64() != 0.0)
    }
}
