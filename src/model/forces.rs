//! The force vector h(ẏ, y) of Eq. (1): centrifugal terms and gravity (spec/01-model.md §1.5),
//! derived by Lagrange, h = −Ṁẏ + ∂T/∂y − ∂V/∂y; and the printed Appendix h, kept literally
//! as erratum E1/E2 (spec/errata.md) so that the suite can show it is wrong.

use super::{leg_angles, Coords, Leg, Model, Trig, N, TH_T, X_H, Y_H};
use crate::scalar::Real;
use nalgebra::SVector;

/// h(ẏ, y), derived (spec/01-model.md §1.5):
///
/// h_H = [μ_T θ̇_T² sin θ_T + Σ μ_j θ̇_ij² sin θ_ij, μ_T θ̇_T² cos θ_T − Σ μ_j θ̇_ij² cos θ_ij − m g],
/// h_i1 = μ2 l1 θ̇2² sin(θ2 − θ1) + μ3 l1 θ̇3² sin(θ3 − θ1) − g μ1 sin θ1,
/// h_i2 = −μ2 l1 θ̇1² sin(θ2 − θ1) + μ3 l2 θ̇3² sin(θ3 − θ2) − g μ2 sin θ2,
/// h_i3 = −μ3 l1 θ̇1² sin(θ3 − θ1) − μ3 l2 θ̇2² sin(θ3 − θ2) − g μ3 sin θ3,
/// h_T = g μ_T sin θ_T.
pub fn forces<S: Real>(model: &Model<S>, y: &Coords<S>, yd: &Coords<S>) -> SVector<S, N> {
    forces_from(model, &Trig::new(y), yd)
}

/// h from the configuration's trigonometry (shared with M, C and D_c in the sample path;
/// spec/04-numerics.md §4.6). Every product and sum is rounded as the formula above is
/// written, left to right; the by-reference operations (spec/04 §4.1) only spare the copies.
pub fn forces_from<S: Real>(model: &Model<S>, trig: &Trig<S>, yd: &Coords<S>) -> SVector<S, N> {
    let mut h = SVector::<S, N>::zeros();
    let g = &model.g;
    let mu = [&model.mu1, &model.mu2, &model.mu3];
    let (l1, l2) = (&model.l1, &model.l2);
    let product3 = |a: &S, b: &S, c: &S| {
        let mut v = a.mul_ref(b);
        v.mul_assign_ref(c);
        v
    };
    let (st, ct) = &trig.trunk;
    let wt2 = yd[TH_T].sq();
    h[X_H] = product3(&model.mu_t, &wt2, st);
    h[Y_H] = product3(&model.mu_t, &wt2, ct);
    h[Y_H].sub_assign_ref(&model.mass.mul_ref(g));
    let k12 = model.mu2.mul_ref(l1);
    let k13 = model.mu3.mul_ref(l1);
    let k23 = model.mu3.mul_ref(l2);
    for leg in Leg::BOTH {
        let idx = leg.angles();
        let w2: [S; 3] = std::array::from_fn(|j| yd[idx[j]].sq());
        for j in 0..3 {
            let (s, c) = trig.angle(leg, j);
            h[X_H].add_assign_ref(&product3(mu[j], &w2[j], s));
            h[Y_H].sub_assign_ref(&product3(mu[j], &w2[j], c));
            // Gravity −∂V/∂θ_ij = −g μ_j sin θ_ij.
            h[idx[j]] = -product3(g, mu[j], s);
        }
        let [(s21, _), (s31, _), (s32, _)] = &trig.diff[leg.index()];
        let mut t = product3(&k12, &w2[1], s21);
        t.add_assign_ref(&product3(&k13, &w2[2], s31));
        h[idx[0]].add_assign_ref(&t);
        let mut t = product3(&k23, &w2[2], s32);
        t.sub_assign_ref(&product3(&k12, &w2[0], s21));
        h[idx[1]].add_assign_ref(&t);
        let mut t = product3(&k13, &w2[0], s31);
        t.add_assign_ref(&product3(&k23, &w2[1], s32));
        h[idx[2]].sub_assign_ref(&t);
    }
    h[TH_T] = product3(g, &model.mu_t, st);
    h
}

