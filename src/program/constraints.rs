//! Constraints φ(y, t) = 0 (Eqs. 2, 14, 15), their Jacobian C = ∂φ/∂y (Eqs. 16, 18), the
//! velocity-product part Ċẏ of φ̈, and the orthogonal complement D_c (Eq. 17).
//!
//! Row order: (a) x_H, y_H, θ_T in rows 0–2; leg R in rows 3–5, leg L in rows 6–8, each
//! [ankle x, ankle y, θ_i3]. The roles (b) and (c) select leg rows (spec §2.2).

use super::trajectories::ProgramTargets;
use crate::model::{ankle, Coords, Leg, Model, Trig, N, TH_T, X_H, Y_H};
use crate::scalar::Real;
use nalgebra::{SMatrix, SVector};

/// Number of upper-body program constraints (a), l = 3.
pub const ROWS_A: usize = 3;

fn leg_row0(leg: Leg) -> usize {
    ROWS_A + 3 * leg.index()
}

/// φ(y, t) for the program `p` (Eqs. 14, 15): zero on the nominal motion.
pub fn constraint_residual<S: Real>(
    model: &Model<S>,
    y: &Coords<S>,
    p: &ProgramTargets<S>,
) -> SVector<S, N> {
    let mut phi = SVector::<S, N>::zeros();
    phi[0] = y[X_H].clone() - p.hip_x.pos.clone();
    phi[1] = y[Y_H].clone() - p.hip_y.clone();
    phi[2] = y[TH_T].clone();
    for leg in Leg::BOTH {
        let r = leg_row0(leg);
        let a = ankle(model, y, leg);
        let target = &p.ankle[leg.index()].pos;
        phi[r] = a.x.clone() - target.x.clone();
        phi[r + 1] = a.y.clone() - target.y.clone();
        phi[r + 2] = y[leg.angles()[2]].clone() - p.foot_angle.clone();
    }
    phi
}

/// C = ∂φ/∂y (9×9). Leg rows: [1, 0, l1 cos θ1, l2 cos θ2, 0], [0, 1, l1 sin θ1, l2 sin θ2, 0],
/// [0, 0, 0, 0, 1] in the columns (x_H, y_H, θ_i1, θ_i2, θ_i3).
pub fn constraint_jacobian<S: Real>(model: &Model<S>, y: &Coords<S>) -> SMatrix<S, N, N> {
    constraint_jacobian_from(model, &Trig::new(y))
}

/// C from the configuration's trigonometry (spec/04-numerics.md §4.6).
pub fn constraint_jacobian_from<S: Real>(model: &Model<S>, trig: &Trig<S>) -> SMatrix<S, N, N> {
    let mut c = SMatrix::<S, N, N>::zeros();
    c[(0, X_H)] = S::one();
    c[(1, Y_H)] = S::one();
    c[(2, TH_T)] = S::one();
    for leg in Leg::BOTH {
        let r = leg_row0(leg);
        let idx = leg.angles();
        let (s1, c1) = trig.angle(leg, 0).clone();
        let (s2, c2) = trig.angle(leg, 1).clone();
        c[(r, X_H)] = S::one();
        c[(r, idx[0])] = model.l1.clone() * c1;
        c[(r, idx[1])] = model.l2.clone() * c2;
        c[(r + 1, Y_H)] = S::one();
        c[(r + 1, idx[0])] = model.l1.clone() * s1;
        c[(r + 1, idx[1])] = model.l2.clone() * s2;
        c[(r + 2, idx[2])] = S::one();
    }
    c
}

/// The three rows of `c` (any 9-column matrix in constraint-row order) that belong to `leg`:
/// C_c for the standing leg, C_b for the managed one (Eqs. 16, 18).
pub fn leg_rows<S: Real>(c: &SMatrix<S, N, N>, leg: Leg) -> SMatrix<S, 3, N> {
    // Indexed copy: nalgebra's strided view iterator (`fixed_rows().into_owned()`) took a
    // third of an f64 sample (spec/04-numerics.md §4.6).
    let r = leg_row0(leg);
    SMatrix::from_fn(|i, j| c[(r + i, j)].clone())
}

/// Ċẏ: the velocity-product part of φ̈ (spec §2.6, erratum E9). Leg rows
/// [−l1 sin θ1 θ̇1² − l2 sin θ2 θ̇2², l1 cos θ1 θ̇1² + l2 cos θ2 θ̇2², 0]; rows (a) vanish.
pub fn velocity_products<S: Real>(
    model: &Model<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> SVector<S, N> {
    velocity_products_from(model, &Trig::new(y), yd)
}

/// Ċẏ from the configuration's trigonometry (spec/04-numerics.md §4.6).
pub fn velocity_products_from<S: Real>(
    model: &Model<S>,
    trig: &Trig<S>,
    yd: &Coords<S>,
) -> SVector<S, N> {
    let mut v = SVector::<S, N>::zeros();
    for leg in Leg::BOTH {
        let r = leg_row0(leg);
        let idx = leg.angles();
        let (s1, c1) = trig.angle(leg, 0).clone();
        let (s2, c2) = trig.angle(leg, 1).clone();
        let a1 = model.l1.clone() * yd[idx[0]].sq();
        let a2 = model.l2.clone() * yd[idx[1]].sq();
        v[r] = -(a1.clone() * s1 + a2.clone() * s2);
        v[r + 1] = a1 * c1 + a2 * c2;
    }
    v
}

/// D_c (6×9, Eq. 17) for `standing` leg i: rows [−l1 cos θ_i1, −l1 sin θ_i1, e_{θi1}],
/// [−l2 cos θ_i2, −l2 sin θ_i2, e_{θi2}], then unit rows on the other leg's three angles and
/// θ_T. D_c C_cᵀ = 0 and rank D_c = 6 (spec §2.2).
pub fn complement<S: Real>(model: &Model<S>, y: &Coords<S>, standing: Leg) -> SMatrix<S, 6, N> {
    complement_from(model, &Trig::new(y), standing)
}

/// D_c from the configuration's trigonometry (spec/04-numerics.md §4.6).
pub fn complement_from<S: Real>(
    model: &Model<S>,
    trig: &Trig<S>,
    standing: Leg,
) -> SMatrix<S, 6, N> {
    let mut d = SMatrix::<S, 6, N>::zeros();
    let idx = standing.angles();
    let (s1, c1) = trig.angle(standing, 0).clone();
    let (s2, c2) = trig.angle(standing, 1).clone();
    d[(0, X_H)] = -(model.l1.clone() * c1);
    d[(0, Y_H)] = -(model.l1.clone() * s1);
    d[(0, idx[0])] = S::one();
    d[(1, X_H)] = -(model.l2.clone() * c2);
    d[(1, Y_H)] = -(model.l2.clone() * s2);
    d[(1, idx[1])] = S::one();
    let other = standing.other().angles();
    for (row, col) in [(2, other[0]), (3, other[1]), (4, other[2]), (5, TH_T)] {
        d[(row, col)] = S::one();
    }
    d
}
