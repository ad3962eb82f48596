//! Certification of the default nominal walk (K = 6, dt = 0.01 s, f64) as a whole.
//!
//! Spec: spec/02-program-of-motion.md §2.6–2.9 (timeline, footprints, rows);
//! spec/03-inverse-dynamics.md (continuity at the switches, momentum and energy balances).
//!
//! Independent references:
//! * linear and angular momentum balance of the whole biped from the body kinematics of
//!   `tests/common` (CoM accelerations a_j = J_v ÿ + J̇_v ẏ, angular accelerations, ankle
//!   positions), not from M or h;
//! * work–energy per phase: E = T + V from the body kinematics, ∫ τ·(B ẏ) dt by Gauss–Legendre
//!   quadrature with nodes and weights computed in `tests/common`;
//! * the exact phase layout of the issue (switch instants, 351 rows, footprints).
//!
//! The balance and continuity checks are functions of `tests/common` (`switch_jumps`,
//! `momentum_residual`, `work_energy_residuals`), shared with `certify_walk_properties.rs`,
//! which runs them on random feasible walks; the tolerances for the default walk are here.

mod common;

use approx::assert_abs_diff_eq;
use common::*;
use impactless::linalg::{condition1, Lu};
use impactless::model::mass_matrix;
use impactless::program::leg_rows;
use impactless::walk::{Sample, WalkPlan};
use rug::Rational;

#[test]
fn walk_has_default_timeline_and_rows() {
    let (plan, samples) = default_walk();
    let names: Vec<String> = plan.timeline.phases.iter().map(|p| p.name()).collect();
    assert_eq!(
        names,
        ["SS0", "DS1", "SS1", "DS2", "SS2", "DS3", "SS3", "DS4", "SS4", "DS5", "SS5"]
    );
    let standing: String = plan
        .timeline
        .phases
        .iter()
        .map(|p| p.standing.name())
        .collect();
    assert_eq!(standing, "LRRLLRRLLRR");
    // Switch instants, exactly (tenths of a second).
    let tenth = |k: i32| Rational::from((k, 10));
    let starts: Vec<Rational> = plan
        .timeline
        .phases
        .iter()
        .skip(1)
        .map(|p| p.start.clone())
        .collect();
    let want: Vec<Rational> = [6, 8, 11, 13, 16, 18, 21, 23, 26, 28].map(tenth).to_vec();
    assert_eq!(starts, want);
    assert_eq!(plan.timeline.end(), tenth(34));
    assert_eq!(samples.len(), 351);
    assert_eq!(samples.last().unwrap().t, 3.4);
    // Switch rows: consecutive rows of different phases share t (left limit first).
    let switches = samples
        .windows(2)
        .filter(|w| w[0].phase != w[1].phase)
        .count();
    assert_eq!(switches, 10);
    // Footprints (spec §2.7): each swing moves its ankle by 2s = 0.5 m.
    let last = plan.timeline.phases.last().unwrap();
    assert_eq!(last.ankles[0], Rational::from((1325, 1000)));
    assert_eq!(last.ankles[1], Rational::from((1075, 1000)));
}

#[test]
fn torques_reactions_accelerations_continuous_at_every_switch() {
    let (plan, samples) = default_walk();
    let jumps = switch_jumps(samples);
    assert_eq!(jumps.switches, 10);
    assert!(
        jumps.unequal_t.is_empty(),
        "switch rows share t: {:?}",
        jumps.unequal_t
    );
    // Issue 2 "Done when": jumps below 1e-9 of each quantity's peak. Both limits are the
    // same smooth functions evaluated at the same instant from two phase formulas, so
    // the jump is rounding unless a program is not C² at the switch.
    // An identically zero quantity (ÿ_H, θ̈_T, θ̈_i3) must stay exactly zero.
    let bad = jumps.violations(1e-9);
    assert!(bad.is_empty(), "{}", bad.join("; "));
    // The rounding itself: ε κ₁ of the worst-conditioned solve (C_c M⁻¹ C_cᵀ, κ₁ measured
    // at the switch rows), the contract's 1e-9 being far above it. Measured ~0.1 ε κ₁.
    let kappa = samples
        .windows(2)
        .filter(|w| w[0].phase != w[1].phase)
        .flat_map(|w| [schur_condition(plan, &w[0]), schur_condition(plan, &w[1])])
        .fold(0.0, f64::max);
    let tol = f64::EPSILON * kappa;
    eprintln!(
        "largest jump at the 10 switches, relative to the quantity's peak: {:.3e} = {:.3} ε κ₁ (κ₁ ≤ {kappa:.1})",
        jumps.max_relative(),
        jumps.max_relative() / tol
    );
    let bad = jumps.violations(tol);
    assert!(bad.is_empty(), "{}", bad.join("; "));
}

/// κ₁(C_c M⁻¹ C_cᵀ) of the standing leg at a sample (the crate's M and C: a measurement of
/// the conditioning, not a check of them).
fn schur_condition(plan: &WalkPlan<f64>, s: &Sample<f64>) -> f64 {
    let m = &s.state.motion;
    let c = leg_rows(&m.c, plan.standing(s.phase));
    let mass = mass_matrix(&plan.model, &m.y);
    let x = Lu::new(mass).unwrap().solve(&c.transpose());
    condition1(&(c * x)).unwrap()
}