/// The Appendix's printed h_i and h_T, implemented literally (erratum E1, E2): the terms
/// μ_j θ̇_j (ẋ_H sin θ_j − ẏ_H cos θ_j), μ_T θ̇_T (ẋ_H sin θ_T + ẏ_H cos θ_T) that ∂T/∂y cancels,
/// couplings μ2 l1 θ̇2 (θ̇2 − θ̇1) sin(θ2 − θ1) without the ∂T/∂θ part, and the shank row's foot
/// term with (θ3 − θ1). h_H is as printed, which agrees with the derivation.
///
/// Not used by the walk: it exists so `printed_appendix_h_fails_energy_identity` can show
/// the printed formulas violate energy conservation.
pub fn forces_printed_appendix<S: Real>(
    model: &Model<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
) -> SVector<S, N> {
    let mut h = forces(model, y, yd);
    let g = &model.g;
    let (xd, ydot) = (yd[X_H].clone(), yd[Y_H].clone());
    let mu = [&model.mu1, &model.mu2, &model.mu3];
    let (l1, l2) = (&model.l1, &model.l2);
    for leg in Leg::BOTH {
        let idx = leg.angles();
        let th = leg_angles(y, leg);
        let w: [S; 3] = std::array::from_fn(|j| yd[idx[j]].clone());
        let lin = |j: usize| {
            let (s, c) = th[j].sin_cos();
            mu[j].clone() * w[j].clone() * (xd.clone() * s - ydot.clone() * c)
        };
        let s21 = (th[1].clone() - th[0].clone()).sin();
        let s31 = (th[2].clone() - th[0].clone()).sin();
        let s32 = (th[2].clone() - th[1].clone()).sin();
        h[idx[0]] = lin(0)
            + model.mu2.clone()
                * l1.clone()
                * w[1].clone()
                * (w[1].clone() - w[0].clone())
                * s21.clone()
            + model.mu3.clone()
                * l1.clone()
                * w[2].clone()
                * (w[2].clone() - w[0].clone())
                * s31.clone()
            - g.clone() * mu[0].clone() * th[0].sin();
        h[idx[1]] = lin(1)
            + model.mu2.clone() * l1.clone() * w[0].clone() * (w[1].clone() - w[0].clone()) * s21
            + model.mu3.clone()
                * l2.clone()
                * w[2].clone()
                * (w[2].clone() - w[0].clone())
                * s31.clone()
            - g.clone() * mu[1].clone() * th[1].sin();
        h[idx[2]] = lin(2)
            + model.mu3.clone() * l1.clone() * w[0].clone() * (w[2].clone() - w[0].clone()) * s31
            + model.mu3.clone() * l2.clone() * w[1].clone() * (w[2].clone() - w[1].clone()) * s32
            - g.clone() * mu[2].clone() * th[2].sin();
    }
    let (st, ct) = y[TH_T].sin_cos();
    h[TH_T] = model.mu_t.clone() * yd[TH_T].clone() * (xd * st.clone() + ydot * ct)
        + model.mu_t.clone() * g.clone() * st;
    h
}

/// ∂V/∂y, the gradient of the potential V = g[m y_H − Σ_i (μ1 cos θ_i1 + μ2 cos θ_i2 +
/// μ3 cos θ_i3) + μ_T cos θ_T] (spec/01-model.md §1.5); the gravity part of h is −∂V/∂y.
pub fn potential_gradient<S: Real>(model: &Model<S>, y: &Coords<S>) -> SVector<S, N> {
    let mut dv = SVector::<S, N>::zeros();
    let g = &model.g;
    dv[Y_H] = model.mass.clone() * g.clone();
    let mu = [&model.mu1, &model.mu2, &model.mu3];
    for leg in Leg::BOTH {
        let idx = leg.angles();
        for j in 0..3 {
            dv[idx[j]] = g.clone() * mu[j].clone() * y[idx[j]].sin();
        }
    }
    dv[TH_T] = -(g.clone() * model.mu_t.clone() * y[TH_T].sin());
    dv
}
