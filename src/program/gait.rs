//! Gait parameters (Sec. 4 of the paper) and the start pose (a product decision, spec §2.4).

use crate::scalar::{dec, Decimal};
use rug::Rational;

/// The gait as exact decimals.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitSpec {
    /// Step length s (distance between footprints), m.
    pub s: Decimal,
    /// First-step hip travel s0, m.
    pub s0: Decimal,
    /// Hip travel in double support s_d, m (s_s = s − s_d in single support).
    pub s_d: Decimal,
    /// Steady walking speed v0, m/s.
    pub v0: Decimal,
    /// Hip height h0, m.
    pub h0: Decimal,
    /// Swing-ankle lift height h_A, m.
    pub h_a: Decimal,
    /// Number of steps K (SS phases), ≥ 2.
    pub steps: u32,
    /// Ankle x of the standing (L) leg at t = 0, relative to the hip, m.
    pub x_stance0: Decimal,
    /// Ankle x of the first swing (R) leg at t = 0, relative to the hip, m.
    pub x_swing0: Decimal,
}

impl Default for GaitSpec {
    /// The paper's gait (Sec. 4), K = 6 steps, start pose L at +0.075 m, R at −0.175 m.
    fn default() -> Self {
        GaitSpec {
            s: dec("0.25"),
            s0: dec("0.15"),
            s_d: dec("0.1"),
            v0: dec("0.5"),
            h0: dec("0.55"),
            h_a: dec("0.1"),
            steps: 6,
            x_stance0: dec("0.075"),
            x_swing0: dec("-0.175"),
        }
    }
}

/// The phase periods, exactly.
#[derive(Clone, Debug, PartialEq)]
pub struct Periods {
    /// First and last step T0 = 2 s0 / v0.
    pub t0: Rational,
    /// Double support T_d = s_d / v0.
    pub t_d: Rational,
    /// Single support T_s = (s − s_d) / v0.
    pub t_s: Rational,
}

impl GaitSpec {
    /// T0, T_d, T_s. Needs v0 ≠ 0 (validated before any walk is computed).
    pub fn periods(&self) -> Periods {
        let v0 = self.v0.rational();
        Periods {
            t0: Rational::from(2 * self.s0.rational()) / v0,
            t_d: Rational::from(self.s_d.rational() / v0),
            t_s: Rational::from(self.s.rational() - self.s_d.rational()) / v0,
        }
    }

    /// (name, value) pairs of the decimal parameters in a fixed order.
    pub fn entries(&self) -> [(&'static str, &Decimal); 8] {
        [
            ("s", &self.s),
            ("s0", &self.s0),
            ("s_d", &self.s_d),
            ("v0", &self.v0),
            ("h0", &self.h0),
            ("h_A", &self.h_a),
            ("x_stance0", &self.x_stance0),
            ("x_swing0", &self.x_swing0),
        ]
    }
}
