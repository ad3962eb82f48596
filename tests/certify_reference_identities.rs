//! Certifies that the identities of the foundation suite that exact arithmetic makes zero
//! also hold in the MPFR reference, at 256 bits on the default walk (K = 6, dt = 0.01 s):
//! issue 3, "Tests", third item. The energy identity and M, h against the body Jacobians are
//! certified at 256 bits in `certify_dynamics.rs`; this file adds, along the walk, D_c C_cᵀ = 0
//! (spec/02-program-of-motion.md §2.3), the linear and angular momentum balance
//! (spec/03-inverse-dynamics.md §3.10) and the work–energy balance per phase (spec/03 §3.11).
//!
//! Independent reference: the body kinematics of `tests/common` (centres of mass, J_v, J_ω,
//! J̇_v ẏ and ankle points written from the body positions of spec/01 §1.1; none of the crate's
//! M, h, C or c0), with E = T + V from it and the Gauss–Legendre rule computed in MPFR by
//! Newton on P_n (`gauss_legendre_in`). The same generic functions of `tests/common` run the
//! f64 checks in `certify_walk.rs`; here they run in `Mp`, every residual taken in MPFR and
//! only the final relative residual converted to f64.
//!
//! ε = 2^-255 ≈ 1.7e-77 at 256 bits; the bound for these identities is 1e-60 relative.

mod common;

use common::*;
use impactless::model::ModelSpec;
use impactless::program::GaitSpec;
use impactless::reference::{with_precision, Mp};
use impactless::walk::{nominal_walk, Sample, WalkPlan};
use impactless::Real;
use rug::Rational;

/// The precision of the reference certified here.
const BITS: u32 = 256;

/// The default walk at the current (256-bit) precision.
fn walk() -> (WalkPlan<Mp>, Vec<Sample<Mp>>) {
    nominal_walk::<Mp>(
        &ModelSpec::default(),
        &GaitSpec::default(),
        &Rational::from((1, 100)),
    )
    .expect("default walk at 256 bits")
}

#[test]
fn complement_annihilates_constraint_jacobian_in_reference() {
    with_precision(BITS, || {
        let (plan, samples) = walk();
        assert_eq!(samples.len(), 351);
        let worst = complement_residual(&plan, &samples);
        eprintln!("max |D_c C_cᵀ| over the walk, {BITS} bits: {worst:e}");
        // Exactly zero, not merely small: every entry is −(l·cos θ) + (cos θ·l) (or the same
        // with sin) plus products with exact zeros and ones, and MPFR rounds each product
        // correctly, so both products are the same number and cancel exactly (f64 gives 0 too).
        // A nonzero entry would be ≥ ~1e-78, far above f64's underflow, so `== 0.0` is exact.
        assert_eq!(worst, 0.0, "max |D_c C_cᵀ| = {worst:e}");
    });
}

#[test]
fn momentum_balance_holds_in_reference_to_1e_60() {
    with_precision(BITS, || {
        let (plan, samples) = walk();
        let (linear, angular) = momentum_residual(&plan, &samples);
        eprintln!(
            "momentum balance along the walk, {BITS} bits (relative): linear {linear:.3e}, \
             angular {angular:.3e}"
        );
        // The joint torques cancel exactly; what is left is the rounding of λ_c through M⁻¹
        // (κ₁(M) ≈ 7e3) and of the sums: κ₁(M)·ε ≈ 1e-73, so the 1e-60 has 13 digits
        // of margin and would still catch a term lost below f64's resolution.
        assert!(linear <= 1e-60, "linear momentum balance {linear:e}");
        assert!(angular <= 1e-60, "angular momentum balance {angular:e}");
    });
}

/// Gauss–Legendre nodes per panel of the 256-bit work–energy quadrature.
const NODES: usize = 96;
/// Panels per phase of the coarser rule; the finer one has twice as many.
const PANELS: usize = 2;

#[test]
fn work_energy_balance_holds_in_reference_to_1e_60() {
    with_precision(BITS, || {
        let (plan, _) = walk();
        // The MPFR rule itself: exact for t^(2n−1) on [0, 1] to the working precision.
        let rule = gauss_legendre_in::<Mp>(NODES);
        let (one, half) = (Mp::from_int(1), Mp::from_int(1) / Mp::from_int(2));
        let degree = 2 * NODES as i32 - 1;
        let mono = rule.iter().fold(Mp::from_int(0), |acc, (x, w)| {
            let u = half.clone() * (x.clone() + one.clone());
            let power = (0..degree).fold(one.clone(), |p, _| p * u.clone());
            acc + half.clone() * w.clone() * power
        });
        let mono_err = ((mono - one.clone() / Mp::from_int(degree + 1)).abs()
            * Mp::from_int(degree + 1))
        .to_f64();
        eprintln!("{NODES}-node rule at {BITS} bits on t^{degree} over [0, 1]: relative error {mono_err:.2e}");
        // A few hundred correctly rounded operations per node: ~1e-75 relative at most.
        assert!(
            mono_err <= 1e-70,
            "{NODES}-node rule on t^{degree}: {mono_err:e}"
        );

        // All 11 phases (6336 state evaluations, ~3 s). The integrand is analytic inside a
        // phase, but the swing leg's inverse kinematics has complex branch points near the
        // real t axis, so one panel converges slowly: measured at 256 bits, one panel of 48,
        // 64, 96, 128 nodes leaves 7e-22, 2e-29, 1e-44, 6e-60 of the scale (SS1, the worst);
        // 2 panels of 96 nodes 2e-68 (SS0, SS5); 4 panels of 96 are at rounding (~1e-78).
        // DS phases (0.2 s, no swing leg) are at rounding with one panel of 48.
        let coarse = work_energy_panels(&plan, NODES, PANELS).expect("default walk");
        let fine = work_energy_panels(&plan, NODES, 2 * PANELS).expect("default walk");
        assert_eq!(fine.len(), 11);
        let (mut worst, mut worst_conv) = (0.0f64, 0.0f64);
        for (c, f) in coarse.iter().zip(&fine) {
            let rel = f.residual();
            let conv = c.work_change(f);
            eprintln!(
                "{}: ΔE = {:+.15e} J, residual {rel:.2e} of {:.1} J; {PANELS} vs {} panels of \
                 {NODES} nodes {conv:.2e}",
                f.phase,
                f.delta_e.to_f64(),
                f.scale.to_f64(),
                2 * PANELS
            );
            worst = worst.max(rel);
            worst_conv = worst_conv.max(conv);
            // Geometric convergence: the coarse rule agreeing with the fine one to 1e-62 of
            // the scale bounds the fine rule's own error far below 1e-62 (measured 2e-68).
            assert!(
                conv <= 1e-62,
                "{}: quadrature not converged ({conv:e})",
                f.phase
            );
            // With the quadrature converged, what is left is the rounding of E and of the
            // 384 node values (~1e-77 of the ~350 J scale); 1e-60 is the bound.
            assert!(rel <= 1e-60, "{}: work–energy residual {rel:e}", f.phase);
        }
        eprintln!(
            "work–energy per phase, {BITS} bits: max relative residual {worst:.3e}; \
             {PANELS} vs {} panels {worst_conv:.3e}",
            2 * PANELS
        );
    });
}
