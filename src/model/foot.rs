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

/// How the simulated plant's standing feet meet the ground (the `[plant] contact` key;
/// spec/06-feedback-and-simulation.md §6.14).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactLaw {
    /// Every standing foot glued to its footprint by three bilateral constraints (§6.7): the
    /// paper's idealisation; the ground may pull.
    Bilateral,
    /// Heel and toe of a flat sole, each open, closed-sticking or closed-sliding on a ground
    /// that only pushes, with Coulomb friction `[ground] mu` (§6.14).
    Unilateral,
}

impl ContactLaw {
    /// Every law, in the order of their spellings.
    pub const ALL: [ContactLaw; 2] = [ContactLaw::Bilateral, ContactLaw::Unilateral];

    /// The spelling in the file.
    pub fn name(self) -> &'static str {
        match self {
            ContactLaw::Bilateral => "bilateral",
            ContactLaw::Unilateral => "unilateral",
        }
    }
}

/// The simulated plant (the `[plant]` section).
#[derive(Clone, Debug, PartialEq)]
pub struct PlantSpec {
    /// How the standing feet meet the ground.
    pub contact: ContactLaw,
}

impl Default for PlantSpec {
    /// Bilateral for now (spec/06 §6.14, "Status"): the unilateral plant's mode selection
    /// does not yet carry the default walk through its first re-landing, so the default stays
    /// the glued plant whose outputs are unchanged; the intended default is unilateral.
    fn default() -> Self {
        PlantSpec {
            contact: ContactLaw::Bilateral,
        }
    }
}

/// The sole `impactless simulate` puts under a unilateral foot when `[foot]` leaves a side
/// out (spec/06 §6.14): heel 0.05 m, toe 0.15 m, a 0.2 m sole for the 0.65 m leg of Table 1
/// (the paper gives no foot; a human foot is about 0.3 of the leg, 0.26 m here: the shorter
/// sole is the conservative choice), the ankle a quarter of the sole from the heel.
pub const DEFAULT_SOLE: (&str, &str) = ("0.05", "0.15");
