//! Gait parameters (Sec. 4 of the paper) and the start pose (spec/02-program-of-motion.md §2.6).

use crate::force_program::ForceProgramSpec;
use crate::scalar::{dec, Decimal};
use rug::{Integer, Rational};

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
    /// Ankle x of the standing (L) leg at t = 0, relative to the hip, m; `None`: derived
    /// from the gait ([`GaitSpec::pose`]).
    pub x_stance0: Option<Decimal>,
    /// Ankle x of the first swing (R) leg at t = 0, relative to the hip, m; `None`: derived.
    pub x_swing0: Option<Decimal>,
    /// The managed leg's force program in double support (Eq. 19 or the ZMP blend).
    pub force: ForceProgramSpec,
}

impl Default for GaitSpec {
    /// The paper's gait (Sec. 4), K = 6 steps, the start pose derived from it.
    fn default() -> Self {
        GaitSpec {
            s: dec("0.25"),
            s0: dec("0.15"),
            s_d: dec("0.1"),
            v0: dec("0.5"),
            h0: dec("0.55"),
            h_a: dec("0.1"),
            steps: 6,
            x_stance0: None,
            x_swing0: None,
            force: ForceProgramSpec::default(),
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

/// The start pose: both ankles' x at t = 0, relative to the hip (exact).
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// The standing (L) ankle.
    pub stance: Decimal,
    /// The first swing (R) ankle.
    pub swing: Decimal,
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

    /// End of the walk (exact) by arithmetic, without laying out a phase:
    /// t_end = 2 T0 + (K − 1) T_d + (K − 2) T_s (spec/02 §2.6), for K = max(steps, 2) as
    /// [`super::Layout`] lays it out. Needs v0 ≠ 0.
    pub fn end(&self) -> Rational {
        let k = self.steps.max(2);
        let p = self.periods();
        Rational::from(2u32 * &p.t0)
            + Rational::from((k - 1) * &p.t_d)
            + Rational::from((k - 2) * &p.t_s)
    }

    /// Number of phases of the walk, 2K − 1 (K SS phases, K − 1 DS phases; spec/02 §2.6).
    pub fn phase_count(&self) -> u64 {
        (2 * u64::from(self.steps)).saturating_sub(1)
    }

    /// The start pose (spec/02-program-of-motion.md §2.6): by default the steady
    /// configuration at the end of a DS phase, standing ankle s_s/2 = (s − s_d)/2 ahead of the
    /// hip and the other s − s_s/2 behind, so that the footprints are s apart. A pose key
    /// given alone fixes the other one s away; both given are taken as written (validation
    /// refuses them unless x_stance0 − x_swing0 = s).
    pub fn pose(&self) -> Pose {
        let s = self.s.rational();
        let from = |r: Rational| Decimal::from_rational(r);
        match (&self.x_stance0, &self.x_swing0) {
            (Some(a), Some(b)) => Pose {
                stance: a.clone(),
                swing: b.clone(),
            },
            (Some(a), None) => Pose {
                stance: a.clone(),
                swing: from(Rational::from(a.rational() - s)),
            },
            (None, Some(b)) => Pose {
                stance: from(Rational::from(b.rational() + s)),
                swing: b.clone(),
            },
            (None, None) => {
                let stance = Rational::from(s - self.s_d.rational()) / Integer::from(2);
                Pose {
                    swing: from(Rational::from(&stance - s)),
                    stance: from(stance),
                }
            }
        }
    }
}
