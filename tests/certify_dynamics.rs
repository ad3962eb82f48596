//! Certification of the model of Eq. (1): M(y), h(ẏ, y), ∂V/∂y, B and the orthogonal
//! complement D_c (Eq. 17).
//!
//! Spec: spec/01-model.md §1.4 (M), §1.5 (h), §1.6 (B), §1.7 (energy identity), §1.8 (body
//! Jacobians); spec/02-program-of-motion.md §2.3 (D_c).
//!
//! Independent references:
//! * the Newton–Euler / body-Jacobian form of M and h built in `tests/common` from the body
//!   positions alone (no shared formula with `src/model`), in f64 and in MPFR at 256 bits;
//! * the energy identity ẏᵀh + ½ ẏᵀṀẏ + (∂V/∂y)ẏ = 0 with Ṁ from its own analytic
//!   derivation written below (d/dt of each entry of M, not finite differences);
//! * nalgebra's SVD, symmetric eigen-decomposition and Cholesky (f64) for rank and definiteness.

mod common;

use common::*;
use impactless::model::{
    forces, forces_printed_appendix, input_matrix, mass_matrix, potential_gradient, Coords, Leg,
    Model, ModelSpec, N,
};
use impactless::program::{complement, constraint_jacobian, leg_rows};
use impactless::reference::Mp;
use impactless::Real;
use nalgebra::{DMatrix, SMatrix};
use proptest::prelude::*;

fn model<S: Real>() -> Model<S> {
    ModelSpec::default().to_model::<S>()
}

/// Ṁ = Σ_k (∂M/∂y_k) ẏ_k, derived here entry by entry from M of spec §1.4:
/// μ_j cos θ_j → −μ_j sin θ_j θ̇_j, μ_j sin θ_j → μ_j cos θ_j θ̇_j, μ_T cos θ_T → −μ_T sin θ_T θ̇_T,
/// −μ_T sin θ_T → −μ_T cos θ_T θ̇_T, μ l cos(θ_b − θ_a) → −μ l sin(θ_b − θ_a)(θ̇_b − θ̇_a);
/// the constant entries (m, J's) have zero rate. The μ's are formed here from Table 1.
fn mass_matrix_rate<S: Real>(p: &Model<S>, y: &Coords<S>, yd: &Coords<S>) -> SMatrix<S, N, N> {
    let mu = [
        p.m1.clone() * p.c1.clone() + (p.m2.clone() + p.m3.clone()) * p.l1.clone(),
        p.m2.clone() * p.c2.clone() + p.m3.clone() * p.l2.clone(),
        p.m3.clone() * p.c3.clone(),
    ];
    let mu_t = p.m_t.clone() * p.c_t.clone();
    let mut md = SMatrix::<S, N, N>::zeros();
    for leg in [Leg::R, Leg::L] {
        let c = cols(leg);
        for j in 0..3 {
            let (s, co) = y[c[j]].sin_cos();
            let w = yd[c[j]].clone();
            md[(XH, c[j])] = -(mu[j].clone() * s * w.clone());
            md[(YH, c[j])] = mu[j].clone() * co * w;
        }
        let pair = |a: usize, b: usize, k: S| {
            -(k * (y[c[b]].clone() - y[c[a]].clone()).sin() * (yd[c[b]].clone() - yd[c[a]].clone()))
        };
        md[(c[0], c[1])] = pair(0, 1, mu[1].clone() * p.l1.clone());
        md[(c[0], c[2])] = pair(0, 2, mu[2].clone() * p.l1.clone());
        md[(c[1], c[2])] = pair(1, 2, mu[2].clone() * p.l2.clone());
    }
    let (st, ct) = y[TH_T].sin_cos();
    md[(XH, TH_T)] = -(mu_t.clone() * st * yd[TH_T].clone());
    md[(YH, TH_T)] = -(mu_t * ct * yd[TH_T].clone());
    for i in 0..N {
        for j in 0..i {
            md[(i, j)] = md[(j, i)].clone();
        }
    }
    md
}

