//! The foot's sole (the `[foot]` section): how far it reaches behind and ahead of the ankle;
//! and the ground it stands on (the `[ground]` section).
//! The walk's model has a point foot at the ankle (the paper's); the sole is what the
//! ground-feasibility diagnostics ([`crate::analysis::feasibility`]) measure a centre of
//! pressure against.

use crate::scalar::Decimal;

/// The foot extent as exact decimals (the `[foot]` section): optional on each side, used only
/// by the feasibility diagnostics, never by the walk (the model's foot is a point at the ankle).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FootSpec {
    /// Ankle to heel, m.
    pub heel: Option<Decimal>,
    /// Ankle to toe, m.
    pub toe: Option<Decimal>,
}

/// The ground (the `[ground]` section): its Coulomb friction coefficient μ, as an exact
/// decimal.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundSpec {
    /// Coulomb friction coefficient μ between sole and ground (static = kinetic), > 0.
    pub mu: Decimal,
}

impl Default for GroundSpec {
    /// μ = 0.8: a rubber sole on a dry hard floor (0.6 to 1.0); the paper's walk needs 0.46
    /// (its largest |F_x|/F_y, in the third step's single support), so the default ground
    /// holds it with margin and a slip is an event of the perturbed plant, not of the program.
    fn default() -> Self {
        GroundSpec {
            mu: "0.8".parse().expect("literal"),
        }
    }
}
