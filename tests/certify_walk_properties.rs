//! Property tests over the whole walk program (issue 4, item 4): for random gaits and models
//! around the paper's, every walk the program accepts satisfies the walk properties that
//! `certify_walk.rs`, `certify_program.rs` and `certify_inverse_dynamics.rs` certify for the
//! default walk, measured by the same functions of `tests/common`.
//!
//! Spec: spec/02-program-of-motion.md §2.3 (D_c C_cᵀ = 0), §2.4–2.8 (φ, φ̇, φ̈, the swing
//! ankle at rest at its ends); spec/03-inverse-dynamics.md (continuity at the switches,
//! momentum and work–energy balances, the force program (19) and λ_c of Eq. 6 at the ends of
//! each double support).
//!
//! **Draws.** Integers, shrinking toward the paper (Table 1, the Sec. 4 gait), turned into
//! exact decimal texts: v0 ∈ [0.3, 0.8] m/s, s ∈ [0.15, 0.35] m (1 mm steps), s_d =
//! 20 … 60 % of s, s0 ∈ [0.08, 0.2] m, h0 ∈ [0.45, 0.62] m, h_A ∈ [0.02, 0.12] m, K ∈ 2..=4,
//! the start pose x_stance0 = (s − s_d)/2, x_swing0 = x_stance0 − s; every Table 1 value
//! (not g, which the paper does not give) times its own factor n/100, n ∈ 70..=130; the force
//! program Eq. (19) or the ZMP blend (spec/03 §3.13: cosine or smoothstep of s^p, p ∈ 1..=4,
//! landing CoP −0.05 … 0.1 m, lift-off CoP −0.05 … 0.15 m). A failing
//! case prints as a config file (`impactless walk --config FILE` reproduces it).
//!
//! **Infeasible draws** (J < m c², the knee straightening or folding, …) are not filtered
//! here: the program's own validation (`validate_spec`) must reject them with a non-empty
//! list of non-empty messages. They are counted, and at least [`MIN_FEASIBLE`] of the draws
//! must be accepted so that the properties are really exercised. For an accepted draw,
//! `nominal_walk` (and every `plan.state` the checks ask for, also between the samples)
//! must succeed: a `WalkError` after validation passed would be a gap in validation.
//!
//! **Tolerances** are relative to each quantity's peak over the walk, and where a forward
//! error enters, scaled by the condition number validation measured for the draw
//! (κ₁ of M along the walk, `Checks::conditioning`). Each carries its reason below.
//!
//! The deep tier (`cargo test --test certify_walk_properties -- --ignored`) runs every
//! property on [`DEEP_CASES`] draws.

mod common;

use common::*;
use impactless::config::Sources;
use impactless::force_program::{BlendShape, ForceProgramKind, ForceProgramSpec};
use impactless::model::ModelSpec;
use impactless::program::GaitSpec;
use impactless::scalar::Decimal;
use impactless::validation::{validate_spec, Checks, Matrix};
use impactless::walk::{nominal_walk, Sample, WalkPlan};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt;

/// Draws per property test (the eight tests together: about 5 s in the dev profile, 2 cores).
const CASES: u32 = 1024;
/// Draws of the ignored deep tier (all properties on each draw: about 30 s).
const DEEP_CASES: u32 = 8192;
/// Sampling interval: coarse, the properties hold at every instant.
const DT: &str = "0.05";
/// Row limit handed to validation: far above any draw (K ≤ 4, T ≤ 12 s, dt = 0.05 s).
const MAX_ROWS: u64 = 1_000_000;
/// Smallest accepted share of the draws (measured: 52 % of 1024, 53 % of 8192).
const MIN_FEASIBLE: f64 = 0.25;
/// Nodes of the Gauss–Legendre rule per panel (certify_walk: 48 converge on the default walk).
const GL_NODES: usize = 48;
/// Most panels per phase the composite rule may need before convergence is a failure.
const MAX_PANELS: usize = 16;
const EPS: f64 = f64::EPSILON;

