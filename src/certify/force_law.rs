//! The h of Eq. (1) a certificate is made for ([`ForceLaw`]), and τ, λ of the walk under
//! that h (`law_dynamics`): the walk's own for the derived h, recomputed by Eqs. (9), (6)
//! and the force program (19) for the printed Appendix h (spec/03-inverse-dynamics.md §3.6).

use crate::inverse_dynamics::{control_torques, reaction_standing_leg};
use crate::linalg::Lu;
use crate::model::{
    forces, forces_printed_appendix, input_matrix, mass_matrix, Coords, Model, Reaction,
};
use crate::program::{complement, leg_rows};
use crate::scalar::Real;
use crate::walk::{Sample, WalkError, WalkPlan};
use std::fmt;
use std::str::FromStr;

/// The h of Eq. (1) a certificate is made for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForceLaw {
    /// The derived h (spec/01-model.md §1.5): the normative model.
    Derived,
    /// The paper's printed Appendix h (errata E1, E2): kept to show its consequence.
    PrintedAppendix,
}

impl ForceLaw {
    /// Both, in the order the command line lists them.
    pub const ALL: [ForceLaw; 2] = [ForceLaw::Derived, ForceLaw::PrintedAppendix];

    /// The law's name (the value the command line takes).
    pub fn name(self) -> &'static str {
        match self {
            ForceLaw::Derived => "derived",
            ForceLaw::PrintedAppendix => "printed-appendix",
        }
    }

    /// What the law is, for the report.
    pub fn describe(self) -> &'static str {
        match self {
            ForceLaw::Derived => "the derived h of spec/01-model.md §1.5",
            ForceLaw::PrintedAppendix => {
                "the paper's printed Appendix h (errata E1, E2; spec/errata.md)"
            }
        }
    }

    /// h(ẏ, y) of this law.
    pub fn h<S: Real>(self, model: &Model<S>, y: &Coords<S>, yd: &Coords<S>) -> Coords<S> {
        match self {
            ForceLaw::Derived => forces(model, y, yd),
            ForceLaw::PrintedAppendix => forces_printed_appendix(model, y, yd),
        }
    }
}

impl fmt::Display for ForceLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ForceLaw {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        ForceLaw::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| format!("expected `derived` or `printed-appendix`, got `{s}`"))
    }
}

/// τ, λ of the walk for the chosen law: the walk's own for the derived h; for another law
/// τ and λ_c of that h, and the force program of the managed leg from that law's λ_b0
/// (spec/03-inverse-dynamics.md §3.6).
pub(super) struct LawDynamics {
    pub(super) h: Coords<f64>,
    pub(super) tau: crate::model::Torques<f64>,
    pub(super) reactions: [Reaction<f64>; 2],
}

pub(super) fn law_dynamics(
    plan: &WalkPlan<f64>,
    s: &Sample<f64>,
    law: ForceLaw,
) -> Result<LawDynamics, WalkError> {
    let m = &s.state.motion;
    let h = law.h(&plan.model, &m.y, &m.yd);
    if law == ForceLaw::Derived {
        return Ok(LawDynamics {
            h,
            tau: s.state.tau,
            reactions: s.state.reactions,
        });
    }
    let phase = &plan.timeline.phases[s.phase];
    let lambda_b = match phase.managed() {
        Some(managed) => {
            // λ_b0 of this law: its Eq. (6) at the end of the preceding SS phase.
            let prev = s.phase - 1;
            let end = plan.state(prev, &plan.programs[prev].duration)?;
            let at_end = Sample {
                phase: prev,
                t: 0.0,
                t_local: plan.programs[prev].duration,
                state: end,
            };
            let l0 = law_dynamics(plan, &at_end, law)?.reactions[managed.index()];
            crate::force_program::cosine_law(&l0, &s.t_local, &plan.programs[s.phase].duration)
        }
        None => Reaction::zeros(),
    };
    let err = |what: &'static str| WalkError {
        phase: phase.name(),
        t: s.t,
        cause: crate::walk::WalkErrorCause::Singular(what),
    };
    let standing = phase.standing;
    let managed_force = leg_rows(&m.c, standing.other()).transpose() * lambda_b;
    let mass = mass_matrix(&plan.model, &m.y);
    let b_t = input_matrix::<f64>().transpose();
    let d_c = complement(&plan.model, &m.y, standing);
    let tau = control_torques(&d_c, &b_t, &mass, &h, &m.ydd, &managed_force)
        .map_err(|_| err("D_c Bᵀ"))?;
    let applied = h + b_t * tau + managed_force;
    let lu = Lu::new(mass).map_err(|_| err("M"))?;
    let c_c0 = m.c0.fixed_rows::<3>(3 + 3 * standing.index()).into_owned();
    let lambda_c = reaction_standing_leg(&lu, &leg_rows(&m.c, standing), &c_c0, &applied)
        .map_err(|_| err("C_c M⁻¹ C_cᵀ"))?;
    let mut reactions = [Reaction::zeros(), Reaction::zeros()];
    reactions[standing.index()] = lambda_c;
    reactions[standing.other().index()] = lambda_b;
    Ok(LawDynamics { h, tau, reactions })
}
