//! Inverse dynamics of the constrained biped (Sec. 3; spec/03-inverse-dynamics.md):
//! the nominal control τ_n (Eq. 9), the reactions of the standing leg λ_c (Eq. 6, erratum E6)
//! and the force program of the managed leg λ_bn (Eq. 19).

use crate::linalg::{Lu, Singular};
use crate::model::{Reaction, Torques, K, N};
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};

/// Eq. (9): τ_n = (D_c Bᵀ)⁻¹ D_c (M ÿ_n − h − C_bᵀ λ_bn).
///
/// `b_t` is Bᵀ (`input_matrix().transpose()`); `managed_force` is C_bᵀ λ_bn (zero in single
/// support). D_c Bᵀ is the constant matrix of spec/03 §2, invertible for either standing leg.
pub fn control_torques<S: Real>(
    d_c: &SMatrix<S, K, N>,
    b_t: &SMatrix<S, N, K>,
    mass: &SMatrix<S, N, N>,
    h: &SVector<S, N>,
    ydd: &SVector<S, N>,
    managed_force: &SVector<S, N>,
) -> Result<Torques<S>, Singular> {
    let d_c_bt = d_c.clone() * b_t.clone();
    control_torques_projected(d_c, &d_c_bt, mass, h, ydd, managed_force)
}

/// Eq. (9) with D_cBᵀ given: the sample path passes the constant of spec/03 §3.4
/// (`model::projected_input`) instead of forming the product (spec/04-numerics.md §4.5).
pub fn control_torques_projected<S: Real>(
    d_c: &SMatrix<S, K, N>,
    d_c_bt: &SMatrix<S, K, K>,
    mass: &SMatrix<S, N, N>,
    h: &SVector<S, N>,
    ydd: &SVector<S, N>,
    managed_force: &SVector<S, N>,
) -> Result<Torques<S>, Singular> {
    let rhs = mass.clone() * ydd.clone() - h.clone() - managed_force.clone();
    Ok(Lu::new(d_c_bt.clone())?.solve(&(d_c.clone() * rhs)))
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