/// (residual, scale, kinetic scale) of the energy identity ẏᵀh + ½ ẏᵀṀẏ + (∂V/∂y)ẏ for a
/// given h; the scale is the sum of the absolute values of all the products that are summed,
/// the kinetic scale that of the terms of ½ ẏᵀṀẏ alone (the velocity-product power).
fn energy_identity<S: Real>(
    p: &Model<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
    h: &Coords<S>,
) -> (f64, f64, f64) {
    let md = mass_matrix_rate(p, y, yd);
    let dv = potential_gradient(p, y);
    let half = S::one() / S::from_int(2);
    let mut res = S::zero();
    let mut scale = S::zero();
    let mut kin = S::zero();
    for k in 0..N {
        let a = yd[k].clone() * h[k].clone();
        let b = dv[k].clone() * yd[k].clone();
        scale += a.abs() + b.abs();
        res += a + b;
        for l in 0..N {
            let c = half.clone() * yd[k].clone() * md[(k, l)].clone() * yd[l].clone();
            scale += c.abs();
            kin += c.abs();
            res += c;
        }
    }
    (res.to_f64().abs(), scale.to_f64(), kin.to_f64())
}

/// Relative deviations (M, h, ∂V/∂y, 2T) of the crate's model from the body-Jacobian form.
fn body_jacobian_deviation<S: Real>(p: &Model<S>, y: &Coords<S>, yd: &Coords<S>) -> [f64; 4] {
    let bodies = bodies(p, y, yd);
    let m = mass_matrix(p, y);
    let mb = mass_matrix_from_bodies(&bodies);
    let dm = amax(&(m.clone() - mb)) / amax(&m);
    let h = forces(p, y, yd);
    let hb = forces_from_bodies(p, &bodies);
    // Scale of h: per row, the sum of |terms| Σ_bodies |J_vᵀ| m |g⃗ − J̇_v ẏ| that build it.
    let g = gravity(p);
    let mut hscale = Coords::<S>::zeros();
    for b in &bodies {
        let f = (g.clone() - b.bias.clone()) * b.mass.clone();
        hscale += b.jv.map(|v| v.abs()).transpose() * f.map(|v| v.abs());
    }
    let dh = amax(&(h - hb)) / amax(&hscale);
    let dv = potential_gradient(p, y);
    let dvb = potential_gradient_from_bodies(p, &bodies);
    let dg = amax(&(dv.clone() - dvb)) / amax(&dv);
    // ẏᵀ M ẏ = 2T with T = Σ ½ m|ṙ|² + ½ J_c ω² from the body velocities.
    let (t, _) = energies(p, &bodies, yd);
    let two_t = S::from_int(2) * t;
    let quad = (yd.transpose() * m * yd.clone())[(0, 0)].clone();
    let dt = (quad - two_t.clone()).abs().to_f64() / two_t.to_f64().max(f64::MIN_POSITIVE);
    [dm, dh, dg, dt]
}

#[test]
fn complement_annihilates_constraint_jacobian() {
    let p = model::<f64>();
    for_all("max|D_c C_cᵀ|", 64, arb_state(), |(y, _)| {
        let y = Coords::<f64>::from_row_slice(&y);
        let c = constraint_jacobian(&p, &y);
        let mut worst = 0.0f64;
        for leg in [Leg::R, Leg::L] {
            let prod = complement(&p, &y, leg) * leg_rows(&c, leg).transpose();
            worst = worst.max(prod.amax());
        }
        // Each entry is −l cos θ·1 + 1·l cos θ of the same two rounded products (spec §2.3):
        // the cancellation is exact up to a few ulps of l ≤ 0.35.
        prop_assert!(worst <= 4.0 * f64::EPSILON, "D_c C_cᵀ = {worst:e}");
        Ok(worst)
    });
}

