//! Certification of the program of motion and the nominal motion (Eqs. 2, 8, 14–18).
//!
//! Spec: spec/02-program-of-motion.md §2.1–2.2 (φ, C), §2.4 (Eq. 8, c0), §2.5 (inverse
//! kinematics), §2.6–2.8 (hip and swing-ankle programs).
//!
//! Independent references:
//! * the ankle kinematics of `tests/common` (A = H + l1 e(θ1) + l2 e(θ2), its Jacobian and
//!   J̇ẏ written from the positions alone) for C, Ċẏ, and for φ, φ̇, φ̈ along the walk;
//! * central finite differences of y_n(t) computed in MPFR at 256 bits with step h = 1e-20
//!   (truncation ~h² ≈ 1e-40, roundoff ~1e-77/h² ≈ 1e-37) for ẏ_n and ÿ_n: the check that c0
//!   contains Ċẏ and the program accelerations (errata E9).

mod common;

use approx::assert_abs_diff_eq;
use common::*;
use impactless::linalg::condition1;
use impactless::model::{Coords, Leg, Model, ModelSpec, N};
use impactless::program::{
    constraint_jacobian, constraint_residual, nominal_motion, program_targets, velocity_products,
    GaitSpec, PhaseProgram, Timeline,
};
use impactless::reference::{with_precision, Mp};
use impactless::walk::WalkPlan;
use impactless::Real;
use proptest::prelude::*;
use rug::Rational;

#[test]
fn constraint_jacobian_matches_ankle_kinematics() {
    let p = ModelSpec::default().to_model::<f64>();
    for_all(
        "C, Ċẏ vs ankle kinematics",
        64,
        arb_state(),
        |(y, yd)| {
            let (y, yd) = (lift_vec::<f64>(&y), lift_vec::<f64>(&yd));
            let c = constraint_jacobian(&p, &y);
            let cdyd = velocity_products(&p, &y, &yd);
            let mut want = nalgebra::SMatrix::<f64, N, N>::zeros();
            let mut want_bias = Coords::<f64>::zeros();
            // Rows (a): x_H, y_H, θ_T.
            want[(0, XH)] = 1.0;
            want[(1, YH)] = 1.0;
            want[(2, TH_T)] = 1.0;
            for (k, leg) in [Leg::R, Leg::L].into_iter().enumerate() {
                let [c1, c2, c3] = cols(leg);
                let (_, jv, bias) = leg_point(&y, &yd, &[(c1, p.l1), (c2, p.l2)]);
                let r = 3 + 3 * k;
                want.fixed_rows_mut::<2>(r).copy_from(&jv);
                want[(r + 2, c3)] = 1.0;
                want_bias[r] = bias.x;
                want_bias[r + 1] = bias.y;
            }
            let dc = (c - want).amax();
            let db = (cdyd - want_bias).amax();
            // Same products l cos θ, l sin θ on both sides: a couple of ulps of ≤ 0.35.
            prop_assert!(dc <= 2.0 * f64::EPSILON, "C deviates {dc:e}");
            // l θ̇² (≤ 0.35·25) summed over two links: a few ulps of ~20.
            prop_assert!(db <= 1e-14, "Ċẏ deviates {db:e}");
            Ok(dc.max(db))
        },
    );
}

/// φ (Eqs. 14, 15) off the program: at random states, against random program instants of the
/// default walk, every row of `constraint_residual` equals the violation computed from the
/// ankle kinematics of tests/common (on the walk both are zero, which would hide a wrong row).
#[test]
fn constraint_residual_matches_ankle_kinematics_off_the_program() {
    let (plan, _) = default_walk();
    let p = &plan.model;
    for_all(
        "φ vs ankle kinematics off the program",
        64,
        (arb_state(), 0usize..11, 0.0f64..1.0),
        |((y, yd), phase, frac)| {
            let y = lift_vec::<f64>(&y);
            let yd = lift_vec::<f64>(&yd);
            let prog = &plan.programs[phase];
            let tg = program_targets(prog, &(frac * prog.duration));
            let phi = constraint_residual(p, &y, &tg);
            let mut want = Coords::<f64>::zeros();
            want[0] = y[XH] - tg.hip_x.pos;
            want[1] = y[YH] - tg.hip_y;
            want[2] = y[TH_T];
            for (k, leg) in [Leg::R, Leg::L].into_iter().enumerate() {
                let (a, _, _) = ankle_motion(p, &y, &yd, &Coords::<f64>::zeros(), leg);
                let t = &tg.ankle[k].pos;
                want[3 + 3 * k] = a.x - t.x;
                want[4 + 3 * k] = a.y - t.y;
                want[5 + 3 * k] = y[cols(leg)[2]] - tg.foot_angle;
            }
            let d = (phi - want).amax();
            // The same few products and sums on both sides, of terms ≤ ~2 m or rad: ulps.
            prop_assert!(d <= 1e-15, "φ deviates {d:e}");
            Ok(d)
        },
    );
}