/// Table 1 in thousandths (m1 = 5.3 is 5300), in the order of `ModelSpec::entries`.
const TABLE1_MILLI: [(&str, i64); 14] = [
    ("m1", 5300),
    ("m2", 2250),
    ("m3", 500),
    ("J1", 80),
    ("J2", 90),
    ("J3", 6),
    ("l1", 300),
    ("l2", 350),
    ("c1", 70),
    ("c2", 145),
    ("c3", 50),
    ("mT", 14800),
    ("JT", 900),
    ("cT", 200),
];

/// One draw: offsets from the paper's gait and Table 1 (0 is the paper's value), so that
/// proptest's shrinking (toward 0) ends at the fewest, smallest departures from the paper.
#[derive(Clone)]
struct Draw {
    /// v0 = 0.5 m/s + v0 mm/s.
    v0: i32,
    /// s = 0.25 m + s mm.
    s: i32,
    /// s_d = (40 + s_d) % of s.
    s_d: i32,
    /// s0 = 0.15 m + s0 mm.
    s0: i32,
    /// h0 = 0.55 m + h0 mm.
    h0: i32,
    /// h_A = 0.1 m + h_a mm.
    h_a: i32,
    /// K.
    steps: u32,
    /// Table 1 value k times (100 + model[k]) / 100.
    model: [i32; 14],
    /// `None`: the paper's force program (Eq. 19); else the ZMP blend (spec/03 §3.13).
    blend: Option<Blend>,
}

/// A ZMP-blend force program: the smoothstep of s^power (power 0: the cosine), the landing CoP
/// and the lift-off CoP in mm ahead of the ankle.
#[derive(Clone, Copy, Debug)]
struct Blend {
    power: u32,
    landing_mm: i64,
    liftoff_mm: i64,
}

fn arb_draw() -> impl Strategy<Value = Draw> {
    (
        (-200i32..=300, -100i32..=100, -20i32..=20, -70i32..=50),
        (-100i32..=70, -80i32..=20, 2u32..=4),
        proptest::array::uniform14(-30i32..=30),
        proptest::option::of((0u32..=4, -50i64..=100, -50i64..=150)),
    )
        .prop_map(|((v0, s, s_d, s0), (h0, h_a, steps), model, blend)| Draw {
            v0,
            s,
            s_d,
            s0,
            h0,
            h_a,
            steps,
            model,
            blend: blend.map(|(power, landing_mm, liftoff_mm)| Blend {
                power,
                landing_mm,
                liftoff_mm,
            }),
        })
}

