//! The mass matrix M(y) of Eq. (1), Appendix (with errata E4, E5): spec/01-model.md §1.4.

use super::{Coords, Leg, Model, Trig, N, TH_T, X_H, Y_H};
use crate::scalar::Real;
use nalgebra::SMatrix;

/// M(y): symmetric positive definite, 9×9.
///
/// M_HH = diag(m, m); M_Hi = [μ_j cos θ_ij; μ_j sin θ_ij] (j = 1, 2, 3);
/// M_HT = [μ_T cos θ_T, −μ_T sin θ_T]ᵀ; M_ii with J1 + (m2 + m3) l1², μ2 l1 cos(θ2 − θ1),
/// μ3 l1 cos(θ3 − θ1), J2 + m3 l2², μ3 l2 cos(θ3 − θ2), J3; M_TT = J_T; legs and trunk are
/// not coupled to each other.
pub fn mass_matrix<S: Real>(model: &Model<S>, y: &Coords<S>) -> SMatrix<S, N, N> {
    mass_matrix_from(model, &Trig::new(y))
}

/// M from the configuration's trigonometry (the sample path shares `trig` with h, C and D_c;
/// spec/04-numerics.md §4.6). Each entry is the product or sum written above, rounded as
/// written, formed by the by-reference operations (spec/04 §4.1: no operand copies at the
/// reference precision); the lower triangle is copied into its entries in place.
pub fn mass_matrix_from<S: Real>(model: &Model<S>, trig: &Trig<S>) -> SMatrix<S, N, N> {
    let mut m = SMatrix::<S, N, N>::zeros();
    m[(X_H, X_H)].clone_from(&model.mass);
    m[(Y_H, Y_H)].clone_from(&model.mass);
    let mu = [&model.mu1, &model.mu2, &model.mu3];
    let (l1, l2) = (&model.l1, &model.l2);
    // J1 + (m2 + m3) l1² and J2 + m3 l2² (the sums commute exactly).
    let mut d1 = model.m2.clone();
    d1.add_assign_ref(&model.m3);
    d1.mul_assign_ref(&l1.sq());
    d1.add_assign_ref(&model.j1);
    let mut d2 = model.m3.mul_ref(&l2.sq());
    d2.add_assign_ref(&model.j2);
    let product3 = |a: &S, b: &S, c: &S| {
        let mut v = a.mul_ref(b);
        v.mul_assign_ref(c);
        v
    };
    for leg in Leg::BOTH {
        let idx = leg.angles();
        for j in 0..3 {
            let (s, c) = trig.angle(leg, j);
            m[(X_H, idx[j])] = mu[j].mul_ref(c);
            m[(Y_H, idx[j])] = mu[j].mul_ref(s);
        }
        let [(_, c21), (_, c31), (_, c32)] = &trig.diff[leg.index()];
        m[(idx[0], idx[0])].clone_from(&d1);
        m[(idx[1], idx[1])].clone_from(&d2);
        m[(idx[2], idx[2])].clone_from(&model.j3);
        m[(idx[0], idx[1])] = product3(&model.mu2, l1, c21);
        m[(idx[0], idx[2])] = product3(&model.mu3, l1, c31);
        m[(idx[1], idx[2])] = product3(&model.mu3, l2, c32);
    }
    let (s, c) = &trig.trunk;
    m[(X_H, TH_T)] = model.mu_t.mul_ref(c);
    m[(Y_H, TH_T)] = -model.mu_t.mul_ref(s);
    m[(TH_T, TH_T)].clone_from(&model.j_t);
    // m_ij = m_ji below the diagonal: column-major, (i, j) is entry j·N + i, before (j, i).
    let v = m.as_mut_slice();
    for i in 0..N {
        for j in 0..i {
            let (lower, upper) = v.split_at_mut(i * N + j);
            lower[j * N + i].clone_from(&upper[0]);
        }
    }
    m
}
