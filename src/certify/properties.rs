//! The certified properties (spec/04-numerics.md §4.4): each measured on the walk when the
//! report is made, with its tolerance and the reason for it. The energy identity is in
//! [`super::energy`], the program's own check in [`super::program`], what a property is in
//! [`super::property`].

use super::force_law::{law_dynamics, ForceLaw, LawDynamics};
use super::property::{amax, at_sample, worst, Property, CERTIFICATE_BITS};
use crate::analysis::conditioning::{matrix_conditioning, Matrix};
use crate::analysis::drift::DriftReport;
use crate::config::WalkInput;
use crate::markdown::time_text;
use crate::model::{input_matrix, mass_matrix, Coords, Leg};
use crate::program::{complement, leg_rows};
use crate::sample::{column_names, values, Group};
use crate::scalar::Real;
use crate::walk::{Sample, WalkError, WalkPlan};

/// Every certified property of the walk `plan`, `samples` (its rows at the input's dt) under
/// `law`, in the table's order; `drift` is the drift report of the same rows.
pub fn properties(
    input: &WalkInput,
    plan: &WalkPlan<f64>,
    samples: &[Sample<f64>],
    drift: &DriftReport,
    law: ForceLaw,
) -> Result<Vec<Property>, WalkError> {
    let law_dynamics: Vec<LawDynamics> = samples
        .iter()
        .map(|s| law_dynamics(plan, s, law))
        .collect::<Result<_, _>>()?;
    let mut out = Vec::new();
    super::energy::energy_identity(&mut out, input, plan, samples, law);
    let walk = LawWalk {
        plan,
        samples,
        law: &law_dynamics,
    };
    constraints(&mut out, &walk);
    switches_and_rest(&mut out, &walk);
    precision(&mut out, input, drift)?;
    Ok(out)
}

/// The walk's rows and τ, λ of each under the certified law.
struct LawWalk<'a> {
    plan: &'a WalkPlan<f64>,
    samples: &'a [Sample<f64>],
    law: &'a [LawDynamics],
}

/// D_c C_cᵀ = 0, and Eqs. (6), (9) in the full equation of motion (3).
fn constraints(out: &mut Vec<Property>, walk: &LawWalk<'_>) {
    let (plan, samples, law_dynamics) = (walk.plan, walk.samples, walk.law);
    let eps = f64::EPSILON;
    // D_c C_cᵀ = 0 along the walk.
    out.push(Property::new(
        "D_c C_cᵀ = 0 along the walk (max entry)",
        "spec/02-program-of-motion.md §2.3",
        worst(samples.iter().map(|s| {
            let m = &s.state.motion;
            let standing = plan.standing(s.phase);
            let prod = complement(&plan.model, &m.y, standing)
                * leg_rows(&m.c, standing).transpose();
            (prod.amax(), at_sample(plan, s))
        })),
        4.0 * eps,
        "each entry is −l cos θ·1 + 1·l cos θ of the same rounded products (l ≤ 0.35): a few ulps, absolute",
    ));

    // Eq. (6) + (9) satisfy the full equation of motion (3).
    let kappa_s = worst(samples.iter().map(|s| {
        let m = &s.state.motion;
        let k = matrix_conditioning(&plan.model, &m.y, &m.c, plan.standing(s.phase))
            [Matrix::CcMinvCct as usize]
            .unwrap_or(f64::INFINITY);
        (k, at_sample(plan, s))
    }));
    out.push(Property::new(
        "Eqs. (6), (9) satisfy the full equation of motion (3): M ÿ − h − Bᵀτ − C_cᵀλ_c − C_bᵀλ_b = 0",
        "spec/03-inverse-dynamics.md §3.5",
        worst(
            samples
                .iter()
                .zip(law_dynamics)
                .map(|(s, d)| (equation_of_motion_residual(plan, s, d), at_sample(plan, s))),
        ),
        eps * kappa_s.0,
        format!(
            "ε·κ₁(C_c M⁻¹ C_cᵀ), κ₁ = {:.1} measured at {}: the Schur solve's backward error ε amplified into λ_c; relative to the largest term",
            kappa_s.0, kappa_s.1
        ),
    ));
}

