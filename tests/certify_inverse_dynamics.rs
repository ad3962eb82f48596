//! Certification of the inverse dynamics: τ_n (Eq. 9), λ_c (Eq. 6, erratum E6) and the force
//! program λ_bn (Eq. 19) along the default walk.
//!
//! Spec: spec/03-inverse-dynamics.md (constrained equations, projection, τ_n, λ_c, λ_bn,
//! static check, forward dynamics); spec/01-model.md §1.8 for the model used as reference.
//!
//! Independent references:
//! * the full constrained equation of motion M ÿ = h + Bᵀτ + C_cᵀλ_c + C_bᵀλ_b with M, h and
//!   the constraint Jacobians from the body kinematics of `tests/common` (not `src/model`),
//!   in f64 along the whole walk and in MPFR at 256 bits at 9 instants per phase;
//! * the constrained forward dynamics (saddle-point system solved by nalgebra's dense LU in
//!   f64), fed with τ_n (and λ_bn), which must give back ÿ_n and the walk's reactions;
//! * the statics of the start pose (F_Ly = m g, τ_R3 = m3 g c3).

mod common;

use approx::{assert_abs_diff_eq, assert_relative_eq};
use common::*;
use impactless::inverse_dynamics::InverseDynamics;
use impactless::linalg::{condition1, Lu};
use impactless::model::{input_matrix, Coords, Leg, Model, ModelSpec, N};
use impactless::program::{GaitSpec, PhaseKind};
use impactless::reference::{with_precision, Mp};
use impactless::walk::WalkPlan;
use impactless::Real;
use nalgebra::{DMatrix, DVector, SMatrix, Vector3};
use rug::Rational;

/// Leg constraint rows [J_v(ankle); e_θ3] (3×9) and their velocity-product part
/// [J̇_v ẏ; 0] (the c0 of a fixed foot), from the own ankle kinematics.
fn foot_constraint<S: Real>(
    model: &Model<S>,
    y: &Coords<S>,
    yd: &Coords<S>,
    leg: Leg,
) -> (SMatrix<S, 3, N>, Vector3<S>) {
    let [c1, c2, c3] = cols(leg);
    let (_, jv, bias) = leg_point(y, yd, &[(c1, model.l1.clone()), (c2, model.l2.clone())]);
    let mut c = SMatrix::<S, 3, N>::zeros();
    c.fixed_rows_mut::<2>(0).copy_from(&jv);
    c[(2, c3)] = S::one();
    (c, Vector3::new(bias.x.clone(), bias.y.clone(), S::zero()))
}

/// Relative residual of M ÿ = h + Bᵀτ + Σ_legs C_iᵀ λ_i with the body-Jacobian M, h.
fn equation_of_motion_residual<S: Real>(model: &Model<S>, st: &InverseDynamics<S>) -> f64 {
    let m = &st.motion;
    let bd = bodies(model, &m.y, &m.yd);
    let mass = mass_matrix_from_bodies(&bd);
    let h = forces_from_bodies(model, &bd);
    let inertia = mass * m.ydd.clone();
    let torque = input_matrix::<S>().transpose() * st.tau.clone();
    let mut reaction = Coords::<S>::zeros();
    for leg in [Leg::R, Leg::L] {
        let (c, _) = foot_constraint(model, &m.y, &m.yd, leg);
        reaction += c.transpose() * st.reactions[leg.index()].clone();
    }
    let res = inertia.clone() - h.clone() - torque.clone() - reaction.clone();
    let scale = [amax(&inertia), amax(&h), amax(&torque), amax(&reaction)]
        .into_iter()
        .fold(0.0, f64::max);
    amax(&res) / scale
}