/// The exact decimal text of n·10^(−places), without trailing zeros.
fn decimal_text(n: i64, places: u32) -> String {
    let p = 10i64.pow(places);
    let sign = if n < 0 { "-" } else { "" };
    let a = n.abs();
    let text = format!("{sign}{}.{:0w$}", a / p, a % p, w = places as usize);
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn dec(n: i64, places: u32) -> Decimal {
    decimal_text(n, places)
        .parse::<Decimal>()
        .expect("decimal text")
}

impl Draw {
    /// The model and gait, as exact decimals.
    fn specs(&self) -> (ModelSpec, GaitSpec) {
        let s_mm = 250 + i64::from(self.s);
        let pct = 40 + i64::from(self.s_d);
        // (s − s_d)/2 in µm: (1000 s_mm − 10 s_mm pct)/2.
        let x_stance = 5 * s_mm * (100 - pct);
        let gait = GaitSpec {
            s: dec(s_mm, 3),
            s0: dec(150 + i64::from(self.s0), 3),
            s_d: dec(s_mm * pct, 5),
            v0: dec(500 + i64::from(self.v0), 3),
            h0: dec(550 + i64::from(self.h0), 3),
            h_a: dec(100 + i64::from(self.h_a), 3),
            steps: self.steps,
            x_stance0: Some(dec(x_stance, 6)),
            x_swing0: Some(dec(x_stance - 1000 * s_mm, 6)),
            force: match self.blend {
                None => ForceProgramSpec::default(),
                Some(b) => ForceProgramSpec {
                    kind: ForceProgramKind::ZmpBlend,
                    alpha: if b.power == 0 {
                        BlendShape::Cosine
                    } else {
                        BlendShape::Smoothstep
                    },
                    alpha_power: b.power.max(1),
                    landing_cop: dec(b.landing_mm, 3),
                    // −50 mm stands for "left out" (a constant CoP separation).
                    liftoff_cop: (b.liftoff_mm > -50).then(|| dec(b.liftoff_mm, 3)),
                },
            },
        };
        let v: Vec<Decimal> = TABLE1_MILLI
            .iter()
            .zip(self.model)
            .map(|((_, milli), d)| dec(milli * (100 + i64::from(d)), 5))
            .collect();
        let model = ModelSpec {
            m1: v[0].clone(),
            m2: v[1].clone(),
            m3: v[2].clone(),
            j1: v[3].clone(),
            j2: v[4].clone(),
            j3: v[5].clone(),
            l1: v[6].clone(),
            l2: v[7].clone(),
            c1: v[8].clone(),
            c2: v[9].clone(),
            c3: v[10].clone(),
            m_t: v[11].clone(),
            j_t: v[12].clone(),
            c_t: v[13].clone(),
            ..ModelSpec::default()
        };
        (model, gait)
    }
}

/// A draw prints as a config file.
impl fmt::Debug for Draw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (m, g) = self.specs();
        writeln!(f, "\n[model]")?;
        for ((k, v), d) in m.entries().iter().zip(self.model) {
            writeln!(f, "{k} = {v}  # Table 1 {d:+}%")?;
        }
        writeln!(f, "[gait]")?;
        for (k, v) in g.entries().iter().take(6) {
            writeln!(f, "{k} = {v}")?;
        }
        writeln!(f, "steps = {}", g.steps)?;
        if g.force.kind == ForceProgramKind::ZmpBlend {
            writeln!(f, "force_program = \"zmp-blend\"")?;
            writeln!(f, "alpha = \"{}\"", g.force.alpha.name())?;
            writeln!(f, "alpha_power = {}", g.force.alpha_power)?;
            writeln!(f, "landing_cop = {}", g.force.landing_cop)?;
            if let Some(cop) = &g.force.liftoff_cop {
                writeln!(f, "liftoff_cop = {cop}")?;
            }
        }
        writeln!(f, "[pose]")?;
        writeln!(f, "x_stance0 = {}", g.pose().stance)?;
        writeln!(f, "x_swing0 = {}", g.pose().swing)?;
        writeln!(f, "[output]")?;
        writeln!(f, "dt = {DT}")
    }
}

/// An accepted draw and its walk.
struct Walk {
    gait: GaitSpec,
    checks: Checks,
    plan: WalkPlan<f64>,
    samples: Vec<Sample<f64>>,
    /// Peaks of |ẏ|, |ÿ| and of the reactions over the samples.
    v_peak: f64,
    a_peak: f64,
    l_peak: f64,
}

impl Walk {
    /// κ₁ of `matrix` along the walk, as validation measured it.
    fn kappa(&self, matrix: Matrix) -> f64 {
        self.checks.conditioning[matrix].max
    }
}

/// One measured residual against its tolerance (`residual ≤ tolerance`).
struct Measure {
    what: &'static str,
    residual: f64,
    tolerance: f64,
}

fn measure(what: &'static str, residual: f64, tolerance: f64) -> Measure {
    Measure {
        what,
        residual,
        tolerance,
    }
}

type Property = fn(&Walk) -> Result<Vec<Measure>, String>;

/// D_c C_cᵀ = 0 at every sample.
fn complement_property(w: &Walk) -> Result<Vec<Measure>, String> {
    // Each entry is −l cos θ·1 + 1·l cos θ of the same two rounded products (spec §2.3): a
    // couple of ulps of l ≤ 0.46 m at most (certify_dynamics uses the same bound).
    Ok(vec![measure(
        "max|D_c C_cᵀ|",
        complement_residual(&w.plan, &w.samples),
        4.0 * EPS,
    )])
}

