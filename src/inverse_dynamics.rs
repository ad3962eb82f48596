//! Inverse dynamics of the constrained biped (Sec. 3; spec/03-inverse-dynamics.md):
//! the nominal control τ_n (Eq. 9), the reactions of the standing leg λ_c (Eq. 6, erratum E6)
//! and the force program of the managed leg λ_bn (Eq. 19 or the ZMP blend,
//! [`crate::force_program`]), and the whole pipeline at one instant, [`evaluate`]
//! (Eqs. 8 → 19 → 9 → 6).

use crate::force_program::ManagedProgram;
use crate::linalg::{mul, product, tr_mul, tr_mul_in_place, Lu, Singular};
use crate::model::{
    forces_from, input_entry, input_matrix, mass_matrix_from, Leg, Model, Reaction, Torques, K, N,
};
use crate::program::{
    complement_from, leg_rows, nominal_motion, program_targets, KinematicsError, NominalMotion,
    PhaseKind, PhaseProgram,
};
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};

/// The inverse dynamics of the nominal walk at one instant: the motion and the forces that
/// produce it.
#[derive(Clone, Debug)]
pub struct InverseDynamics<S: Real> {
    /// y_n, ẏ_n, ÿ_n, C, c0.
    pub motion: NominalMotion<S>,
    /// τ_n (Eq. 9).
    pub tau: Torques<S>,
    /// Ground reaction on the R and L foot: λ_c on the standing leg (Eq. 6), λ_bn on the
    /// managed leg (Eq. 19), zero on a swinging leg.
    pub reactions: [Reaction<S>; 2],
}