/// The equation-of-motion residual of the walk's τ_n, λ at `states` (phase index, state), in
/// units of ε·κ_S with κ_S = κ₁(C_c M⁻¹ C_cᵀ) measured at each state (body-Jacobian M and
/// the own constraint rows, not the crate's). Returns (worst units, worst relative residual,
/// κ_S range).
///
/// Why κ_S: λ_c solves the 3×3 Schur system, whose backward error ~ε is amplified by κ_S
/// into λ and so into the residual C_cᵀ δλ. M⁻¹ enters through one factorization applied to
/// both C_cᵀ and the forces, which acts as one consistent backward perturbation of M
/// (κ(M)-free), and τ through the constant D_c Bᵀ (κ₁ = 12). Measured worst: 0.07 ε κ_S in
/// f64, 0.03 at 256 bits; a missing or wrong term would show at O(1) (erratum E6).
fn check_equation_of_motion<S: Real>(
    plan: &WalkPlan<S>,
    states: impl Iterator<Item = (usize, InverseDynamics<S>)>,
) -> (f64, f64, (f64, f64)) {
    let eps = S::epsilon().to_f64();
    let (mut units, mut rel, mut kappa) = (0.0f64, 0.0f64, (f64::INFINITY, 0.0f64));
    for (phase, st) in states {
        let k = schur_condition(plan, phase, &st);
        let r = equation_of_motion_residual(&plan.model, &st);
        assert!(
            r <= eps * k,
            "{}: residual {r:e} above ε κ_S = {:e}",
            plan.timeline.phases[phase],
            eps * k
        );
        units = units.max(r / (eps * k));
        rel = rel.max(r);
        kappa = (kappa.0.min(k), kappa.1.max(k));
    }
    (units, rel, kappa)
}

#[test]
fn reaction_eq6_matches_full_equation_of_motion() {
    let (plan, samples) = default_walk();
    let states = samples.iter().map(|s| (s.phase, s.state.clone()));
    let (units, rel, k) = check_equation_of_motion(plan, states);
    eprintln!(
        "equation of motion with τ_n, λ (f64, every sample): relative residual {rel:.3e} = {units:.3} ε κ_S, κ_S {:.1}…{:.1}",
        k.0, k.1
    );
}

#[test]
fn reaction_eq6_matches_full_equation_of_motion_in_mpfr() {
    let (units, rel, k) = with_precision(256, || {
        let plan = WalkPlan::<Mp>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
        // 9 instants per phase, both ends included.
        let states = (0..plan.timeline.phases.len()).flat_map(|i| {
            let plan = &plan;
            (0..=8).map(move |k| {
                let d = &plan.timeline.phases[i].duration;
                let t = Mp::from_rational(&(d * Rational::from((k, 8))));
                (i, plan.state(i, &t).unwrap())
            })
        });
        check_equation_of_motion(&plan, states)
    });
    eprintln!(
        "equation of motion with τ_n, λ (MPFR 256, 9 instants per phase): relative residual {rel:.3e} = {units:.3} ε κ_S, κ_S {:.1}…{:.1}",
        k.0, k.1
    );
}