/// φ = φ̇ = φ̈ = 0 at every sample (ankle kinematics of tests/common).
fn constraint_property(w: &Walk) -> Result<Vec<Measure>, String> {
    let [phi, phid, phidd, cyd] = program_residuals(&w.plan, &w.samples);
    Ok(vec![
        // Closed-form IK with acos arguments kept from 1 by the reach margin: a few ulps of
        // the ≤ 2 m coordinates (certify_program's bound).
        measure("|φ| (m)", phi, 1e-14),
        // φ̇ and Cẏ + ∂φ/∂t are the residual of the LU solve C ẏ = −∂φ/∂t (partial pivoting,
        // ‖C‖ ≤ 2): backward stable, ~γ₉ ‖C‖ |ẏ|, hardly feeling κ(C) (measured 1.8e-16·peak
        // for κ₁(C) from 24 to 113); bounded by the forward error ε κ₁(C) of the draw, as
        // certify_program bounds it for the default walk.
        measure("|φ̇| / peak|ẏ|", phid / w.v_peak, w.kappa(Matrix::C) * EPS),
        measure(
            "|Cẏ + ∂φ/∂t| / peak|ẏ|",
            cyd / w.v_peak,
            w.kappa(Matrix::C) * EPS,
        ),
        // φ̈ is the residual of C ÿ = −c0 with c0 rebuilt here from the same ẏ: the same
        // bound relative to the peak acceleration; a missing term of c0 would show at O(1).
        measure("|φ̈| / peak|ÿ|", phidd / w.a_peak, w.kappa(Matrix::C) * EPS),
    ])
}

/// Linear and angular momentum balance at every sample (body kinematics of tests/common).
fn momentum_property(w: &Walk) -> Result<Vec<Measure>, String> {
    let (linear, angular) = momentum_residual(&w.plan, &w.samples);
    // The joint torques cancel in the sums; what is left is the forward error of λ_c, which
    // goes through M⁻¹ (≤ κ₁(M) ε relative; τ through the constant D_c Bᵀ, κ₁ = 12). For
    // the default walk κ₁(M) = 7.0e3, κ₁(M) ε ≈ 1.6e-12 (certify_walk bounds the default walk
    // tighter, by ε κ₁(C_c M⁻¹ C_cᵀ) ≈ 1.9e-13, measured there).
    let tol = w.kappa(Matrix::M) * EPS;
    Ok(vec![
        measure("linear momentum (relative)", linear, tol),
        measure("angular momentum (relative)", angular, tol),
    ])
}

/// Work–energy balance per phase, Gauss–Legendre on `plan.state(phase, t)`.
fn work_energy_property(w: &Walk) -> Result<Vec<Measure>, String> {
    let single = work_energy_panels(&w.plan, GL_NODES, 1).map_err(|e| e.to_string())?;
    // The integrand is analytic in each phase, but the IK's complex branch points (the knee
    // straightening at complex t) come close to the real axis when a leg nears full reach:
    // measured, one 48-node panel then leaves up to 4e-11 of the scale. Halve the panels
    // until two successive composite rules agree to 1e-15 of the scale (10× below the
    // balance tolerance; the error of the finer one is smaller still, geometric convergence).
    let (mut panels, mut coarse) = (1, single.clone());
    let fine = loop {
        let fine = work_energy_panels(&w.plan, GL_NODES, 2 * panels).map_err(|e| e.to_string())?;
        let conv = coarse
            .iter()
            .zip(&fine)
            .map(|(c, f)| (c.work - f.work).abs() / f.scale)
            .fold(0.0, f64::max);
        panels *= 2;
        if conv <= 1e-15 {
            break fine;
        }
        if panels >= MAX_PANELS {
            // Slow convergence would mean an integrand that is not smooth inside a phase.
            return Err(format!(
                "quadrature not converged with {panels} panels of {GL_NODES} nodes ({conv:e})"
            ));
        }
        coarse = fine;
    };
    let one_panel = single
        .iter()
        .zip(&fine)
        .map(|(c, f)| (c.work - f.work).abs() / f.scale)
        .fold(0.0, f64::max);
    let worst = fine.iter().map(PhaseWork::residual).fold(0.0, f64::max);
    Ok(vec![
        // certify_walk's bound: with the quadrature converged, the rounding of E (ε·E) and of
        // the node values: 1e-14 of ∫|τ·Bẏ| + |E(0)| + |E(T)|.
        measure("work–energy |ΔE − W| / scale", worst, 1e-14),
        // Reported, not a requirement on the program: how far one 48-node panel is off.
        measure("one 48-node panel vs converged", one_panel, f64::INFINITY),
        measure("panels for convergence", panels as f64, MAX_PANELS as f64),
    ])
}