/// Continuity at every switch, the static check at t = 0, the managed leg unloaded at
/// lift-off, the walk ending at rest.
fn switches_and_rest(out: &mut Vec<Property>, walk: &LawWalk<'_>) {
    let (plan, samples, law_dynamics) = (walk.plan, walk.samples, walk.law);
    let eps = f64::EPSILON;
    // Continuity of τ, λ, ÿ at every switch.
    out.push(Property::new(
        "continuity of τ, λ, ÿ at every switch (relative to each column's peak)",
        "spec/03-inverse-dynamics.md §3.7",
        continuity(plan, samples, law_dynamics),
        1e-9,
        "the issue's bound: far above f64 rounding of the two one-sided evaluations (~1e-14), far below a missing term of Eq. (19) or c₀ (O(1))",
    ));

    // Static check at t = 0.
    let s0 = &samples[0];
    let d0 = &law_dynamics[0];
    let standing = plan.standing(0);
    let weight = plan.model.mass * plan.model.g;
    let k0 = matrix_conditioning(
        &plan.model,
        &s0.state.motion.y,
        &s0.state.motion.c,
        standing,
    )[Matrix::CcMinvCct as usize]
        .unwrap_or(f64::INFINITY);
    let l = d0.reactions[standing.index()];
    let other = d0.reactions[standing.other().index()];
    out.push(Property::new(
        "static check at t = 0: F_y = m g and F_x = 0 on the standing foot, the other reaction zero (relative to m g)",
        "spec/03-inverse-dynamics.md §3.8",
        (
            ((l[1] - weight).abs().max(l[0].abs()).max(amax(&other))) / weight,
            format!("t = 0 s, standing foot {}, m g = {weight} N", standing.name()),
        ),
        eps * k0,
        format!("ε·κ₁(C_c M⁻¹ C_cᵀ) with κ₁ = {k0:.1} at t = 0: the Schur solve of Eq. (6) at rest"),
    ));

    // Managed leg's reaction exactly 0 at lift-off.
    out.push(Property::new(
        "managed leg's reaction exactly 0 at lift-off (end of every double support, Eq. 19)",
        "spec/03-inverse-dynamics.md §3.6",
        worst(samples.iter().zip(law_dynamics).filter_map(|(s, d)| {
            let phase = &plan.timeline.phases[s.phase];
            let managed = phase.managed()?;
            let end = <f64 as Real>::from_rational(&phase.duration);
            (s.t_local == end).then(|| (amax(&d.reactions[managed.index()]), at_sample(plan, s)))
        })),
        0.0,
        "exact: 1 + cos π = 0 in every precision, so λ_b(T_d) is an exact zero",
    ));

    // The walk ends at rest.
    let last = samples.last().expect("rows");
    let peak = |f: &dyn Fn(&Sample<f64>) -> f64| samples.iter().map(f).fold(0.0f64, f64::max);
    let v_peak = peak(&|s| amax(&s.state.motion.yd));
    let a_peak = peak(&|s| amax(&s.state.motion.ydd));
    out.push(Property::new(
        "the walk ends at rest: ẏ and ÿ at the last row (relative to their peaks)",
        "spec/02-program-of-motion.md §2.6",
        (
            (amax(&last.state.motion.yd) / v_peak).max(amax(&last.state.motion.ydd) / a_peak),
            at_sample(plan, last),
        ),
        1e-14,
        "the stop step ends with ẋ_H = ẍ_H = 0 and the swing ankle at rest: what remains is the rounding of the programs at t* = T0 (a few ulps)",
    ));
}

