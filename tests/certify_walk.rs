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

mod common;

use common::*;
use impactless::model::{input_matrix, Leg};
use impactless::walk::{Sample, State};
use nalgebra::Vector2;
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

/// The 21 quantities that must be continuous: τ (6), λ_R, λ_L (6), ÿ (9).
fn continuous_quantities(st: &State<f64>) -> Vec<f64> {
    let mut v: Vec<f64> = st.tau.iter().cloned().collect();
    v.extend(st.reactions[0].iter());
    v.extend(st.reactions[1].iter());
    v.extend(st.motion.ydd.iter());
    v
}

#[test]
fn torques_reactions_accelerations_continuous_at_every_switch() {
    let (_, samples) = default_walk();
    let names: Vec<String> = ["tau_R1", "tau_R2", "tau_R3", "tau_L1", "tau_L2", "tau_L3"]
        .iter()
        .map(|s| s.to_string())
        .chain(
            ["F_Rx", "F_Ry", "M_R", "F_Lx", "F_Ly", "M_L"]
                .iter()
                .map(|s| s.to_string()),
        )
        .chain((0..9).map(|k| format!("dd_y{k}")))
        .collect();
    let q: Vec<Vec<f64>> = samples
        .iter()
        .map(|s| continuous_quantities(&s.state))
        .collect();
    let peaks: Vec<f64> = (0..21)
        .map(|k| q.iter().map(|v| v[k].abs()).fold(0.0, f64::max))
        .collect();
    let mut worst = [0.0f64; 21];
    let mut switches = 0;
    for k in 0..samples.len() - 1 {
        if samples[k].phase == samples[k + 1].phase {
            continue;
        }
        switches += 1;
        assert_eq!(samples[k].t, samples[k + 1].t, "switch rows share t");
        for j in 0..21 {
            worst[j] = worst[j].max((q[k][j] - q[k + 1][j]).abs());
        }
    }
    assert_eq!(switches, 10);
    let mut max_rel = 0.0f64;
    for j in 0..21 {
        let rel = if peaks[j] > 0.0 {
            worst[j] / peaks[j]
        } else {
            worst[j]
        };
        max_rel = max_rel.max(rel);
        // Issue 2 "Done when": jumps below 1e-9 of each quantity's peak. Both limits are the
        // same smooth functions evaluated at the same instant from two phase formulas, so
        // the jump is rounding (κ ε ~ 1e-12) unless a program is not C² at the switch.
        if peaks[j] > 0.0 {
            assert!(
                worst[j] <= 1e-9 * peaks[j],
                "{}: jump {:e} of peak {:e}",
                names[j],
                worst[j],
                peaks[j]
            );
        } else {
            // An identically zero quantity (ÿ_H, θ̈_T, θ̈_i3) must stay exactly zero.
            assert_eq!(
                worst[j], 0.0,
                "{}: jump of an identically zero quantity",
                names[j]
            );
        }
    }
    eprintln!("largest jump at the 10 switches, relative to the quantity's peak: {max_rel:.3e}");
}

