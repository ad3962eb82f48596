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
/// spec/04-numerics.md §4.6).
pub fn mass_matrix_from<S: Real>(model: &Model<S>, trig: &Trig<S>) -> SMatrix<S, N, N> {
    let mut m = SMatrix::<S, N, N>::zeros();
    m[(X_H, X_H)] = model.mass.clone();
    m[(Y_H, Y_H)] = model.mass.clone();
    let mu = [&model.mu1, &model.mu2, &model.mu3];
    for leg in Leg::BOTH {
        let idx = leg.angles();
        for j in 0..3 {
            let (s, c) = trig.angle(leg, j);
            m[(X_H, idx[j])] = mu[j].clone() * c.clone();
            m[(Y_H, idx[j])] = mu[j].clone() * s.clone();
        }
        let [(_, c21), (_, c31), (_, c32)] = &trig.diff[leg.index()];
        let (l1, l2) = (&model.l1, &model.l2);
        m[(idx[0], idx[0])] = model.j1.clone() + (model.m2.clone() + model.m3.clone()) * l1.sq();
        m[(idx[1], idx[1])] = model.j2.clone() + model.m3.clone() * l2.sq();
        m[(idx[2], idx[2])] = model.j3.clone();
        m[(idx[0], idx[1])] = model.mu2.clone() * l1.clone() * c21.clone();
        m[(idx[0], idx[2])] = model.mu3.clone() * l1.clone() * c31.clone();
        m[(idx[1], idx[2])] = model.mu3.clone() * l2.clone() * c32.clone();
    }
    let (s, c) = &trig.trunk;
    m[(X_H, TH_T)] = model.mu_t.clone() * c.clone();
    m[(Y_H, TH_T)] = -(model.mu_t.clone() * s.clone());
    m[(TH_T, TH_T)] = model.j_t.clone();
    for i in 0..N {
        for j in 0..i {
            m[(i, j)] = m[(j, i)].clone();
        }
    }
    m
}
