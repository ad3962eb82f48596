//! The control input matrix B of Eq. (1), as printed in the Appendix (spec/01-model.md §1.6).

use super::{Coords, Leg, K, N, TH_T};
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};

/// B (6×9). Row τ_i1 (hip) = e_{θi1} + e_{θT} (θ_T is clockwise-positive, so the reaction
/// torque on the trunk enters with +1), τ_i2 (knee) = e_{θi2} − e_{θi1}, τ_i3 (ankle) =
/// e_{θi3} − e_{θi2}. The generalized force of the torques is Bᵀτ.
pub fn input_matrix<S: Real>() -> SMatrix<S, K, N> {
    SMatrix::<S, K, N>::from_fn(|r, c| match input_entry(r, c) {
        0 => S::zero(),
        1 => S::one(),
        _ => -S::one(),
    })
}

/// The entry (r, c) of B, an integer (0, 1 or −1): [`input_matrix`]'s entries, and the
/// sample path's Bᵀτ without forming B (`inverse_dynamics`, spec/04-numerics.md §4.6).
pub fn input_entry(r: usize, c: usize) -> i8 {
    let (leg, joint) = (r / 3, r % 3);
    let first = 2 + 3 * leg;
    match (joint, c) {
        (0, c) if c == first || c == TH_T => 1,
        (1, c) if c == first => -1,
        (1, c) if c == first + 1 => 1,
        (2, c) if c == first + 1 => -1,
        (2, c) if c == first + 2 => 1,
        _ => 0,
    }
}

/// B ẏ: the relative joint rates conjugate to τ (power of the torques is τ·(B ẏ)).
pub fn joint_rates<S: Real>(yd: &Coords<S>) -> SVector<S, K> {
    input_matrix::<S>() * yd.clone()
}

/// D_c Bᵀ (6×6) for `standing` leg in closed form: the constant integer matrix of
/// spec/03-inverse-dynamics.md §3.4. Row r of D_c has the unit angle entry of column
/// θ_c1, θ_c2, θ_o1, θ_o2, θ_o3, θ_T (spec/02 §2.3) and B has no x_H, y_H columns, so
/// (D_c Bᵀ)_{rj} = B_{j, col_r}: the product is exact in every precision, so forming it here
/// instead of multiplying changes no bit of Eq. (9).
pub fn projected_input<S: Real>(standing: Leg) -> SMatrix<S, K, K> {
    let b = input_matrix::<S>();
    let [c1, c2, _] = standing.angles();
    let [o1, o2, o3] = standing.other().angles();
    let cols = [c1, c2, o1, o2, o3, TH_T];
    SMatrix::<S, K, K>::from_fn(|r, j| b[(j, cols[r])].clone())
}