/// Continuity of τ, λ, ÿ at every switch (the two rows with equal t).
fn continuity_property(w: &Walk) -> Result<Vec<Measure>, String> {
    let jumps = switch_jumps(&w.samples);
    let phases = w.plan.timeline.phases.len();
    if jumps.switches != phases - 1 {
        return Err(format!(
            "{} switch row pairs for {phases} phases",
            jumps.switches
        ));
    }
    if !jumps.unequal_t.is_empty() {
        return Err(format!(
            "switch rows with different t: {:?}",
            jumps.unequal_t
        ));
    }
    // Issue 2 "Done when": jumps below 1e-9 of each quantity's peak; both limits are the
    // same smooth functions from two phase formulas, so the jump is rounding (measured
    // ≤ 3e-13 for κ₁(C) κ₁(M) ε up to 3e-10) unless a program is not C² at the switch.
    // Identically zero quantities (ÿ_H, θ̈_T, θ̈_i3) must jump by exactly zero.
    let bad = jumps.violations(1e-9);
    if !bad.is_empty() {
        return Err(bad.join("; "));
    }
    Ok(vec![measure(
        "jump / peak at the switches",
        jumps.max_relative(),
        1e-9,
    )])
}

/// The swing ankle at rest at lift-off and touchdown.
fn swing_property(w: &Walk) -> Result<Vec<Measure>, String> {
    let [pos, vel, acc] = swing_ankle_ends(&w.plan, &w.gait).map_err(|e| e.to_string())?;
    Ok(vec![
        // The footprint is reached by the IK to a few ulps of the ≤ 2 m coordinates
        // (measured 2 ε); 16 ε as in certify_program.
        measure("swing ankle position error (m)", pos, 16.0 * EPS),
        // The program's end rates are exact zeros, so J_v ẏ and J_v ÿ + J̇ẏ are residuals of
        // the solves for ẏ, ÿ (backward stable, κ-free): a few ulps of the peaks
        // (certify_program's 16 ε, with a floor of 1 m/s, 1 m/s²; measured ≤ 0.2 ε).
        measure(
            "swing ankle |velocity| / peak|ẏ|",
            vel / w.v_peak.max(1.0),
            16.0 * EPS,
        ),
        measure(
            "swing ankle |acceleration| / peak|ÿ|",
            acc / w.a_peak.max(1.0),
            16.0 * EPS,
        ),
    ])
}

/// The managed leg unloads to exactly 0 at lift-off; the landing leg starts at 0.
fn support_property(w: &Walk) -> Result<Vec<Measure>, String> {
    let transfers = support_transfers(&w.plan).map_err(|e| e.to_string())?;
    if transfers.len() != w.gait.steps as usize - 1 {
        return Err(format!(
            "{} DS phases for K = {}",
            transfers.len(),
            w.gait.steps
        ));
    }
    let max = |f: fn(&SupportTransfer) -> f64| transfers.iter().map(f).fold(0.0, f64::max);
    // Eq. (19) at t* = 0: cos 0 = 1 exactly, λ_b(0) = λ_b0 bit for bit. The blend's λ_b(0) is
    // the whole-body wrench of the DS formulas at t* = 0 against λ_c of the SS formulas at
    // its end: the same reaction through two evaluations, κ₁(M) ε of the peak reaction apart
    // (the landing leg's bound below).
    let start_tolerance = match w.gait.force.kind {
        ForceProgramKind::Paper => 0.0,
        ForceProgramKind::ZmpBlend => w.kappa(Matrix::M) * EPS * w.l_peak,
    };
    Ok(vec![
        // Eq. (19) at t* = T_d: cos(π T_d/T_d) rounds to −1 (π(1 ± ε) is within cos's flat
        // bottom), so 1 + cos is an exact 0; the blend's 1 − α(1) is an exact 0 too (spec/03
        // §3.13): no tolerance.
        measure(
            "managed leg |λ_b| at lift-off (N)",
            max(|t| t.managed_at_liftoff.amax()),
            0.0,
        ),
        measure(
            "managed leg |λ_b(0) − λ_b0| (N)",
            max(|t| t.managed_at_start_minus_b0.amax()),
            start_tolerance,
        ),
        // λ_c(0) of Eq. (6) is a cancellation of O(m g) terms through M⁻¹ and the Schur
        // complement: κ₁(M) ε of the peak reaction (certify_inverse_dynamics bounds the
        // default walk by ε κ₁(C_c M⁻¹ C_cᵀ) measured at its touchdowns).
        measure(
            "landing leg |λ_c(0)| / peak|λ|",
            max(|t| t.landing_at_touchdown) / w.l_peak,
            w.kappa(Matrix::M) * EPS,
        ),
    ])
}