#[test]
fn complement_has_rank_six() {
    let p = model::<f64>();
    let (lo, _) = for_all("σ_min(D_c)", 64, arb_state(), |(y, _)| {
        let y = Coords::<f64>::from_row_slice(&y);
        let c = constraint_jacobian(&p, &y);
        let mut smallest = f64::INFINITY;
        for leg in [Leg::R, Leg::L] {
            let d = complement(&p, &y, leg);
            let sv = DMatrix::from_column_slice(6, N, d.as_slice())
                .svd(false, false)
                .singular_values;
            // Numerical rank: singular values above the SVD's rounding level 1e-12 σ_max.
            let rank = sv.iter().filter(|s| **s > 1e-12 * sv.max()).count();
            prop_assert_eq!(rank, 6);
            // D_c contains I_6 in the columns (θ_c1, θ_c2, θ_o1, θ_o2, θ_o3, θ_T), so
            // D_c D_cᵀ ⪰ I and σ_min ≥ 1 exactly; 1e-12 is the SVD's own rounding.
            prop_assert!(sv.min() >= 1.0 - 1e-12, "σ = {sv}");
            smallest = smallest.min(sv.min());
            // C_c has full row rank 3, so range(C_cᵀ) = null(D_c) (dimension 3).
            let cc = leg_rows(&c, leg);
            let svc = DMatrix::from_column_slice(3, N, cc.as_slice())
                .svd(false, false)
                .singular_values;
            // C_c has unit columns x_H, y_H, θ_c3: σ_min(C_c) ≥ 1 likewise.
            prop_assert!(svc.min() >= 1.0 - 1e-12, "σ(C_c) = {svc}");
        }
        Ok(smallest)
    });
    assert!(lo >= 1.0 - 1e-12);
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let p = model::<f64>();
    let (lo, _) = for_all("λ_min(M)/λ_max(M)", 64, arb_state(), |(y, _)| {
        let y = Coords::<f64>::from_row_slice(&y);
        let m = mass_matrix(&p, &y);
        // Symmetry: the upper and lower entries are the same formula (spec §1.4); any
        // difference beyond one rounding of an entry ≤ 30.9 is a wrong entry.
        prop_assert!((m - m.transpose()).amax() <= f64::EPSILON * m.amax());
        prop_assert!(nalgebra::Cholesky::new(m).is_some(), "Cholesky failed");
        let ev = m.symmetric_eigen().eigenvalues;
        let ratio = ev.min() / ev.max();
        // Eigenvalues carry an absolute error ~ n ε λ_max ≈ 2e-15 λ_max; requiring 1e-10
        // λ_max keeps "positive" from being a rounding accident.
        prop_assert!(ratio > 1e-10, "eigenvalues {ev}");
        Ok(ratio)
    });
    eprintln!("smallest λ_min/λ_max seen: {lo:.3e}");
}

/// The energy identity for the derived h on `cases` random states, in the scalar `S` run in
/// `ctx` (f64, or MPFR at some precision). Returns the largest residual in units of ε·scale.
///
/// The residual is a sum of ~100 products of correctly rounded trig values and parameters,
/// so its error is bounded by a small multiple of ε times Σ|terms| (the scale): the scale is
/// the sum's condition number times |Σ|, measured per state. h itself is a sum of products
/// of the same size (spec §1.5), which adds another few ε of the scale. Measured worst: 0.67 ε
/// (f64, 64 cases; 1.2 ε over 20 000), 0.43 ε (256 bits, 16 cases); 16 ε leaves > 10× and is
/// 10^15 below a wrong term in h, which shows at O(1) of the scale
/// (`printed_appendix_h_fails_energy_identity`).
fn check_energy_identity<S: Real>(what: &str, ctx: S::Context, cases: u32) -> f64 {
    let (_, worst) = for_all(what, cases, arb_state(), |(y, yd)| {
        S::in_context(ctx, || {
            let p = model::<S>();
            let (y, yd) = (lift_vec::<S>(&y), lift_vec::<S>(&yd));
            let (res, scale, _) = energy_identity(&p, &y, &yd, &forces(&p, &y, &yd));
            let ulps = res / (S::epsilon().to_f64() * scale);
            prop_assert!(
                ulps <= 16.0,
                "residual {res:e} = {ulps:.1} ε of scale {scale:e}"
            );
            Ok(ulps)
        })
    });
    worst
}

#[test]
fn energy_identity_holds_for_derived_h() {
    check_energy_identity::<f64>("energy identity, f64 (units of ε·scale)", (), 64);
}