/// Why the inverse dynamics cannot be computed at an instant.
#[derive(Clone, Debug, PartialEq)]
pub enum WalkErrorCause {
    /// The program's kinematics failed (out of reach, or C singular).
    Kinematics(KinematicsError),
    /// A matrix of Eq. (6) or (9) is singular.
    Singular(&'static str),
    /// A value left the floating-point range (a numerical blow-up; the text names what).
    NonFinite(&'static str),
    /// The caller asked the computation to stop ([`crate::progress::Cancel`]).
    Interrupted,
    /// The ZMP blend's whole-body wrench does not push the body up (F_y ≤ 0) at this end of a
    /// double support (`"touchdown"` or `"lift-off"`): the ZMP is undefined there.
    NoZmp(&'static str),
    /// The unilateral plant's contact modes (spec/06 §6.14): no candidate mode or several
    /// satisfy the complementarity conditions (the text lists the candidates that fit).
    Contact(String),
}

/// The inverse dynamics at `t_local` into a phase: the nominal motion (Eq. 8), then τ_n
/// (Eq. 9), λ_bn (Eq. 19) and λ_c (Eq. 6); spec/03-inverse-dynamics.md §3.4–3.6.
///
/// Allocates nothing for fixed-size scalars such as f64 (all matrices are nalgebra
/// fixed-size; see `tests/certify_performance.rs`).
pub fn evaluate<S: Real>(
    model: &Model<S>,
    prog: &PhaseProgram<S>,
    program: ManagedProgram<'_, S>,
    t_local: &S,
) -> Result<InverseDynamics<S>, WalkErrorCause> {
    let targets = program_targets(prog, t_local);
    let motion = nominal_motion(model, &targets).map_err(WalkErrorCause::Kinematics)?;
    let mass = mass_matrix_from(model, &motion.trig);
    let h = forces_from(model, &motion.trig, &motion.yd);
    let standing = prog.standing;
    let managed = standing.other();
    let d_c = complement_from(model, &motion.trig, standing);
    let singular = |what| move |_: Singular| WalkErrorCause::Singular(what);
    let c_c = leg_rows(&motion.c, standing);
    let c_c0 = motion
        .c0
        .fixed_rows::<3>(3 + 3 * standing.index())
        .into_owned();
    // The blend factors M to find the whole-body wrench; Eq. (6) below reuses that factor.
    let mut factored = None;
    let program = match prog.kind {
        PhaseKind::Double => program,
        PhaseKind::Single => ManagedProgram::None,
    };
    let lambda_b = program.reaction(t_local, &prog.duration, || {
        let lu = Lu::new(mass.clone()).map_err(singular("M"))?;
        let w = whole_body_wrench(standing, &d_c, &mass, &lu, &h, &motion.ydd, &c_c, &c_c0)
            .map_err(singular("C_c M⁻¹ C_cᵀ"));
        factored = Some(lu);
        w
    })?;
    // C_bᵀλ_b: from C's rows in place at the reference precision (no copy of C_b).
    let managed_force: SVector<S, 9> = if S::IN_PLACE {
        tr_mul_in_place(
            &motion.c.fixed_rows::<3>(3 + 3 * managed.index()),
            &lambda_b,
        )
    } else {
        tr_mul(&leg_rows(&motion.c, managed), &lambda_b)
    };
    let tau = nominal_torques(standing, &d_c, &mass, &h, &motion.ydd, &managed_force);
    let applied = applied_forces(h, &tau, &managed_force);
    let mass_lu = match factored {
        Some(lu) => lu,
        None => Lu::new(mass).map_err(singular("M"))?,
    };
    let lambda_c =
        reaction_standing_leg(&mass_lu, &c_c, &c_c0, &applied).map_err(singular("C_c M⁻¹ C_cᵀ"))?;
    let mut reactions = [Reaction::<S>::zeros(), Reaction::<S>::zeros()];
    reactions[standing.index()] = lambda_c;
    reactions[managed.index()] = lambda_b;
    Ok(InverseDynamics {
        motion,
        tau,
        reactions,
    })
}

/// Eq. (9): τ_n = (D_c Bᵀ)⁻¹ D_c (M ÿ_n − h − C_bᵀ λ_bn).
///
/// `b_t` is Bᵀ (`input_matrix().transpose()`); `managed_force` is C_bᵀ λ_bn (zero in single
/// support). D_c Bᵀ is the constant matrix of spec/03 §3.4, invertible for either standing leg.
pub fn control_torques<S: Real>(
    d_c: &SMatrix<S, K, N>,
    b_t: &SMatrix<S, N, K>,
    mass: &SMatrix<S, N, N>,
    h: &SVector<S, N>,
    ydd: &SVector<S, N>,
    managed_force: &SVector<S, N>,
) -> Result<Torques<S>, Singular> {
    let d_c_bt = d_c.clone() * b_t.clone();
    let w = mul(d_c, &dynamic_residual(mass, h, ydd, managed_force));
    Ok(Lu::new(d_c_bt)?.solve(&w))
}

/// Eq. (9) on the structure of D_cBᵀ (spec/03 §3.4, spec/04-numerics.md §4.6): with
/// w = D_c (M ÿ − h − C_bᵀλ_b), the rows of D_cBᵀ say τ_c1 − τ_c2 = w0, τ_c2 − τ_c3 = w1,
/// τ_o1 − τ_o2 = w2, τ_o2 − τ_o3 = w3, τ_o3 = w4, τ_c1 + τ_o1 = w5 (c standing, o the other
/// leg; τ_i = (hip, knee, ankle)), solved by substitution. The sums are taken in the order
/// the pivoted 6×6 LU of [`control_torques`] takes them, so τ is the same to the last bit.
pub fn nominal_torques<S: Real>(
    standing: Leg,
    d_c: &SMatrix<S, K, N>,
    mass: &SMatrix<S, N, N>,
    h: &SVector<S, N>,
    ydd: &SVector<S, N>,
    managed_force: &SVector<S, N>,
) -> Torques<S> {
    let w = mul(d_c, &dynamic_residual(mass, h, ydd, managed_force));
    let o3 = w[4].clone();
    let o2 = w[3].clone() + o3.clone();
    let o1 = w[2].clone() + o2.clone();
    let c3 = match standing {
        // The LU pivots the trunk row (w5) after the standing leg's rows: w5 − w0 − w1 − τ_o1.
        Leg::R => w[5].clone() - w[0].clone() - w[1].clone() - o1.clone(),
        // L standing: the trunk row is eliminated by all five others in τ order.
        Leg::L => {
            w[5].clone() - w[2].clone() - w[3].clone() - w[4].clone() - w[0].clone() - w[1].clone()
        }
    };
    let c2 = w[1].clone() + c3.clone();
    let c1 = w[0].clone() + c2.clone();
    let (c, o) = (3 * standing.index(), 3 * standing.other().index());
    let mut tau = Torques::<S>::zeros();
    tau[c] = c1;
    tau[c + 1] = c2;
    tau[c + 2] = c3;
    tau[o] = o1;
    tau[o + 1] = o2;
    tau[o + 2] = o3;
    tau
}

/// h + Bᵀτ + C_bᵀλ_b (the forces of Eq. 6), summed left to right; in place for an
/// [`Real::IN_PLACE`] scalar, with the roundings of `h + b_t * tau + managed_force`.
fn applied_forces<S: Real>(
    h: SVector<S, N>,
    tau: &Torques<S>,
    managed_force: &SVector<S, N>,
) -> SVector<S, N> {
    if !S::IN_PLACE {
        return h + input_matrix::<S>().transpose() * tau + managed_force;
    }
    // Bᵀτ as `tr_mul(&input_matrix(), tau)` computes it, reading B's integer entries.
    let (zero, one, minus_one) = (S::zero(), S::one(), -S::one());
    let b = |k: usize, i: usize| match input_entry(k, i) {
        0 => &zero,
        1 => &one,
        _ => &minus_one,
    };
    let torque = product::<S, N, K, 1>(|i, k| b(k, i), |k, _| &tau[k]);
    let mut applied = h;
    for (a, v) in applied.iter_mut().zip(torque.iter()) {
        a.add_assign_ref(v);
    }
    for (a, v) in applied.iter_mut().zip(managed_force.iter()) {
        a.add_assign_ref(v);
    }
    applied
}

/// M ÿ − h − C_bᵀλ_b (the bracket of Eq. 9); in place for an [`Real::IN_PLACE`] scalar,
/// with the roundings of `mass * ydd - h - managed_force`.
fn dynamic_residual<S: Real>(
    mass: &SMatrix<S, N, N>,
    h: &SVector<S, N>,
    ydd: &SVector<S, N>,
    managed_force: &SVector<S, N>,
) -> SVector<S, N> {
    if !S::IN_PLACE {
        return mass * ydd - h - managed_force;
    }
    let mut r = mul(mass, ydd);
    for ((v, h), f) in r.iter_mut().zip(h.iter()).zip(managed_force.iter()) {
        v.sub_assign_ref(h);
        v.sub_assign_ref(f);
    }
    r
}

/// Eq. (6), corrected (erratum E6):
/// λ_c = −(C_c M⁻¹ C_cᵀ)⁻¹ [c_c0 + C_c M⁻¹ (h + Bᵀτ + C_bᵀλ_b)].
///
/// `applied` is h + Bᵀτ + C_bᵀλ_b; `mass_lu` the factored M.
pub fn reaction_standing_leg<S: Real>(
    mass_lu: &Lu<S, N>,
    c_c: &SMatrix<S, 3, N>,
    c_c0: &SVector<S, 3>,
    applied: &SVector<S, N>,
) -> Result<Reaction<S>, Singular> {
    // One solve for M⁻¹ [C_cᵀ | applied] (the right-hand side read from C_c and `applied`).
    let x = mass_lu.solve_from::<4>(|i, j| {
        if j < 3 {
            c_c[(j, i)].clone()
        } else {
            applied[i].clone()
        }
    });
    let g = mul(c_c, &x.fixed_columns::<3>(0));
    // c_c0 + C_c M⁻¹ applied (the sum commutes exactly).
    let mut b = mul(c_c, &x.column(3));
    for (v, c0) in b.iter_mut().zip(c_c0.iter()) {
        v.add_assign_ref(c0);
    }
    Ok(-Lu::new(g)?.solve(&b))
}

/// The whole-body ground wrench W_c of the nominal motion at the standing ankle: Eq. (6)
/// with λ_b = 0 (and τ from Eq. (9) with λ_b = 0), i.e. the reaction the standing foot would
/// need if it carried everything (spec/03 §3.13). Every λ_b gives λ_c = W_c − T λ_b.
#[allow(clippy::too_many_arguments)]
pub fn whole_body_wrench<S: Real>(
    standing: Leg,
    d_c: &SMatrix<S, K, N>,
    mass: &SMatrix<S, N, N>,
    mass_lu: &Lu<S, N>,
    h: &SVector<S, N>,
    ydd: &SVector<S, N>,
    c_c: &SMatrix<S, 3, N>,
    c_c0: &SVector<S, 3>,
) -> Result<Reaction<S>, Singular> {
    let none = SVector::<S, N>::zeros();
    let tau = nominal_torques(standing, d_c, mass, h, ydd, &none);
    let applied = applied_forces(h.clone(), &tau, &none);
    reaction_standing_leg(mass_lu, c_c, c_c0, &applied)
}