#[test]
fn linear_and_angular_momentum_balance_along_walk() {
    let (plan, samples) = default_walk();
    let (wl, wa) = momentum_residual(plan, samples);
    eprintln!("momentum balance along the walk (relative): linear {wl:.3e}, angular {wa:.3e}");
    // The internal joint torques cancel exactly in the sums; what is left is the rounding of
    // τ, λ, ÿ and of the sums themselves, relative to the sum of the magnitudes of the terms
    // (~300 N, ~500 N m). λ comes from the Schur system C_c M⁻¹ C_cᵀ, whose κ₁ (measured
    // here along the walk) amplifies its ε backward error: ε κ₁ of the terms.
    let kappa = samples
        .iter()
        .map(|s| schur_condition(plan, s))
        .fold(0.0, f64::max);
    let tol = f64::EPSILON * kappa;
    eprintln!(
        "κ₁(C_c M⁻¹ C_cᵀ) ≤ {kappa:.1}: linear {:.3} ε κ₁, angular {:.3} ε κ₁",
        wl / tol,
        wa / tol
    );
    assert!(wl <= tol, "linear momentum balance {wl:e}");
    assert!(wa <= tol, "angular momentum balance {wa:e}");
}

#[test]
fn work_energy_balance_per_phase() {
    // The rule integrates polynomials of degree ≤ 2n − 1 exactly: check it on t^94 over [0, 1].
    let mono: f64 = gauss_legendre(48)
        .iter()
        .map(|(x, w)| 0.5 * w * (0.5 * (x + 1.0)).powi(94))
        .sum();
    assert_abs_diff_eq!(mono, 1.0 / 95.0, epsilon = 1e-15);
    // The integrand is analytic within a phase but the inverse kinematics (sqrt, acos) has
    // complex branch points near the real t axis: measured, 24 nodes leave 3e-8 J in SS1,
    // 32 nodes 7e-12 J; 48 nodes are converged to rounding (64 nodes change nothing).
    let (plan, _) = default_walk();
    let r48 = work_energy_residuals(plan, 48).expect("default walk");
    let r64 = work_energy_residuals(plan, 64).expect("default walk");
    let mut worst = 0.0f64;
    let mut worst_rule = 0.0f64;
    for (p48, p64) in r48.iter().zip(&r64) {
        let (name, de, w, scale) = (&p48.phase, p48.delta_e, p48.work, p48.scale);
        let rel = p48.residual();
        let conv = (w - p64.work).abs() / scale;
        eprintln!(
            "{name}: ΔE = {de:+.9e} J, ∫τ·Bẏ = {w:+.9e} J, residual {:.2e} J ({rel:.2e} of {scale:.1} J), 48 vs 64 nodes {conv:.2e}",
            (de - w).abs()
        );
        worst = worst.max(rel);
        worst_rule = worst_rule.max(conv);
        // Fixed feet do no work and a swing foot has no reaction: ΔE is the torques' work
        // alone. With the quadrature converged, what is left is the rounding of E (ε·150 J ≈
        // 3e-14 J) and of the 48 node values: 1e-14 of the scale (~300 J) is ~3e-12 J.
        assert!(rel <= 1e-14, "{name}: work–energy residual {rel:e}");
        assert!(conv <= 1e-14, "{name}: quadrature not converged ({conv:e})");
    }
    eprintln!(
        "work–energy per phase: max relative residual {worst:.3e}; 48 vs 64 nodes {worst_rule:.3e}"
    );
}

#[test]
fn walk_ends_at_rest_with_last_swing_foot_down_and_unloaded() {
    let (plan, samples) = default_walk();
    let last: &Sample<f64> = samples.last().unwrap();
    let st = &last.state;
    let v_peak = peak(samples, |s| s.state.motion.yd.amax());
    let a_peak = peak(samples, |s| s.state.motion.ydd.amax());
    // The stop step ends with ẋ_H = ẍ_H = 0 and a swing ankle at rest on the ground: what is
    // left is the rounding of the programs at t* = T0 (a few ulps of the peaks).
    assert!(
        st.motion.yd.amax() <= 1e-14 * v_peak,
        "ẏ(end) = {}",
        st.motion.yd
    );
    assert!(
        st.motion.ydd.amax() <= 1e-14 * a_peak,
        "ÿ(end) = {}",
        st.motion.ydd
    );
    let prog = &plan.programs[last.phase];
    let swing = prog.swing.unwrap();
    // The last swing leg is unloaded (its reaction is zero by construction).
    assert_eq!(st.reactions[swing.index()], nalgebra::Vector3::zeros());
    let (a, _, _) = ankle_motion(
        &plan.model,
        &st.motion.y,
        &st.motion.yd,
        &st.motion.ydd,
        swing,
    );
    // Down on the ground at its new footprint: IK rounding of ~1 m coordinates.
    assert!(a.y.abs() <= 1e-14, "last swing ankle height {}", a.y);
    assert_abs_diff_eq!(a.x, prog.ankles[swing.index()] + 0.5, epsilon = 1e-14);
    // The hip has travelled 1.4 m (spec §2.6).
    assert_abs_diff_eq!(st.motion.y[XH], 1.4, epsilon = 1e-14);
}
