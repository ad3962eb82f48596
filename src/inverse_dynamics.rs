//! Inverse dynamics of the constrained biped (Sec. 3; spec/03-inverse-dynamics.md):
//! the nominal control τ_n (Eq. 9), the reactions of the standing leg λ_c (Eq. 6, erratum E6)
//! and the force program of the managed leg λ_bn (Eq. 19), and the whole pipeline at one
//! instant, [`evaluate`] (Eqs. 8 → 9 → 6 → 19).

use crate::linalg::{mul, tr_mul, Lu, Singular};
use crate::model::{
    forces_from, input_matrix, mass_matrix_from, Leg, Model, Reaction, Torques, K, N,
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
    let mass = mass_matrix_from(model, &motion.trig);
    let h = forces_from(model, &motion.trig, &motion.yd);
    let standing = prog.standing;
    let managed = standing.other();
    let lambda_b = match (prog.kind, lambda_b0) {
        (PhaseKind::Double, Some(l0)) => force_program(l0, t_local, &prog.duration),
        _ => Reaction::<S>::zeros(),
    };
    let managed_force: SVector<S, 9> = tr_mul(&leg_rows(&motion.c, managed), &lambda_b);
    let d_c = complement_from(model, &motion.trig, standing);
    let singular = |what| move |_: Singular| WalkErrorCause::Singular(what);
    let tau = nominal_torques(standing, &d_c, &mass, &h, &motion.ydd, &managed_force);
    let applied = applied_forces(h, &tau, &managed_force);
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
    let mut applied = h;
    for (a, v) in applied
        .iter_mut()
        .zip(tr_mul(&input_matrix::<S>(), tau).iter())
    {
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
    // One solve for M⁻¹ [C_cᵀ | applied].
    let mut rhs = SMatrix::<S, N, 4>::zeros();
    rhs.fixed_columns_mut::<3>(0).copy_from(&c_c.transpose());
    rhs.set_column(3, applied);
    let x = mass_lu.solve(&rhs);
    let g = mul(c_c, &x.fixed_columns::<3>(0));
    // c_c0 + C_c M⁻¹ applied (the sum commutes exactly).
    let mut b = mul(c_c, &x.column(3));
    for (v, c0) in b.iter_mut().zip(c_c0.iter()) {
        v.add_assign_ref(c0);
    }
    Ok(-Lu::new(g)?.solve(&b))
}

/// Eq. (19): λ_bn(t*) = (λ_b0/2)(1 + cos(π t*/T_d)). Smooth, equal to λ_b0 at t* = 0 and
/// exactly 0 with zero slope at t* = T_d (the cosine of π is −1 in every precision).
pub fn force_program<S: Real>(lambda_b0: &Reaction<S>, t: &S, t_d: &S) -> Reaction<S> {
    let w = (S::one() + (S::pi() * t.clone() / t_d.clone()).cos()) / S::from_int(2);
    lambda_b0.map(|v| v * w.clone())
}