#[test]
fn energy_identity_holds_for_derived_h_in_mpfr() {
    check_energy_identity::<Mp>("energy identity, MPFR 256 (units of ε·scale)", 256, 16);
}

/// The printed Appendix h_i, h_T are −Ṁẏ − ∂V/∂y: they omit the ∂T/∂y of Lagrange's
/// equations (errata E1, E2). Then ẏᵀh_pr + ½ẏᵀṀẏ + V̇ = ẏᵀ(h_pr − h) = −½ẏᵀṀẏ + (the shank
/// row's E3 term) instead of 0: a cubic form in ẏ, of the size of the velocity-product power
/// ½|ẏ|ᵀ|Ṁ||ẏ| itself, that vanishes only on a measure-zero cone of velocities. The gravity
/// parts of h_pr and h agree, so the residual is measured against the velocity-product scale.
#[test]
fn printed_appendix_h_fails_energy_identity() {
    let p = model::<f64>();
    let ratios = std::cell::RefCell::new(Vec::new());
    let (lo, _) = for_all(
        "printed Appendix h: energy residual / velocity-product scale",
        64,
        arb_state(),
        |(y, yd)| {
            let (y, yd) = (lift_vec::<f64>(&y), lift_vec::<f64>(&yd));
            let (res, _, kin) = energy_identity(&p, &y, &yd, &forces_printed_appendix(&p, &y, &yd));
            let (res_ok, scale_ok, _) = energy_identity(&p, &y, &yd, &forces(&p, &y, &yd));
            // Every case: the derived h's residual is ≤ 1e-14 of its full scale (gravity
            // included, ≤ ~1e3 times the kinetic scale), i.e. ≤ ~1e-11 of `kin`; 1e-8 is three
            // orders above any rounding, and hit by chance only within 1e-8 of the zero cone.
            prop_assert!(
                res > 1e-8 * kin,
                "printed h residual only {res:e} of {kin:e}"
            );
            prop_assert!(res > 1e3 * res_ok.max(f64::EPSILON * scale_ok));
            ratios.borrow_mut().push(res / kin);
            Ok(res / kin)
        },
    );
    let mut r = ratios.into_inner();
    r.sort_by(f64::total_cmp);
    let median = r[r.len() / 2];
    let above = r.iter().filter(|v| **v > 1e-3).count() as f64 / r.len() as f64;
    eprintln!(
        "printed h: relative residual min {lo:.3e}, median {median:.3e}, share > 1e-3: {above}"
    );
    // Typical failure is of order one (measured over 20000 random states: median ≈ 0.44, only
    // 0.15 % below 1e-3); 90 % above 1e-3 and a median above 1e-2 leave ample room for
    // sampling noise in 64 cases.
    assert!(
        above >= 0.9,
        "only {above} of the cases fail by more than 1e-3"
    );
    assert!(median > 1e-2, "median relative residual {median:e}");
    // The spec's closed-form example (§1.7): only ẋ_H and θ̇_R1 non-zero gives the residual
    // μ1 θ̇_R1² ẋ_H sin θ_R1 exactly.
    let mut y = Coords::<f64>::zeros();
    let mut yd = Coords::<f64>::zeros();
    y[2] = 0.4;
    y[YH] = 0.55;
    yd[XH] = 0.5;
    yd[2] = 2.0;
    let mu1 = p.m1 * p.c1 + (p.m2 + p.m3) * p.l1;
    let h = forces_printed_appendix(&p, &y, &yd);
    let md = mass_matrix_rate(&p, &y, &yd);
    let signed =
        yd.dot(&h) + 0.5 * (yd.transpose() * md * yd)[(0, 0)] + potential_gradient(&p, &y).dot(&yd);
    let expected = mu1 * 4.0 * 0.5 * 0.4f64.sin();
    eprintln!("printed h, spec example: residual {signed:e}, expected {expected:e}");
    // A handful of roundings of numbers ≤ 300 (the gravity power cancels): 1e-12 absolute.
    assert!((signed - expected).abs() <= 1e-12, "{signed} vs {expected}");
}