#[test]
fn linear_and_angular_momentum_balance_along_walk() {
    let (plan, samples) = default_walk();
    let p = &plan.model;
    let g = gravity(p);
    let (mut wl, mut wa) = (0.0f64, 0.0f64);
    for s in samples {
        let m = &s.state.motion;
        let bd = bodies(p, &m.y, &m.yd);
        // Σ m_j a_j and Σ (r_j × m_j a_j + J_cj ω̇_j): the rates of linear and angular
        // momentum about the origin (v × m v = 0).
        let mut dp = Vector2::<f64>::zeros();
        let mut weight = Vector2::<f64>::zeros();
        let mut dl = 0.0;
        let mut gravity_moment = 0.0;
        let (mut scale_l, mut scale_a) = (0.0f64, 0.0f64);
        for b in &bd {
            let ma = b.acceleration(&m.ydd) * b.mass;
            dp += ma;
            weight += g * b.mass;
            let h = cross(&b.pos, &ma) + b.inertia_com * b.alpha(&m.ydd);
            dl += h;
            gravity_moment += cross(&b.pos, &(g * b.mass));
            scale_l += ma.amax() + b.mass * p.g;
            scale_a += h.abs() + cross(&b.pos, &(g * b.mass)).abs();
        }
        let mut ground = Vector2::<f64>::zeros();
        let mut ground_moment = 0.0;
        for leg in [Leg::R, Leg::L] {
            let lam = s.state.reactions[leg.index()];
            let f = Vector2::new(lam[0], lam[1]);
            let (a, _, _) = ankle_motion(p, &m.y, &m.yd, &m.ydd, leg);
            ground += f;
            ground_moment += cross(&a, &f) + lam[2];
            scale_l += f.amax();
            scale_a += cross(&a, &f).abs() + lam[2].abs();
        }
        let rl = (ground + weight - dp).amax() / scale_l;
        let ra = (ground_moment + gravity_moment - dl).abs() / scale_a;
        wl = wl.max(rl);
        wa = wa.max(ra);
    }
    eprintln!("momentum balance along the walk (relative): linear {wl:.3e}, angular {wa:.3e}");
    // The internal joint torques cancel exactly in the sums; what is left is the rounding of
    // τ, λ, ÿ (solves with κ₂ ≤ 6e3 ⇒ ≲ 1e-12) and of the sums themselves, relative to the
    // sum of the magnitudes of the terms (~300 N, ~500 N m).
    assert!(wl <= 1e-12, "linear momentum balance {wl:e}");
    assert!(wa <= 1e-12, "angular momentum balance {wa:e}");
}

/// E = T + V of a state, from the body kinematics.
fn energy(plan: &impactless::walk::WalkPlan<f64>, st: &State<f64>) -> f64 {
    let m = &st.motion;
    let (t, v) = energies(&plan.model, &bodies(&plan.model, &m.y, &m.yd), &m.yd);
    t + v
}

/// Work–energy per phase with `nodes`-point Gauss–Legendre quadrature of τ·(B ẏ):
/// (phase, ΔE, W, scale) where the scale is ∫|τ·Bẏ| dt + |E(0)| + |E(T)|.
fn work_energy(nodes: usize) -> Vec<(String, f64, f64, f64)> {
    let (plan, _) = default_walk();
    let b = input_matrix::<f64>();
    let rule = gauss_legendre(nodes);
    plan.timeline
        .phases
        .iter()
        .enumerate()
        .map(|(i, phase)| {
            let tt = plan.programs[i].duration;
            let (mut w, mut wabs) = (0.0, 0.0);
            for (x, wt) in &rule {
                let t = 0.5 * tt * (x + 1.0);
                let st = plan.state(i, &t).unwrap();
                let power = st.tau.dot(&(b * st.motion.yd));
                w += 0.5 * tt * wt * power;
                wabs += 0.5 * tt * wt * power.abs();
            }
            let e0 = energy(plan, &plan.state(i, &0.0).unwrap());
            let e1 = energy(plan, &plan.state(i, &tt).unwrap());
            (phase.name(), e1 - e0, w, wabs + e0.abs() + e1.abs())
        })
        .collect()
}

#[test]
fn work_energy_balance_per_phase() {
    // The rule integrates polynomials of degree ≤ 2n − 1 exactly: check it on t^94 over [0, 1].
    let mono: f64 = gauss_legendre(48)
        .iter()
        .map(|(x, w)| 0.5 * w * (0.5 * (x + 1.0)).powi(94))
        .sum();
    assert!(
        (mono - 1.0 / 95.0).abs() <= 1e-15,
        "Gauss–Legendre rule: {mono}"
    );
    // The integrand is analytic within a phase but the inverse kinematics (sqrt, acos) has
    // complex branch points near the real t axis: measured, 24 nodes leave 3e-8 J in SS1,
    // 32 nodes 7e-12 J; 48 nodes are converged to rounding (64 nodes change nothing).
    let r48 = work_energy(48);
    let r64 = work_energy(64);
    let mut worst = 0.0f64;
    let mut worst_rule = 0.0f64;
    for ((name, de, w, scale), (_, _, w64, _)) in r48.iter().zip(&r64) {
        let rel = (de - w).abs() / scale;
        let conv = (w - w64).abs() / scale;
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
    assert!((a.x - (prog.ankles[swing.index()] + 0.5)).abs() <= 1e-14);
    // The hip has travelled 1.4 m (spec §2.6).
    assert!((st.motion.y[XH] - 1.4).abs() <= 1e-14);
}