#[test]
fn constraints_vanish_along_default_walk() {
    let (plan, samples) = default_walk();
    let v_peak = peak(samples, |s| s.state.motion.yd.amax());
    let a_peak = peak(samples, |s| s.state.motion.ydd.amax());
    // φ, φ̇, φ̈ from the ankle kinematics of tests/common and the program targets.
    let worst = program_residuals(plan, samples);
    let kappa_c = samples
        .iter()
        .map(|s| condition1(&s.state.motion.c).unwrap())
        .fold(0.0, f64::max);
    eprintln!(
        "along the walk: |φ| ≤ {:.3e} m, |φ̇| ≤ {:.3e} m/s, |φ̈| ≤ {:.3e} m/s², |Cẏ + ∂φ/∂t| ≤ {:.3e} (peaks |ẏ| {v_peak:.3}, |ÿ| {a_peak:.3})",
        worst[0], worst[1], worst[2], worst[3]
    );
    // y_n is closed-form IK in f64 with acos arguments ≤ 0.88 (no ill-conditioning): the
    // ankle position is reproduced to a few ulps of the 1.6 m coordinates.
    assert!(worst[0] <= 1e-14, "φ = {:e}", worst[0]);
    // ẏ_n solves C ẏ = −∂φ/∂t: its error is ≤ ~ε κ₁(C) of the peak rate, κ₁(C) measured
    // along the walk (40), and ‖C‖₁ ≤ 2 maps it into φ̇. Measured: 7e-3 ε κ₁(C) (the residual
    // of a backward-stable solve hardly feels κ).
    let tol = f64::EPSILON * kappa_c;
    eprintln!(
        "κ₁(C) ≤ {kappa_c:.1}; in units of ε κ₁(C) of the peaks: φ̇ {:.3}, Cẏ + ∂φ/∂t {:.3}, φ̈ {:.3}",
        worst[1] / (tol * v_peak),
        worst[3] / (tol * v_peak),
        worst[2] / (tol * a_peak)
    );
    assert!(worst[1] <= tol * v_peak, "φ̇ = {:e}", worst[1]);
    assert!(worst[3] <= tol * v_peak, "Cẏ + ∂φ/∂t = {:e}", worst[3]);
    // ÿ_n from C ÿ = −c0: the same conditioning, relative to the peak acceleration. φ̈ is
    // built here from the own ankle kinematics, so a c0 missing a term would show at O(1).
    assert!(worst[2] <= tol * a_peak, "φ̈ = {:e}", worst[2]);
}

/// y_n(t*) of program `prog` in the scalar type.
fn y_n<S: Real>(model: &Model<S>, prog: &PhaseProgram<S>, t: &S) -> Coords<S> {
    nominal_motion(model, &program_targets(prog, t))
        .expect("nominal motion")
        .y
}

