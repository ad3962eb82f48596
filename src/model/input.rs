//! The control input matrix B of Eq. (1), as printed in the Appendix (spec/01-model.md §1.6).

use super::{Coords, K, N};
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};

/// B (6×9). Row τ_i1 (hip) = e_{θi1} + e_{θT} (θ_T is clockwise-positive, so the reaction
/// torque on the trunk enters with +1), τ_i2 (knee) = e_{θi2} − e_{θi1}, τ_i3 (ankle) =
/// e_{θi3} − e_{θi2}. The generalized force of the torques is Bᵀτ.
pub fn input_matrix<S: Real>() -> SMatrix<S, K, N> {
    let mut b = SMatrix::<S, K, N>::zeros();
    for (leg, first) in [(0usize, 2usize), (1, 5)] {
        let r = 3 * leg;
        b[(r, first)] = S::one();
        b[(r, 8)] = S::one();
        b[(r + 1, first)] = -S::one();
        b[(r + 1, first + 1)] = S::one();
        b[(r + 2, first + 1)] = -S::one();
        b[(r + 2, first + 2)] = S::one();
    }
    b
}

/// B ẏ: the relative joint rates conjugate to τ (power of the torques is τ·(B ẏ)).
pub fn joint_rates<S: Real>(yd: &Coords<S>) -> SVector<S, K> {
    input_matrix::<S>() * yd.clone()
}