/// Solves the constrained forward dynamics
/// [[M, −C_1ᵀ, …], [C_1, 0, …], …] [ÿ; λ_1; …] = [f; −c_10; …] (dense LU, f64), and
/// returns the saddle-point matrix's κ₁ = ‖A‖₁ ‖A⁻¹‖₁ with the solution.
fn forward_dynamics(
    mass: &SMatrix<f64, N, N>,
    force: &Coords<f64>,
    constraints: &[(SMatrix<f64, 3, N>, Vector3<f64>)],
) -> (Coords<f64>, Vec<Vector3<f64>>, f64) {
    let n = N + 3 * constraints.len();
    let mut a = DMatrix::<f64>::zeros(n, n);
    let mut b = DVector::<f64>::zeros(n);
    a.view_mut((0, 0), (N, N)).copy_from(mass);
    b.rows_mut(0, N).copy_from(force);
    for (j, (c, c0)) in constraints.iter().enumerate() {
        let r = N + 3 * j;
        a.view_mut((0, r), (N, 3)).copy_from(&(-c.transpose()));
        a.view_mut((r, 0), (3, N)).copy_from(c);
        b.rows_mut(r, 3).copy_from(&(-c0));
    }
    let norm1 = |m: &DMatrix<f64>| {
        (0..m.ncols())
            .map(|j| m.column(j).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let lu = a.clone().lu();
    let kappa = norm1(&a) * norm1(&lu.try_inverse().expect("saddle-point matrix is regular"));
    let x = lu.solve(&b).expect("saddle-point matrix is regular");
    let ydd = Coords::<f64>::from_fn(|i, _| x[i]);
    let lambdas = (0..constraints.len())
        .map(|j| Vector3::new(x[N + 3 * j], x[N + 3 * j + 1], x[N + 3 * j + 2]))
        .collect();
    (ydd, lambdas, kappa)
}

#[test]
fn inverse_then_forward_dynamics_round_trip() {
    let (plan, samples) = default_walk();
    let b_t = input_matrix::<f64>().transpose();
    let a_peak = peak(samples, |s| s.state.motion.ydd.amax());
    let l_peak = peak(samples, |s| {
        s.state.reactions[0].amax().max(s.state.reactions[1].amax())
    });
    let (mut wa, mut wl, mut wb) = (0.0f64, 0.0f64, 0.0f64);
    let mut kappa = (f64::INFINITY, 0.0f64);
    let mut seen = |k: f64| kappa = (kappa.0.min(k), kappa.1.max(k));
    for s in samples {
        let st = &s.state;
        let m = &st.motion;
        let prog = &plan.programs[s.phase];
        let (standing, other) = (prog.standing, prog.standing.other());
        let bd = bodies(&plan.model, &m.y, &m.yd);
        let mass = mass_matrix_from_bodies(&bd);
        let force = forces_from_bodies(&plan.model, &bd) + b_t * st.tau;
        let cc = foot_constraint(&plan.model, &m.y, &m.yd, standing);
        let (ydd, lam) = if prog.kind == PhaseKind::Double {
            // Both feet fixed: the managed leg's reaction is an unknown too, and must come
            // out as the force program λ_bn that τ_n was designed for.
            let cb = foot_constraint(&plan.model, &m.y, &m.yd, other);
            let (ydd, lam, k) = forward_dynamics(&mass, &force, &[cc, cb]);
            seen(k);
            wl = wl.max((lam[1] - st.reactions[other.index()]).amax());
            // Variant: λ_bn applied as a known force on the managed foot, only the standing
            // foot constrained: the managed ankle must then stay put (C_b ÿ + c_b0 = 0).
            let f2 = force + cb.0.transpose() * st.reactions[other.index()];
            let (ydd2, lam2, k2) = forward_dynamics(&mass, &f2, &[cc]);
            seen(k2);
            wa = wa.max((ydd2 - m.ydd).amax());
            wl = wl.max((lam2[0] - st.reactions[standing.index()]).amax());
            wb = wb.max((cb.0 * ydd2 + cb.1).amax());
            (ydd, lam)
        } else {
            let (ydd, lam, k) = forward_dynamics(&mass, &force, &[cc]);
            seen(k);
            (ydd, lam)
        };
        wa = wa.max((ydd - m.ydd).amax());
        wl = wl.max((lam[0] - st.reactions[standing.index()]).amax());
    }
    let tol = f64::EPSILON * kappa.1;
    eprintln!(
        "round trip: |ÿ − ÿ_n| ≤ {:.3e}, |λ − λ_walk| ≤ {:.3e}, managed ankle acceleration {:.3e} of the peaks ({a_peak:.3}, {l_peak:.3}); saddle-point κ₁ {:.3e}…{:.3e}, ε κ₁ = {tol:.3e}",
        wa / a_peak, wl / l_peak, wb / a_peak, kappa.0, kappa.1
    );
    // Two independent solves of one well-posed problem (ours by Eqs. 9, 6; nalgebra's dense LU
    // of the saddle-point system): each forward error is ≲ ε κ₁ of the peaks, κ₁ the largest
    // saddle-point condition number measured above (the crate's own solves are better
    // conditioned: κ₁(C_c M⁻¹ C_cᵀ) ≤ 850). Measured: ≤ 6e-3 ε κ₁ (κ₁ ≤ 7.2e3).
    assert!(wa <= tol * a_peak, "ÿ deviates {wa:e}");
    assert!(wl <= tol * l_peak, "λ deviates {wl:e}");
    assert!(wb <= tol * a_peak, "managed ankle accelerates {wb:e}");
}

#[test]
fn static_equilibrium_at_start() {
    let (plan, samples) = default_walk();
    let s0 = &samples[0];
    assert_eq!(s0.t, 0.0);
    assert_eq!(s0.phase, 0);
    assert_eq!(plan.programs[0].standing, Leg::L);
    let st = &s0.state;
    let p = &plan.model;
    // At rest: every program rate and acceleration is an exact zero at t = 0 (x_first, the
    // swing polynomials), so ẏ_n and ÿ_n are exact zeros.
    assert_eq!(st.motion.yd.amax(), 0.0, "ẏ(0) = {}", st.motion.yd);
    assert_eq!(st.motion.ydd.amax(), 0.0, "ÿ(0) = {}", st.motion.ydd);
    let mg = 303.129;
    let m3gc3 = 0.5 * 9.81 * 0.05;
    let l = st.reactions[Leg::L.index()];
    let r = st.reactions[Leg::R.index()];
    let tau_r3 = st.tau[2];
    eprintln!(
        "t = 0: F_Ly = {} N (m g = {mg}), F_Lx = {:e}, λ_R = {r:?}, τ_R3 = {tau_r3} (m3 g c3 = {m3gc3})",
        l[1], l[0]
    );
    // λ from the 3×3 Schur complement C_c M⁻¹ C_cᵀ, its κ₁ measured here at t = 0: the
    // solve's ε backward error amplified by κ₁ (see `check_equation_of_motion`), relative to
    // m g. Measured: F_Ly off by ≈ 5e-13 N = 1.7e-15 relative, ~1e-2 ε κ_S.
    let kappa_s = schur_condition(plan, 0, st);
    let tol = f64::EPSILON * kappa_s;
    eprintln!("κ₁(C_c M⁻¹ C_cᵀ) at t = 0: {kappa_s:.1}, ε κ₁ = {tol:.3e}");
    assert_relative_eq!(l[1], mg, epsilon = 0.0, max_relative = tol);
    assert_abs_diff_eq!(l[0], 0.0, epsilon = tol * mg);
    // The swing leg carries no reaction by construction: exact zeros.
    assert_eq!(r, Vector3::zeros());
    // τ_R3 holds the flat R foot (CoM c3 ahead of the ankle) against gravity: 6×6 solve of
    // Eq. (9) with the constant D_c Bᵀ (κ₁ = 12) of a right-hand side D_c h that cancels
    // O(m g l) ≈ 100 N m terms down to 0.245 N m: up to ~1e3 ε κ₁ ≈ 3e-12 relative; measured
    // an exact match in f64 (both print 0.24525000000000002).
    assert_relative_eq!(tau_r3, m3gc3, epsilon = 0.0, max_relative = 1e-12);
    // The quoted m g = 303.129 N is 2(m1 + m2 + m3) + m_T = 30.9 kg times g: five roundings
    // of O(30) numbers, within 8 ε relative.
    let m_total = 2.0 * (p.m1 + p.m2 + p.m3) + p.m_t;
    assert_relative_eq!(m_total * p.g, mg, max_relative = 8.0 * f64::EPSILON);
}

/// κ₁(C_c M⁻¹ C_cᵀ) of the standing leg in phase `phase` at `st` (body-Jacobian M, own
/// constraint rows).
fn schur_condition<S: Real>(plan: &WalkPlan<S>, phase: usize, st: &InverseDynamics<S>) -> f64 {
    let m = &st.motion;
    let mass = mass_matrix_from_bodies(&bodies(&plan.model, &m.y, &m.yd));
    let (c, _) = foot_constraint(&plan.model, &m.y, &m.yd, plan.standing(phase));
    let m_inv_ct = Lu::new(mass).unwrap().solve(&c.transpose());
    condition1(&(c * m_inv_ct)).unwrap().to_f64()
}

#[test]
fn managed_leg_reaction_vanishes_at_liftoff() {
    let (plan, samples) = default_walk();
    let l_peak = peak(samples, |s| {
        s.state.reactions[0].amax().max(s.state.reactions[1].amax())
    });
    let transfers = support_transfers(plan).unwrap();
    let mut landing = 0.0f64;
    for tr in &transfers {
        // Eq. (19): (λ_b0/2)(1 + cos(π t*/T_d)) at t* = T_d: t*/T_d = 1 exactly and cos π = −1
        // in f64, so the reaction of the leg about to lift off is an exact zero.
        assert_eq!(
            tr.managed_at_liftoff,
            Vector3::zeros(),
            "{}: managed leg reaction at lift-off",
            tr.phase
        );
        // At t* = 0 the managed leg carries λ_b0 exactly (cos 0 = 1) …
        assert_eq!(
            tr.managed_at_start_minus_b0,
            Vector3::zeros(),
            "{}: λ_b(0) = λ_b0",
            tr.phase
        );
        // … and the landing (standing) leg, which had no reaction as a swing leg, none yet.
        landing = landing.max(tr.landing_at_touchdown);
    }
    let count = transfers.len();
    assert_eq!(count, 5);
    eprintln!("landing leg reaction at touchdown: {landing:.3e} N (peak {l_peak:.3} N)");
    // λ_c(0) from Eq. (6) with λ_b = λ_b0: O(m g) terms cancel through the Schur complement,
    // whose κ₁ is measured at each touchdown: ε κ₁ of the peak reaction (measured ~2e-2 of it).
    let kappa = (0..plan.timeline.phases.len())
        .filter(|i| plan.timeline.phases[*i].kind == PhaseKind::Double)
        .map(|i| schur_condition(plan, i, &plan.state(i, &0.0).unwrap()))
        .fold(0.0, f64::max);
    let tol = f64::EPSILON * kappa * l_peak;
    eprintln!("touchdown κ₁(C_c M⁻¹ C_cᵀ) ≤ {kappa:.1}: tolerance {tol:.3e} N");
    assert!(landing <= tol, "landing reaction {landing:e}");
}

// ---------------------------------------------------------------------------------------
// Eq. (19)'s defining property. λ_bn(t*) = (λ_b0/2)(1 + cos(π t*/T_d)) was chosen so that the
// managed leg's reaction starts at λ_b0 and fades to zero *with zero slope at both ends* of
// every DS phase: no jerk in the demanded reaction at touchdown or lift-off. A linear ramp
// λ_b0 (1 − t*/T_d) has the same end values and passes every end-value check; only the
// slope and the interior shape tell them apart. The check below is run on the walk and on a
// ramp, and must accept the first and reject the second.

/// A force program as a function of (DS phase index, t*), at 256 bits.
type ForceProgramFn<'a> = dyn Fn(usize, &Mp) -> impactless::model::Reaction<Mp> + 'a;

/// What [`force_program_check`] measured, each relative to the phase's λ_b0.
#[derive(Debug, Clone, Copy)]
struct ForceProgramMeasure {
    /// max over DS phases and both ends of |λ̇_b| T_d / |λ_b0| (0 for Eq. 19, 1 for a ramp).
    end_slope: f64,
    /// max over the interior points of |λ_b(t*) − closed form| / |λ_b0|.
    shape: f64,
    /// The same closed-form deviation at the two ends t* = 0, T_d.
    ends: f64,
}

/// Precision of the force-program check.
const FP_BITS: u32 = 256;

/// Measures a force program against Eq. (19) on every DS phase of the 256-bit default walk.
///
/// λ_b0 is taken from the walk itself: the standing leg's reaction at the end of the SS
/// phase before (Eq. 6 there), not from `plan.lambda_b0`. The closed form is evaluated here
/// with rug's own π and cos, not through `inverse_dynamics::force_program`. End slopes come
/// from second-order one-sided differences inside the phase,
/// λ̇(0) ≈ (−3λ(0) + 4λ(h) − λ(2h)) / 2h and the mirror at T_d, with h = 1e-20 s.
fn force_program_check(plan: &WalkPlan<Mp>, lambda: &ForceProgramFn) -> ForceProgramMeasure {
    use rug::float::Constant;
    use rug::Float;
    let mut m = ForceProgramMeasure {
        end_slope: 0.0,
        shape: 0.0,
        ends: 0.0,
    };
    let h = Mp::from_rational(&Rational::from((
        1,
        rug::Integer::from(rug::Integer::u_pow_u(10, 20)),
    )));
    let (two, three, four) = (Mp::from_int(2), Mp::from_int(3), Mp::from_int(4));
    let mut ds = 0;
    for (i, phase) in plan.timeline.phases.iter().enumerate() {
        if phase.kind != PhaseKind::Double {
            continue;
        }
        ds += 1;
        let prev = &plan.programs[i - 1];
        let b0 =
            plan.state(i - 1, &prev.duration).unwrap().reactions[prev.standing.index()].clone();
        let b0_size = abs_max(&b0);
        assert!(
            b0_size.to_f64() > 1.0,
            "{phase}: λ_b0 = {b0:?} carries load"
        );
        let t_d = Mp::from_rational(&phase.duration);
        let rel = |v: &impactless::model::Reaction<Mp>| (abs_max(v) / b0_size.clone()).to_f64();
        // End slopes, made dimensionless by T_d / |λ_b0| (a ramp's is exactly 1).
        let at = |t: Mp| lambda(i, &t);
        let z = Mp::from_int(0);
        let d0 = (at(z.clone()) * (-three.clone()) + at(h.clone()) * four.clone()
            - at(h.clone() * two.clone()))
            / (two.clone() * h.clone());
        let d1 = (at(t_d.clone()) * three.clone() - at(t_d.clone() - h.clone()) * four.clone()
            + at(t_d.clone() - h.clone() * two.clone()))
            / (two.clone() * h.clone());
        for d in [d0, d1] {
            m.end_slope = m.end_slope.max(rel(&(d * t_d.clone())));
        }
        // The closed form at t* = k T_d / 16, k = 0..16 (ends and 15 interior points).
        for k in 0..=16 {
            let tq: Rational = &phase.duration * Rational::from((k, 16));
            let x = Float::with_val(FP_BITS, &tq) / Float::with_val(FP_BITS, &phase.duration);
            let w = (Float::with_val(FP_BITS, Constant::Pi) * x).cos() + 1u32;
            let w = Mp(w / 2u32);
            let closed = b0.map(|v| v * w.clone());
            let dev = rel(&(lambda(i, &Mp::from_rational(&tq)) - closed));
            if k == 0 || k == 16 {
                m.ends = m.ends.max(dev);
            } else {
                m.shape = m.shape.max(dev);
            }
        }
    }
    assert_eq!(ds, 5, "the default walk has 5 DS phases");
    m
}

#[test]
fn force_program_has_zero_slope_at_both_ends_and_the_cosine_shape() {
    let m = with_precision(FP_BITS, || {
        let plan = WalkPlan::<Mp>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
        // The walk's managed-leg reaction, as the walk computes it at t*.
        let walk = |i: usize, t: &Mp| {
            let managed = plan.standing(i).other();
            plan.state(i, t).unwrap().reactions[managed.index()].clone()
        };
        let m = force_program_check(&plan, &walk);
        // A linear ramp with the same λ_b0 (taken from the walk at t* = 0).
        let ramp = |i: usize, t: &Mp| {
            let t_d = Mp::from_rational(&plan.timeline.phases[i].duration);
            let b0 = walk(i, &Mp::from_int(0));
            let w = Mp::from_int(1) - t.clone() / t_d;
            b0.map(|v| v * w.clone())
        };
        let r = force_program_check(&plan, &ramp);
        eprintln!("Eq. 19 (walk): {m:?}; linear ramp: {r:?}");
        // The ramp has the right end values …
        assert!(r.ends <= 1e-70, "ramp ends {}", r.ends);
        // … and is rejected by both the slope and the shape test (slope exactly 1; shape
        // max |1 − x − (1 + cos πx)/2| over x = k/16 ≈ 0.11).
        assert!(
            r.end_slope > 0.5 && r.shape > 0.05,
            "ramp not rejected: {r:?}"
        );
        m
    });
    // Differences with h = 1e-20: truncation h²/3 |λ'''| (λ''' = 0 at the ends; the next term,
    // h³|λ''''|, is ~1e-60 relative) plus rounding ε·|λ|/h ≈ 1.7e-77/1e-20 ≈ 2e-57 of λ_b0·T_d/h
    // scaled back: 1e-40 is 17 orders above both, 40 orders below a ramp's 1.
    assert!(m.end_slope <= 1e-40, "λ̇_bn at a DS end: {:e}", m.end_slope);
    // The closed form and the walk's value are a handful of correctly rounded operations
    // (π, a division, cos, 1 +, /2, one product) on the same λ_b0: 64 ε of |λ_b0|.
    let eps = with_precision(FP_BITS, || Mp::epsilon().to_f64());
    assert!(m.shape <= 64.0 * eps, "interior deviation {:e}", m.shape);
    assert!(m.ends <= 64.0 * eps, "end deviation {:e}", m.ends);
}