#[test]
fn nominal_acceleration_matches_high_precision_differences() {
    let gait = GaitSpec::default();
    let spec = ModelSpec::default();
    let timeline = Timeline::new(&gait);
    let p64 = spec.to_model::<f64>();
    let (worst_v, worst_a, worst_64) = with_precision(256, || {
        let model = spec.to_model::<Mp>();
        // h = 1e-20: central differences err by h²/6 |y'''| and h²/12 |y''''| (≲ 1e-36 for
        // derivatives ≲ 1e4) plus roundoff ε|y|/h² ≈ 1.7e-77·4/1e-40 ≈ 1e-36.
        let h = Mp::from_rational(&Rational::from((
            1,
            rug::Integer::from(rug::Integer::u_pow_u(10, 20)),
        )));
        let two = Mp::from_int(2);
        let (mut wv, mut wa, mut w64) = (0.0f64, 0.0f64, 0.0f64);
        for phase in &timeline.phases {
            let prog = PhaseProgram::<Mp>::new(phase, &gait);
            let prog64 = PhaseProgram::<f64>::new(phase, &gait);
            // The program is polynomial in t* (analytic beyond [0, T]), so the end points
            // t* = 0 and t* = T, where the switches happen, are included.
            for k in 0..=8 {
                let tq: Rational = &phase.duration * Rational::from((k, 8));
                let t = Mp::from_rational(&tq);
                let nm = nominal_motion(&model, &program_targets(&prog, &t)).unwrap();
                let yp = y_n(&model, &prog, &(t.clone() + h.clone()));
                let ym = y_n(&model, &prog, &(t.clone() - h.clone()));
                let fd_v = (yp.clone() - ym.clone()) / (two.clone() * h.clone());
                let fd_a = (yp + ym - nm.y.clone() * two.clone()) / (h.clone() * h.clone());
                let sv = amax(&nm.yd).max(1.0);
                let sa = amax(&nm.ydd).max(1.0);
                let dv = amax(&(fd_v - nm.yd.clone())) / sv;
                let da = amax(&(fd_a - nm.ydd.clone())) / sa;
                // 1e-30 relative (floor 1 rad/s, 1 rad/s²): six orders above the ~1e-36
                // error budget of the differences, thirty below any missing term of c0.
                assert!(dv <= 1e-30, "{phase} t* = {tq}: ẏ_n deviates {dv:e}");
                assert!(da <= 1e-30, "{phase} t* = {tq}: ÿ_n deviates {da:e}");
                wv = wv.max(dv);
                wa = wa.max(da);
                // The f64 nominal motion against the 256-bit one at the same instant.
                let t64 = f64::from_rational(&tq);
                let n64 = nominal_motion(&p64, &program_targets(&prog64, &t64)).unwrap();
                let mp_f64 = |v: &Coords<Mp>| Coords::<f64>::from_fn(|i, _| v[i].to_f64());
                let d64 = [
                    (n64.y - mp_f64(&nm.y)).amax() / amax(&nm.y),
                    (n64.yd - mp_f64(&nm.yd)).amax() / sv,
                    (n64.ydd - mp_f64(&nm.ydd)).amax() / sa,
                ];
                let d64 = d64.iter().cloned().fold(0.0, f64::max);
                // f64: closed-form IK (a few ε) and two chained 9×9 solves with C (ẏ, then ÿ
                // through c0(ẏ)), each forward error ≤ ~ε κ₁(C), κ₁(C) measured at the instant:
                // 2 ε κ₁(C). Measured worst 0.25 ε κ₁(C) (κ₁(C) 33…40).
                let k64 = condition1(&n64.c).unwrap();
                let tol = 2.0 * f64::EPSILON * k64;
                w64 = w64.max(d64 / (f64::EPSILON * k64));
                assert!(
                    d64 <= tol,
                    "{phase} t* = {tq}: f64 nominal deviates {d64:e} (2 ε κ₁(C) = {tol:e})"
                );
            }
        }
        (wv, wa, w64)
    });
    eprintln!(
        "finite differences (MPFR 256, h = 1e-20): ẏ_n {worst_v:.3e}, ÿ_n {worst_a:.3e} relative; f64 vs MPFR nominal {worst_64:.3} ε κ₁(C)"
    );
}

/// The swing ankle's position, velocity and acceleration at every lift-off and touchdown of
/// the default walk in the scalar `S` (run in `ctx`), in units of ε times the scale: 1 m for
/// positions, the f64 walk's peak |ẏ|, |ÿ| (floor 1) for the rates.
///
/// The program's end values are exact zeros; what is left is the rounding of the IK and of
/// J_v ẏ, J_v ÿ + J̇ẏ (entries ≤ 0.35 times the peak rates): a few ε of the scales. Measured
/// ≤ 1 ε in f64 and at 256 bits; 16 ε. A program that is not at rest is off by O(1).
fn check_swing_ankle_ends<S: Real>(ctx: S::Context) -> [f64; 3] {
    let gait = GaitSpec::default();
    let (_, samples) = default_walk();
    let v_peak = peak(samples, |s| s.state.motion.yd.amax()).max(1.0);
    let a_peak = peak(samples, |s| s.state.motion.ydd.amax()).max(1.0);
    S::in_context(ctx, || {
        let plan = WalkPlan::<S>::new(&ModelSpec::default(), &gait).unwrap();
        let w = swing_ankle_ends(&plan, &gait).unwrap();
        let eps = S::epsilon().to_f64();
        let units = [w[0] / eps, w[1] / (eps * v_peak), w[2] / (eps * a_peak)];
        for (what, u) in ["position", "velocity", "acceleration"].iter().zip(units) {
            assert!(
                u <= 16.0,
                "{} bits: swing ankle {what} {u:.1} ε of its scale",
                S::bits()
            );
        }
        units
    })
}

