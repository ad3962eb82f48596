//! Inverse dynamics of the constrained biped (Sec. 3; spec/03-inverse-dynamics.md):
//! the nominal control τ_n (Eq. 9), the reactions of the standing leg λ_c (Eq. 6, erratum E6)
//! and the force program of the managed leg λ_bn (Eq. 19), and the whole pipeline at one
//! instant, [`evaluate`] (Eqs. 8 → 9 → 6 → 19).

use crate::linalg::{Lu, Singular};
use crate::model::{forces, input_matrix, mass_matrix, Model, Reaction, Torques, K, N};
use crate::program::{
    complement, leg_rows, nominal_motion, program_targets, KinematicsError, NominalMotion,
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
    Kinematics(KinematicsError),
    /// A matrix of Eq. (6) or (9) is singular.
    Singular(&'static str),
}

/// The inverse dynamics at `t_local` into a phase: the nominal motion (Eq. 8), then τ_n
/// (Eq. 9), λ_bn (Eq. 19) and λ_c (Eq. 6); spec/03-inverse-dynamics.md §3.4–3.6.
///
/// Allocates nothing for fixed-size scalars such as f64 (all matrices are nalgebra
/// fixed-size; see `tests/certify_performance.rs`).
pub fn evaluate<S: Real>(
    model: &Model<S>,
    prog: &PhaseProgram<S>,
    lambda_b0: Option<&Reaction<S>>,
    t_local: &S,
) -> Result<InverseDynamics<S>, WalkErrorCause> {
    let targets = program_targets(prog, t_local);
    let motion = nominal_motion(model, &targets).map_err(WalkErrorCause::Kinematics)?;
    let mass = mass_matrix(model, &motion.y);
    let h = forces(model, &motion.y, &motion.yd);
    let standing = prog.standing;
    let managed = standing.other();
    let lambda_b = match (prog.kind, lambda_b0) {
        (PhaseKind::Double, Some(l0)) => force_program(l0, t_local, &prog.duration),
        _ => Reaction::<S>::zeros(),
    };
    let managed_force: SVector<S, 9> = leg_rows(&motion.c, managed).transpose() * lambda_b.clone();
    let d_c = complement(model, &motion.y, standing);
    let singular = |what| move |_: Singular| WalkErrorCause::Singular(what);
    let b_t = input_matrix::<S>().transpose();
    let tau = control_torques(&d_c, &b_t, &mass, &h, &motion.ydd, &managed_force)
        .map_err(singular("D_c Bᵀ"))?;
    let applied = h + b_t * tau.clone() + managed_force;
    let mass_lu = Lu::new(mass).map_err(singular("M"))?;
    let c_c = leg_rows(&motion.c, standing);
    let c_c0 = motion
        .c0
        .fixed_rows::<3>(3 + 3 * standing.index())
        .into_owned();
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
    let rhs = mass.clone() * ydd.clone() - h.clone() - managed_force.clone();
    Ok(Lu::new(d_c.clone() * b_t.clone())?.solve(&(d_c.clone() * rhs)))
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
    // One solve for M⁻¹ [C_cᵀ | applied].
    let mut rhs = SMatrix::<S, N, 4>::zeros();
    rhs.fixed_columns_mut::<3>(0).copy_from(&c_c.transpose());
    rhs.set_column(3, applied);
    let x = mass_lu.solve(&rhs);
    let g = c_c.clone() * x.fixed_columns::<3>(0);
    let b = c_c0.clone() + c_c.clone() * x.column(3);
    Ok(-Lu::new(g)?.solve(&b))
}

/// Eq. (19): λ_bn(t*) = (λ_b0/2)(1 + cos(π t*/T_d)). Smooth, equal to λ_b0 at t* = 0 and
/// exactly 0 with zero slope at t* = T_d (the cosine of π is −1 in every precision).
pub fn force_program<S: Real>(lambda_b0: &Reaction<S>, t: &S, t_d: &S) -> Reaction<S> {
    let w = (S::one() + (S::pi() * t.clone() / t_d.clone()).cos()) / S::from_int(2);
    lambda_b0.map(|v| v * w.clone())
}
