//! Certifies the structure-exploiting sample path against the dense general path it replaced
//! (spec/04-numerics.md §4.6), at random states in f64 and at 256 bits.
//!
//! Spec: spec/02-program-of-motion.md §2.4 (the blocks of C, Eq. 8);
//! spec/02-program-of-motion.md §2.3 (D_c, Eq. 17);
//! spec/03-inverse-dynamics.md §3.4 (D_cBᵀ, Eq. 9).
//!
//! Independent references:
//! * Eq. (8) by the generic 9×9 LU of C (`nominal_motion_dense`) — the structured solve claims
//!   the same operations, so the same bits — and, in f64, by nalgebra's own dense LU, a
//!   different implementation, within a bound from κ₁(C);
//! * D_c from the general definition of a complement of C_c: C_c's columns (x_H, y_H, θ_c3)
//!   form a 3×3 block P, and D = [I on the other six columns, −(P⁻¹ C_F)ᵀ on P] spans null(C_c)ᵀ;
//! * Eq. (9) by the 6×6 LU of the product D_c Bᵀ (`control_torques`).

mod common;

use common::*;
use impactless::analysis::conditioning::{
    conditioning_at, matrix_conditioning, projected_input_conditioning,
};
use impactless::inverse_dynamics::{control_torques, nominal_torques};
use impactless::linalg::{condition1, Lu};
use impactless::model::{
    forces_from, input_matrix, mass_matrix, mass_matrix_from, projected_input, Leg, Model,
    ModelSpec, Trig, N,
};
use impactless::program::{
    complement, complement_from, leg_rows, nominal_motion, nominal_motion_dense, ProgramTargets,
    Target,
};
use impactless::reference::{with_precision, Mp};
use impactless::Real;
use nalgebra::{DMatrix, DVector, SMatrix, SVector, Vector2};

/// A small deterministic generator (the states must be reproducible, not cryptographic).
struct Lcg(u64);

