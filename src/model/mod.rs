//! The seven-link biped of Fig. 1 (spec/01-model.md): parameters (Table 1), kinematics of
//! every joint and centre of mass, the mass matrix M(y), the force vector h(ẏ, y) and the
//! control input matrix B of Eq. (1), M ÿ = h + Bᵀτ.

mod foot;
mod forces;
mod input;
mod kinematics;
mod mass_matrix;
mod params;
mod trig;

pub use foot::{ContactLaw, FootSpec, GroundSpec, PlantSpec, DEFAULT_SOLE};
pub use forces::{forces, forces_from, forces_printed_appendix, potential_gradient};
pub use input::{input_entry, input_matrix, joint_rates, projected_input};
pub use kinematics::{ankle, knee, leg_angles, Leg, LEG_ANGLES, TH_T, X_H, Y_H};
pub use mass_matrix::{mass_matrix, mass_matrix_from};
pub use params::{KneeBranch, Model, ModelSpec};
pub use trig::{SinCos, Trig};

/// Number of generalized coordinates of the "flying" biped, n = 9.
pub const N: usize = 9;
/// Number of control torques, k = 6.
pub const K: usize = 6;
/// Number of ground constraints on one foot, m = 3.
pub const M: usize = 3;

/// Generalized coordinates y = [x_H, y_H, θ_R1, θ_R2, θ_R3, θ_L1, θ_L2, θ_L3, θ_T].
pub type Coords<S> = nalgebra::SVector<S, N>;
/// Torques τ = [τ_R1, τ_R2, τ_R3, τ_L1, τ_L2, τ_L3] (hip, knee, ankle; R then L).
pub type Torques<S> = nalgebra::SVector<S, K>;
/// Reaction of one foot λ = [F_x, F_y, M] (force at the ankle, moment CCW positive; Fig. 3).
pub type Reaction<S> = nalgebra::SVector<S, M>;