#[test]
fn swing_ankle_at_rest_at_liftoff_and_touchdown() {
    let w = check_swing_ankle_ends::<f64>(());
    eprintln!(
        "swing ankle at lift-off/touchdown, f64 (units of ε·scale): position {:.3}, velocity {:.3}, acceleration {:.3}",
        w[0], w[1], w[2]
    );
}

#[test]
fn swing_ankle_at_rest_at_liftoff_and_touchdown_in_mpfr() {
    let w = check_swing_ankle_ends::<Mp>(256);
    eprintln!(
        "swing ankle at lift-off/touchdown, MPFR 256 (units of ε·scale): position {:.3}, velocity {:.3}, acceleration {:.3}",
        w[0], w[1], w[2]
    );
}

/// Sec. 4's first step (erratum E11): x_H(0) = ẋ_H(0) = ẍ_H(0) = 0 and x_H(T0) = s0,
/// ẋ_H(T0) = v0, ẍ_H(T0) = 0 with T0 = 2 s0/v0; the stop step mirrors it (from v0 to rest
/// over s0). Checked at 256 bits against the exact gait values.
#[test]
fn first_step_meets_six_boundary_conditions() {
    with_precision(256, || {
        let gait = impactless::program::GaitSpec::default();
        let plan = WalkPlan::<Mp>::new(&ModelSpec::default(), &gait).unwrap();
        let v = |d: &impactless::scalar::Decimal| Mp::from_decimal(d);
        let (s0, v0) = (v(&gait.s0), v(&gait.v0));
        let hip = |phase: usize, t: &Mp| {
            let p = impactless::program::program_targets(&plan.programs[phase], t).hip_x;
            [p.pos, p.vel, p.acc]
        };
        let zero = Mp::from_int(0);
        let t0 = plan.programs[0].duration.clone();
        // T0 = 2 s0 / v0 = 0.6 s exactly (the timeline is exact rationals).
        assert_eq!(plan.timeline.phases[0].duration, Rational::from((3, 5)));
        let last = plan.programs.len() - 1;
        let x_stop = plan.programs[last].hip_start.clone();
        let checks = [
            (hip(0, &zero), [zero.clone(), zero.clone(), zero.clone()]),
            (hip(0, &t0), [s0.clone(), v0.clone(), zero.clone()]),
            (hip(last, &zero), [x_stop.clone(), v0.clone(), zero.clone()]),
            (
                hip(last, &t0),
                [x_stop + s0.clone(), zero.clone(), zero.clone()],
            ),
        ];
        // Polynomials of exact inputs at 256 bits: a few roundings of O(1) values (≤ 2 m,
        // 1 m/s, 10 m/s²), so 16 ε absolute. A wrong coefficient is off by O(1).
        let tol = Mp::epsilon() * Mp::from_int(16);
        let mut worst = Mp::from_int(0);
        for (got, want) in &checks {
            for d in 0..3 {
                assert_abs_diff_eq!(got[d], want[d], epsilon = tol.clone());
                let e = (got[d].clone() - want[d].clone()).abs();
                if e > worst {
                    worst = e;
                }
            }
        }
        eprintln!(
            "first/stop step boundary conditions: off by ≤ {} ε",
            (worst / Mp::epsilon()).to_f64()
        );
        // And the steady phase continues at v0 with zero acceleration.
        let steady = hip(1, &zero);
        assert_abs_diff_eq!(steady[1], v0, epsilon = tol);
        assert!(steady[2].0.is_zero());
    });
}