const ALL: [(&str, Property); 7] = [
    ("D_c C_cᵀ = 0", complement_property),
    ("φ = φ̇ = φ̈ = 0", constraint_property),
    ("momentum balance", momentum_property),
    ("work–energy per phase", work_energy_property),
    ("continuity at the switches", continuity_property),
    ("swing ankle at rest at its ends", swing_property),
    ("support transfer in DS", support_property),
];

/// Why validation rejected a draw, in a few words (one message → one reason).
fn reason(message: &str) -> String {
    if message.contains("kinematic reach") && message.contains("straighten") {
        "reach: the knee would straighten (r ≥ 0.99 (l1 + l2))".into()
    } else if message.contains("kinematic reach") && message.contains("fold") {
        "reach: the knee would fold (r ≤ |l1 − l2|)".into()
    } else if message.contains("must be at least") && message.contains("inertia") {
        let key = message.split(" = ").next().unwrap_or("?");
        format!("{key} < m c² (negative inertia about the centre of mass)")
    } else if message.contains("ill-conditioned") || message.contains("singular") {
        "conditioning".into()
    } else {
        message.chars().take(60).collect()
    }
}

#[derive(Default)]
struct Stats {
    draws: usize,
    rejected: usize,
    /// Rejection messages per reason (a draw may have several).
    reasons: BTreeMap<String, usize>,
    /// Per measure: (largest residual, largest residual / tolerance).
    worst: BTreeMap<&'static str, (f64, f64)>,
    /// κ₁(M), κ₁(C) ranges of the accepted draws.
    kappa_m: (f64, f64),
    kappa_c: (f64, f64),
}

