//! The foot's sole (the `[foot]` section): how far it reaches behind and ahead of the ankle.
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