impl Lcg {
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Random program targets: hip at height 0.45–0.6 m moving at ±1 m/s, each ankle at a
/// distance 0.1–0.6 m (inside the reach 0.05–0.65 m of Table 1) in a ±50° cone below the hip,
/// with velocities and accelerations of a few m/s and m/s².
fn random_targets<S: Real>(g: &mut Lcg) -> ProgramTargets<S> {
    let mut scalar = |lo, hi| lift::<S>(g.uniform(lo, hi));
    let hip_x = Target {
        pos: scalar(-1.0, 1.0),
        vel: scalar(-1.0, 1.0),
        acc: scalar(-3.0, 3.0),
    };
    let hip_y = scalar(0.45, 0.6);
    let mut ankle = || {
        let (r, a) = (g.uniform(0.1, 0.6), g.uniform(-0.9, 0.9));
        let mut v =
            |lo, hi| Vector2::new(lift::<S>(g.uniform(lo, hi)), lift::<S>(g.uniform(lo, hi)));
        let (vel, acc) = (v(-2.0, 2.0), v(-5.0, 5.0));
        Target {
            pos: Vector2::new(hip_x.pos.clone(), hip_y.clone())
                + Vector2::new(lift::<S>(r * a.sin()), lift::<S>(-r * a.cos())),
            vel,
            acc,
        }
    };
    let ankle = [ankle(), ankle()];
    ProgramTargets {
        hip_x,
        hip_y,
        ankle,
        foot_angle: S::pi() / S::from_int(2),
        foot_sin_cos: (S::pi() / S::from_int(2)).sin_cos(),
    }
}

/// Value equality of two vectors (−0 == +0; a NaN would fail).
fn same<S: Real, const R: usize, const C: usize>(
    a: &SMatrix<S, R, C>,
    b: &SMatrix<S, R, C>,
) -> bool {
    a.iter().zip(b.iter()).all(|(x, y)| x == y)
}

/// Eq. (8) on the leg blocks gives the dense LU's bits, and C, c0 are the same matrices.
fn structured_eq8_is_the_dense_lu<S: Real>(states: usize, seed: u64) {
    let model = ModelSpec::default().to_model::<S>();
    let mut g = Lcg(seed);
    for k in 0..states {
        let p = random_targets::<S>(&mut g);
        let s = nominal_motion(&model, &p).expect("reachable by construction");
        let d = nominal_motion_dense(&model, &p).expect("reachable by construction");
        assert!(same(&s.y, &d.y), "state {k}: y");
        assert!(same(&s.yd, &d.yd), "state {k}: ẏ\n{:?}\n{:?}", s.yd, d.yd);
        assert!(
            same(&s.ydd, &d.ydd),
            "state {k}: ÿ\n{:?}\n{:?}",
            s.ydd,
            d.ydd
        );
        assert!(same(&s.c, &d.c), "state {k}: C");
        assert!(same(&s.c0, &d.c0), "state {k}: c0");
    }
}

#[test]
fn structured_eq8_reproduces_the_dense_lu_in_f64() {
    structured_eq8_is_the_dense_lu::<f64>(2000, 11);
}

#[test]
fn structured_eq8_reproduces_the_dense_lu_at_256_bits() {
    with_precision(256, || structured_eq8_is_the_dense_lu::<Mp>(60, 12));
}

#[test]
fn structured_eq8_agrees_with_nalgebras_lu_within_the_conditioning_bound() {
    let model = ModelSpec::default().to_model::<f64>();
    let mut g = Lcg(13);
    let mut worst = 0.0f64;
    for k in 0..2000 {
        let p = random_targets::<f64>(&mut g);
        let s = nominal_motion(&model, &p).unwrap();
        let kappa = condition1(&s.c).unwrap();
        let lu = DMatrix::from_fn(N, N, |i, j| s.c[(i, j)]).lu();
        // C ẏ = −∂φ/∂t and C ÿ = −c0, re-posed from the structured results' own right-hand
        // sides: C ẏ is exact here up to rounding, so solve C x = C ẏ_structured.
        for (x, name) in [(&s.yd, "ẏ"), (&s.ydd, "ÿ")] {
            let rhs = s.c * x;
            let reference = lu
                .solve(&DVector::from_column_slice(rhs.as_slice()))
                .unwrap();
            let err = (0..N)
                .map(|i| (x[i] - reference[i]).abs())
                .fold(0.0, f64::max);
            let scale = x.amax().max(f64::MIN_POSITIVE);
            // Each LU solve is backward stable: forward error ≤ ~n κ₁ ε of the solution; two
            // solvers plus the product C x give 3·9·κ₁·ε.
            let bound = 27.0 * kappa * f64::EPSILON * scale;
            worst = worst.max(err / (kappa * f64::EPSILON * scale));
            assert!(
                err <= bound,
                "state {k}, {name}: |Δ| = {err:e} > {bound:e} (κ₁ = {kappa})"
            );
        }
    }
    eprintln!("worst |Δ| / (κ₁ ε |x|) = {worst:.3}");
}

/// D_c from the general definition of a complement of C_c (module doc), with P⁻¹ by the LU.
fn general_complement<S: Real>(c_c: &SMatrix<S, 3, N>, standing: Leg) -> SMatrix<S, 6, N> {
    let [c1, c2, c3] = cols(standing);
    let [o1, o2, o3] = cols(standing.other());
    let pivots = [XH, YH, c3];
    let free = [c1, c2, o1, o2, o3, TH_T];
    let p = SMatrix::<S, 3, 3>::from_fn(|i, j| c_c[(i, pivots[j])].clone());
    let f = SMatrix::<S, 3, 6>::from_fn(|i, j| c_c[(i, free[j])].clone());
    let x = Lu::new(p).expect("C_c's unit columns").solve(&f);
    let mut d = SMatrix::<S, 6, N>::zeros();
    for r in 0..6 {
        d[(r, free[r])] = S::one();
        for (i, &col) in pivots.iter().enumerate() {
            d[(r, col)] = -x[(i, r)].clone();
        }
    }
    d
}

fn complement_matches_its_definition<S: Real>(states: usize, seed: u64) {
    let model = ModelSpec::default().to_model::<S>();
    let mut g = Lcg(seed);
    for k in 0..states {
        let p = random_targets::<S>(&mut g);
        let s = nominal_motion(&model, &p).unwrap();
        for leg in Leg::BOTH {
            let c_c = leg_rows(&s.c, leg);
            let general = general_complement(&c_c, leg);
            let closed = complement_from(&model, &s.trig, leg);
            // The (model, y) kernel is the closed form on the trigonometry of y itself (the
            // motion's own is the algebraic form at the reference precisions, certified
            // against it in program::nominal).
            let of_y = complement_from(&model, &Trig::new(&s.y), leg);
            assert!(same(&of_y, &complement(&model, &s.y, leg)), "state {k}");
            // P = I₃ exactly, so the general formula is −C_Fᵀ with no rounding: equal values.
            assert!(
                same(&closed, &general),
                "state {k}, {leg:?}:\n{closed:?}\n{general:?}"
            );
            // And it is a complement: D_c C_cᵀ = 0 up to the rounding of two products
            // (entries ≤ l1 + l2 < 1, so a few ε absolute).
            let r = abs_max(&(closed * c_c.transpose())).to_f64();
            assert!(
                r <= 4.0 * S::epsilon().to_f64(),
                "state {k}: |D_c C_cᵀ| = {r:e}"
            );
        }
    }
}

#[test]
fn closed_form_complement_is_the_general_complement_in_f64() {
    complement_matches_its_definition::<f64>(500, 21);
}

#[test]
fn closed_form_complement_is_the_general_complement_at_256_bits() {
    with_precision(256, || complement_matches_its_definition::<Mp>(30, 22));
}

/// Eq. (9) by substitution equals Eq. (9) through the 6×6 LU of the product D_c Bᵀ.
fn substitution_torques_are_the_lu_torques<S: Real>(states: usize, seed: u64) {
    let model: Model<S> = ModelSpec::default().to_model::<S>();
    let mut g = Lcg(seed);
    let b_t = input_matrix::<S>().transpose();
    for k in 0..states {
        let p = random_targets::<S>(&mut g);
        let s = nominal_motion(&model, &p).unwrap();
        let trig = Trig::new(&s.y);
        let mass = mass_matrix_from(&model, &trig);
        let h = forces_from(&model, &trig, &s.yd);
        let lambda = SVector::<S, 3>::from_fn(|_, _| lift::<S>(g.uniform(-300.0, 300.0)));
        for standing in Leg::BOTH {
            let d_c = complement_from(&model, &trig, standing);
            assert!(same(
                &(d_c.clone() * b_t.clone()),
                &projected_input(standing)
            ));
            let managed = leg_rows(&s.c, standing.other()).transpose() * lambda.clone();
            let dense = control_torques(&d_c, &b_t, &mass, &h, &s.ydd, &managed).unwrap();
            let fast = nominal_torques(standing, &d_c, &mass, &h, &s.ydd, &managed);
            assert!(
                same(&fast, &dense),
                "state {k}, {standing:?}:\n{fast:?}\n{dense:?}"
            );
        }
    }
}

#[test]
fn substitution_torques_reproduce_the_lu_in_f64() {
    substitution_torques_are_the_lu_torques::<f64>(2000, 31);
}

#[test]
fn substitution_torques_reproduce_the_lu_at_256_bits() {
    with_precision(256, || {
        substitution_torques_are_the_lu_torques::<Mp>(40, 32)
    });
}

/// The conditioning check's fast form (κ₁ of D_c Bᵀ once per standing leg, M factored once,
/// the shared trigonometry) gives the κ₁ of the definition: every matrix formed at the
/// configuration and factored on its own (spec/05 §5.1).
fn fast_conditioning_is_the_definition<S: Real>(states: usize, seed: u64) {
    let model: Model<S> = ModelSpec::default().to_model::<S>();
    let mut g = Lcg(seed);
    let b_t = input_matrix::<S>().transpose();
    let per_leg = Leg::BOTH.map(projected_input_conditioning::<S>);
    for k in 0..states {
        let p = random_targets::<S>(&mut g);
        let s = nominal_motion(&model, &p).unwrap();
        for standing in Leg::BOTH {
            let mass = mass_matrix(&model, &s.y);
            let c_c = leg_rows(&s.c, standing);
            let g = Lu::new(mass.clone()).unwrap().solve(&c_c.transpose());
            let definition = [
                condition1(&s.c),
                condition1(&(complement(&model, &s.y, standing) * b_t.clone())),
                condition1(&mass),
                condition1(&(c_c.clone() * g)),
            ];
            let fast = conditioning_at(
                &model,
                &Trig::new(&s.y),
                &s.c,
                standing,
                per_leg[standing.index()].clone(),
            );
            assert_eq!(fast, definition, "state {k}, {standing:?}");
            assert_eq!(
                matrix_conditioning(&model, &s.y, &s.c, standing),
                definition
            );
        }
    }
}

#[test]
fn fast_conditioning_is_the_definition_in_f64() {
    fast_conditioning_is_the_definition::<f64>(1000, 51);
}

#[test]
fn fast_conditioning_is_the_definition_at_256_bits() {
    with_precision(256, || fast_conditioning_is_the_definition::<Mp>(20, 52));
}

#[test]
fn a_changed_sum_order_is_seen_by_the_bitwise_checks() {
    // The bitwise checks above can fail: summing Eq. (9)'s trunk row in another order (the
    // closed-form inverse row of spec/03 §3.4, left to right) changes some τ in the last bit.
    let model = ModelSpec::default().to_model::<f64>();
    let mut g = Lcg(41);
    let mut differ = 0;
    for _ in 0..200 {
        let p = random_targets::<f64>(&mut g);
        let s = nominal_motion(&model, &p).unwrap();
        let trig = Trig::new(&s.y);
        let rhs = mass_matrix_from(&model, &trig) * s.ydd - forces_from(&model, &trig, &s.yd);
        let w = complement_from(&model, &trig, Leg::R) * rhs;
        let lu_order = nominal_torques(
            Leg::R,
            &complement_from(&model, &trig, Leg::R),
            &mass_matrix_from(&model, &trig),
            &forces_from(&model, &trig, &s.yd),
            &s.ydd,
            &SVector::zeros(),
        );
        let inverse_row = -w[0] - w[1] - w[2] - w[3] - w[4] + w[5];
        if inverse_row != lu_order[2] {
            differ += 1;
        }
    }
    assert!(differ > 0, "no state distinguishes the two orders");
}