/// Runs `properties` on `cases` draws; returns the statistics.
fn run(what: &str, cases: u32, properties: &[(&str, Property)]) -> Stats {
    let dt: Decimal = DT.parse().expect("dt");
    let stats = RefCell::new(Stats {
        kappa_m: (f64::INFINITY, 0.0),
        kappa_c: (f64::INFINITY, 0.0),
        ..Stats::default()
    });
    for_all(what, cases, arb_draw(), |draw| {
        let (model, gait) = draw.specs();
        stats.borrow_mut().draws += 1;
        let checks = match validate_spec(&model, &gait, &dt, MAX_ROWS, &Sources::default()) {
            Err(messages) => {
                prop_assert!(!messages.is_empty(), "rejected without a message");
                let mut st = stats.borrow_mut();
                st.rejected += 1;
                for m in &messages {
                    prop_assert!(!m.trim().is_empty(), "empty rejection message");
                    *st.reasons.entry(reason(m)).or_default() += 1;
                }
                return Ok(0.0);
            }
            Ok(checks) => checks,
        };
        // Validation passed: the walk must be computable.
        let (plan, samples) = nominal_walk::<f64>(&model, &gait, dt.rational()).map_err(|e| {
            TestCaseError::fail(format!("validation accepted, but the walk fails: {e}"))
        })?;
        let walk = Walk {
            gait,
            v_peak: peak(&samples, |s| s.state.motion.yd.amax()),
            a_peak: peak(&samples, |s| s.state.motion.ydd.amax()),
            l_peak: peak(&samples, |s| {
                s.state.reactions[0].amax().max(s.state.reactions[1].amax())
            }),
            checks,
            plan,
            samples,
        };
        let mut margin = 0.0f64;
        {
            let mut st = stats.borrow_mut();
            let (km, kc) = (walk.kappa(Matrix::M), walk.kappa(Matrix::C));
            st.kappa_m = (st.kappa_m.0.min(km), st.kappa_m.1.max(km));
            st.kappa_c = (st.kappa_c.0.min(kc), st.kappa_c.1.max(kc));
        }
        for (name, property) in properties {
            let measures =
                property(&walk).map_err(|e| TestCaseError::fail(format!("{name}: {e}")))?;
            for m in measures {
                prop_assert!(
                    m.residual <= m.tolerance,
                    "{name}: {} = {:e} over the tolerance {:e}",
                    m.what,
                    m.residual,
                    m.tolerance
                );
                let ratio = if m.tolerance.is_finite() {
                    if m.tolerance > 0.0 {
                        m.residual / m.tolerance
                    } else {
                        0.0
                    }
                } else {
                    0.0
                };
                margin = margin.max(ratio);
                let mut st = stats.borrow_mut();
                let slot = st.worst.entry(m.what).or_insert((0.0, 0.0));
                *slot = (slot.0.max(m.residual), slot.1.max(ratio));
            }
        }
        Ok(margin)
    });
    let st = stats.into_inner();
    let accepted = st.draws - st.rejected;
    eprintln!(
        "{what}: {} draws, {accepted} accepted ({:.0} %), {} rejected by validation; κ₁(M) {:.2e}…{:.2e}, κ₁(C) {:.1}…{:.1}",
        st.draws,
        100.0 * accepted as f64 / st.draws as f64,
        st.rejected,
        st.kappa_m.0,
        st.kappa_m.1,
        st.kappa_c.0,
        st.kappa_c.1
    );
    let mut reasons: Vec<_> = st.reasons.iter().collect();
    reasons.sort_by(|a, b| b.1.cmp(a.1));
    for (r, n) in &reasons {
        eprintln!("  rejected: {n:5} × {r}");
    }
    for (m, (res, ratio)) in &st.worst {
        eprintln!("  worst {m}: {res:.3e} ({:.1e} of its tolerance)", ratio);
    }
    st
}

/// Every property on one property's draws: the rejection count is checked here.
fn assert_mostly_feasible(st: &Stats) {
    let accepted = st.draws - st.rejected;
    assert!(
        accepted as f64 >= MIN_FEASIBLE * st.draws as f64,
        "only {accepted} of {} draws feasible: the properties would barely be tested",
        st.draws
    );
}

#[test]
fn random_draws_are_validated_and_accepted_walks_compute() {
    let st = run("validation of random draws", CASES, &[]);
    assert_mostly_feasible(&st);
    assert!(
        st.rejected > 0,
        "no draw was infeasible: the rejection path is untested"
    );
}

#[test]
fn random_walks_complement_annihilates_standing_leg_jacobian() {
    run("D_c C_cᵀ = 0 on random walks", CASES, &ALL[0..1]);
}

#[test]
fn random_walks_satisfy_constraints_at_every_sample() {
    run("φ = φ̇ = φ̈ = 0 on random walks", CASES, &ALL[1..2]);
}

#[test]
fn random_walks_balance_linear_and_angular_momentum() {
    run("momentum balance on random walks", CASES, &ALL[2..3]);
}

#[test]
fn random_walks_balance_work_and_energy_per_phase() {
    run("work–energy per phase on random walks", CASES, &ALL[3..4]);
}

#[test]
fn random_walks_continuous_at_every_switch() {
    run(
        "continuity at the switches of random walks",
        CASES,
        &ALL[4..5],
    );
}

#[test]
fn random_walks_swing_ankle_at_rest_at_liftoff_and_touchdown() {
    run("swing ankle at its ends on random walks", CASES, &ALL[5..6]);
}

#[test]
fn random_walks_managed_leg_unloads_and_landing_leg_loads_from_zero() {
    run("support transfer on random walks", CASES, &ALL[6..7]);
}

#[test]
#[ignore = "deep tier: cargo test --test certify_walk_properties -- --ignored"]
fn deep_random_walks_satisfy_every_walk_property() {
    let st = run("deep: every walk property", DEEP_CASES, &ALL);
    assert_mostly_feasible(&st);
}
