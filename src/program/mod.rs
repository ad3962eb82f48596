//! The program of motion (spec/02-program-of-motion.md): gait parameters, the phase timeline,
//! the motion program constraints (a), (b1) of Eqs. (14)–(15), the material constraints
//! (b2), (c), their Jacobians C, C_b, C_c and complement D_c (Eqs. 16–18), and the nominal
//! motion y_n, ẏ_n, ÿ_n (Eq. 8).

mod constraints;
mod gait;
mod nominal;
mod phases;
mod trajectories;

pub use constraints::{
    complement, complement_from, constraint_jacobian, constraint_jacobian_from,
    constraint_residual, leg_rows, velocity_products, velocity_products_from, ROWS_A,
};
pub use gait::{GaitSpec, Periods, Pose};
pub use nominal::{
    configuration, configuration_algebraic, configuration_transcendental, inverse_kinematics,
    nominal_motion, nominal_motion_dense, program_accelerations, program_velocities,
    KinematicsError, NominalMotion,
};
#[cfg(test)]
pub(crate) use phases::LAID_OUT;
pub use phases::{Instant, Layout, Phase, PhaseKind, Phases, Timeline};
pub use trajectories::{program_targets, HipMotion, PhaseProgram, ProgramTargets, Target};