/// The program against 256-bit differences, f64 against the reference, the reference against
/// itself.
fn precision(
    out: &mut Vec<Property>,
    input: &WalkInput,
    drift: &DriftReport,
) -> Result<(), WalkError> {
    let eps = f64::EPSILON;
    // ẏ_n and ÿ_n against 256-bit central differences of the program (E9).
    out.push(Property::new(
        "ẏ_n, ÿ_n equal 256-bit central differences of y_n, ẏ_n (δ = 1e-20; independent check of c₀, erratum E9)",
        "spec/02-program-of-motion.md §2.4",
        super::program::program_differences(input)?,
        1e-30,
        "truncation δ² = 1e-40 times third derivatives ≤ 1e3, roundoff ε₂₅₆/δ ≈ 1e-57; a missing c₀ term shows at O(1)",
    ));

    // f64 against the reference, and the reference against itself.
    let w = drift.worst.as_ref();
    out.push(Property::new(
        "f64 agrees with the 256-bit MPFR reference (every column, relative to its peak)",
        "spec/04-numerics.md §4.4",
        w.map_or((f64::NAN, "—".into()), |c| {
            (c.max_rel, format!("{} at t = {} s ({})", c.column, c.t, c.phase))
        }),
        1e-11,
        format!(
            "ε·κ₁(C)·κ₁(C_c M⁻¹ C_cᵀ) = {:.2e} on this walk (7.5e-12 on the paper's): the rounding of Eq. (8) amplified by the Schur solve of Eq. (6)",
            eps * drift.conditioning[Matrix::C].max * drift.conditioning[Matrix::CcMinvCct].max
        ),
    ));
    let rung = drift
        .ladder
        .iter()
        .find(|r| r.bits_low == CERTIFICATE_BITS && r.bits_high == 2 * CERTIFICATE_BITS);
    out.push(Property::new(
        "the 256-bit reference agrees with 512 bits (every column, relative to its peak)",
        "spec/04-numerics.md §4.4",
        rung.and_then(|r| r.worst.as_ref())
            .map_or((f64::NAN, "—".into()), |c| {
                (c.max_rel, format!("{} at t = {} s ({})", c.column, c.t, c.phase))
            }),
        1e-70,
        "2⁻²⁵⁶ ≈ 8.6e-78 amplified by κ₁(C)·κ₁(C_c M⁻¹ C_cᵀ) (≤ 1e5 on validated walks) stays below 1e-72: 1e-70 leaves two digits",
    ));
    Ok(())
}

/// max |M ÿ − h − Bᵀτ − Σ C_iᵀλ_i| relative to the largest of the terms.
fn equation_of_motion_residual(plan: &WalkPlan<f64>, s: &Sample<f64>, d: &LawDynamics) -> f64 {
    let m = &s.state.motion;
    let inertia = mass_matrix(&plan.model, &m.y) * m.ydd;
    let torque = input_matrix::<f64>().transpose() * d.tau;
    let mut reaction = Coords::<f64>::zeros();
    for leg in Leg::BOTH {
        reaction += leg_rows(&m.c, leg).transpose() * d.reactions[leg.index()];
    }
    let res = inertia - d.h - torque - reaction;
    let scale = [amax(&inertia), amax(&d.h), amax(&torque), amax(&reaction)]
        .into_iter()
        .fold(0.0, f64::max);
    amax(&res) / scale
}

/// The largest jump of ÿ, τ, λ (the law's) between the two rows of a switch, relative to
/// each column's peak over the walk.
fn continuity(plan: &WalkPlan<f64>, samples: &[Sample<f64>], law: &[LawDynamics]) -> (f64, String) {
    let names = column_names();
    let cols: Vec<usize> = [Group::Ydd, Group::Tau, Group::Lambda]
        .into_iter()
        .flat_map(Group::columns)
        .collect();
    let row = |i: usize| -> Vec<f64> {
        let mut v: Vec<f64> = values(&samples[i].state).copied().collect();
        let d = &law[i];
        v[Group::Tau.columns()].copy_from_slice(d.tau.as_slice());
        let l = Group::Lambda.columns().start;
        v[l..l + 3].copy_from_slice(d.reactions[0].as_slice());
        v[l + 3..l + 6].copy_from_slice(d.reactions[1].as_slice());
        v
    };
    let rows: Vec<Vec<f64>> = (0..samples.len()).map(row).collect();
    let peaks: Vec<f64> = (0..names.len())
        .map(|c| rows.iter().fold(0.0f64, |m, r| m.max(r[c].abs())))
        .collect();
    worst((1..samples.len()).flat_map(|i| {
        let (a, b) = (&samples[i - 1], &samples[i]);
        let switch = a.t == b.t && a.phase != b.phase;
        let (ra, rb) = (&rows[i - 1], &rows[i]);
        let cols = &cols;
        let peaks = &peaks;
        let names = &names;
        cols.iter().filter(move |_| switch).map(move |&c| {
            let jump = (ra[c] - rb[c]).abs();
            let rel = if peaks[c] > 0.0 {
                jump / peaks[c]
            } else {
                jump
            };
            (
                rel,
                format!(
                    "{} at t = {} s ({} → {})",
                    names[c],
                    time_text(b.t),
                    plan.timeline.phases[a.phase].name(),
                    plan.timeline.phases[b.phase].name()
                ),
            )
        })
    }))
}