/// M, h, ∂V/∂y and ẏᵀMẏ against the body-Jacobian forms on `cases` random states in the
/// scalar `S` (run in `ctx`). Returns the largest deviation in units of ε·κ.
///
/// M, h and ∂V/∂y are sums of ≤ 15 products of rounded parameters and trig values on both
/// sides, compared relative to their own scale (max |M|, Σ|terms| of h, max |∂V/∂y|): κ = 1
/// there, and a few ε per side is the rounding. ẏᵀMẏ sums 81 terms of either sign; its
/// condition number as a sum, κ_T = Σ|ẏ_k M_kl ẏ_l| / ẏᵀMẏ, is measured per state and
/// multiplies the error relative to 2T. Measured worst over the four: 2.4 ε·κ (f64, 64 cases;
/// 4.5 over 20 000), 1.9 ε·κ (256 bits, 16 cases); 16 ε·κ for all four. The parameters are the
/// same rounded decimals on both sides, so only the arithmetic differs.
fn check_body_jacobians<S: Real>(what: &str, ctx: S::Context, cases: u32) -> f64 {
    let (_, worst) = for_all(what, cases, arb_state(), |(y, yd)| {
        S::in_context(ctx, || {
            let p = model::<S>();
            let (y, yd) = (lift_vec::<S>(&y), lift_vec::<S>(&yd));
            let d = body_jacobian_deviation(&p, &y, &yd);
            let m = mass_matrix(&p, &y);
            let terms = SMatrix::<S, N, N>::from_fn(|k, l| {
                (yd[k].clone() * m[(k, l)].clone() * yd[l].clone()).abs()
            });
            let two_t = (yd.transpose() * m * yd.clone())[(0, 0)].to_f64();
            let kappa_t = terms.sum().to_f64() / two_t;
            let eps = S::epsilon().to_f64();
            let mut worst = 0.0f64;
            for (what, v, kappa) in [
                ("M", d[0], 1.0),
                ("h", d[1], 1.0),
                ("∂V/∂y", d[2], 1.0),
                ("2T", d[3], kappa_t),
            ] {
                let units = v / (eps * kappa);
                prop_assert!(
                    units <= 16.0,
                    "{what} deviates {v:e} = {units:.1} ε·κ (κ = {kappa:.2e})"
                );
                worst = worst.max(units);
            }
            Ok(worst)
        })
    });
    worst
}

#[test]
fn mass_matrix_and_forces_match_body_jacobians() {
    check_body_jacobians::<f64>(
        "body Jacobians vs M, h, ∂V/∂y, 2T, f64 (units of ε·κ)",
        (),
        64,
    );
}

#[test]
fn mass_matrix_and_forces_match_body_jacobians_in_mpfr() {
    check_body_jacobians::<Mp>(
        "body Jacobians vs M, h, ∂V/∂y, 2T, MPFR 256 (units of ε·κ)",
        256,
        16,
    );
}

#[test]
fn input_matrix_gives_relative_joint_rates_of_bodies() {
    // The power of the joint torques is Σ τ_ij (ω_distal − ω_proximal), with ω from the body
    // Jacobians J_ω (trunk ω = −θ̇_T): B ẏ must be those relative rates (spec §1.6).
    let p = model::<f64>();
    let b = input_matrix::<f64>();
    for_all(
        "B ẏ vs body relative rates",
        64,
        arb_state(),
        |(y, yd)| {
            let (y, yd) = (lift_vec::<f64>(&y), lift_vec::<f64>(&yd));
            let bd = bodies(&p, &y, &yd);
            let w: Vec<f64> = bd.iter().map(|b| b.omega(&yd)).collect();
            // bodies: R thigh, shank, foot, L thigh, shank, foot, trunk.
            let rel = [
                w[0] - w[6],
                w[1] - w[0],
                w[2] - w[1],
                w[3] - w[6],
                w[4] - w[3],
                w[5] - w[4],
            ];
            let by = b * yd;
            let dev = (0..6).map(|i| (by[i] - rel[i]).abs()).fold(0.0, f64::max);
            // One addition of rates ≤ 5 on each side: ≤ 2 ulp of 10.
            prop_assert!(dev <= 4.0 * f64::EPSILON * 10.0, "B ẏ deviates {dev:e}");
            Ok(dev)
        },
    );
}
