//! Certification of the double-support force programs (issue 19): the paper's Eq. (19) and the
//! ZMP blend of spec/03-inverse-dynamics.md §3.13, in f64 and at 256 bits, one body per scalar.
//!
//! Independent references, none of them the crate's force-program code:
//! - the whole-body wrench W is Eq. (6) with λ_b = 0 (`ManagedProgram::None`, the single-support
//!   path of the same pipeline); the identity λ_c = W_c − T λ_b is checked with T built here from
//!   the ankles' positions computed from y by the model's kinematics (not the program's
//!   footprints);
//! - the blend α(s), the separation δ(s) and the CoPs are written here from §3.13's formulas;
//! - slopes at the switches are one-sided 256-bit differences.

mod common;

use impactless::force_program::{BlendShape, ForceProgramKind, ForceProgramSpec, ManagedProgram};
use impactless::inverse_dynamics::evaluate;
use impactless::model::{ankle, Leg, ModelSpec, Reaction};
use impactless::program::{GaitSpec, PhaseKind};
use impactless::reference::{with_precision, Mp};
use impactless::scalar::Decimal;
use impactless::walk::WalkPlan;
use impactless::Real;

/// The reference precision of the MPFR bodies.
const BITS: u32 = 256;

fn dec(s: &str) -> Decimal {
    s.parse().expect("decimal")
}

/// The ZMP blend with the given shape, power, landing CoP and lift-off CoP.
fn blend(alpha: BlendShape, power: u32, landing: &str, liftoff: Option<&str>) -> GaitSpec {
    GaitSpec {
        force: ForceProgramSpec {
            kind: ForceProgramKind::ZmpBlend,
            alpha,
            alpha_power: power,
            landing_cop: dec(landing),
            liftoff_cop: liftoff.map(dec),
        },
        ..GaitSpec::default()
    }
}

/// The blends the properties run on: the default, the cosine, every power, both lift-off forms.
fn blends() -> Vec<GaitSpec> {
    vec![
        blend(BlendShape::Smoothstep, 3, "0.05", None),
        blend(BlendShape::Cosine, 1, "0", None),
        blend(BlendShape::Smoothstep, 1, "0.02", Some("0.1")),
        blend(BlendShape::Smoothstep, 2, "-0.03", Some("0")),
        blend(BlendShape::Smoothstep, 4, "0.1", Some("0.12")),
    ]
}

fn f(x: &impl Real) -> f64 {
    x.to_f64()
}

/// α(s) from its definition (spec/03 §3.13), written independently of the crate's.
fn alpha_of<S: Real>(gait: &GaitSpec, s: &S) -> S {
    match gait.force.alpha {
        BlendShape::Cosine => (S::one() - (S::pi() * s.clone()).cos()) / S::from_int(2),
        BlendShape::Smoothstep => {
            let u = (1..gait.force.alpha_power).fold(s.clone(), |u, _| u * s.clone());
            S::from_int(3) * u.sq() - S::from_int(2) * u.sq() * u
        }
    }
}

/// The DS phases of the plan: (index, standing leg c, managed leg b).
fn double_supports<S: Real>(plan: &WalkPlan<S>) -> Vec<(usize, Leg, Leg)> {
    plan.timeline
        .phases
        .iter()
        .enumerate()
        .filter(|(_, p)| p.kind == PhaseKind::Double)
        .map(|(i, p)| (i, p.standing, p.standing.other()))
        .collect()
}

/// W_c at t* of DS phase i: Eq. (6) with λ_b = 0.
fn whole_body<S: Real>(plan: &WalkPlan<S>, i: usize, t: &S) -> Reaction<S> {
    let prog = &plan.programs[i];
    let st = evaluate(&plan.model, prog, ManagedProgram::None, t).expect("evaluates");
    st.reactions[prog.standing.index()].clone()
}

/// The instants s = k/10 of a DS phase, as t*.
fn tenths<S: Real>(plan: &WalkPlan<S>, i: usize) -> Vec<S> {
    let d = plan.programs[i].duration.clone();
    (0..=10)
        .map(|k| d.clone() * S::from_int(k) / S::from_int(10))
        .collect()
}

// --- λ_c = W_c − T λ_b --------------------------------------------------------------------

/// max |λ_c − (W_c − T λ_b)| / max |W| over every DS instant of `gait`.
fn identity_residual<S: Real>(gait: &GaitSpec) -> f64 {
    let plan = WalkPlan::<S>::new(&ModelSpec::default(), gait).unwrap();
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for (i, c, b) in double_supports(&plan) {
        for t in tenths(&plan, i) {
            let st = plan.state(i, &t).unwrap();
            let w = whole_body(&plan, i, &t);
            let (lc, lb) = (&st.reactions[c.index()], &st.reactions[b.index()]);
            let (ac, ab) = (
                ankle(&plan.model, &st.motion.y, c),
                ankle(&plan.model, &st.motion.y, b),
            );
            // T λ_b: the same force, its moment about A_c.
            let t_lb = [
                lb[0].clone(),
                lb[1].clone(),
                lb[2].clone() + (ab.x.clone() - ac.x.clone()) * lb[1].clone()
                    - (ab.y.clone() - ac.y.clone()) * lb[0].clone(),
            ];
            for k in 0..3 {
                let r = lc[k].clone() - (w[k].clone() - t_lb[k].clone());
                worst = worst.max(f(&r).abs());
                scale = scale.max(f(&w[k]).abs());
            }
        }
    }
    worst / scale
}

#[test]
fn standing_reaction_is_whole_body_wrench_less_the_managed_one_in_f64() {
    // Two Eq. (6) solves through M⁻¹ (κ₁(M) = 7.0e3 on the default walk, spec/04): their
    // difference carries κ₁(M) ε ≈ 1.6e-12 of the peak reaction; 1e-11 leaves 6× for the
    // transfer's products.
    let mut gaits = blends();
    gaits.push(GaitSpec::default());
    for g in &gaits {
        let r = identity_residual::<f64>(g);
        assert!(r <= 1e-11, "{}: {r:e}", g.force.kind.name());
    }
}

#[test]
fn standing_reaction_is_whole_body_wrench_less_the_managed_one_at_256_bits() {
    // The same identity: κ₁(M) 2^-255 ≈ 1.2e-73 of the peak; 1e-70 leaves 800×.
    with_precision(BITS, || {
        let mut gaits = blends();
        gaits.push(GaitSpec::default());
        for g in &gaits {
            let r = identity_residual::<Mp>(g);
            assert!(r <= 1e-70, "{}: {r:e}", g.force.kind.name());
        }
    });
}

// --- the split -------------------------------------------------------------------------------

/// The largest departure from §3.13's split over every DS instant where both feet carry at
/// least `min_share` of the load, relative to the whole-body F_y (forces) or in m (CoPs); and
/// the smallest F_y of either foot where the whole body is pushed up.
struct Split {
    forces: f64,
    cops: f64,
    min_fy: f64,
}

fn split<S: Real>(gait: &GaitSpec, min_share: f64) -> Split {
    let plan = WalkPlan::<S>::new(&ModelSpec::default(), gait).unwrap();
    let mut out = Split {
        forces: 0.0,
        cops: 0.0,
        min_fy: f64::INFINITY,
    };
    for (i, c, b) in double_supports(&plan) {
        let prog = &plan.programs[i];
        let (xc, xb) = (
            prog.ankles[c.index()].clone(),
            prog.ankles[b.index()].clone(),
        );
        // x_Z at both ends, from λ_b0 (at b) and from W at T_d (at c).
        let l0 = plan.lambda_b0[i].clone().unwrap();
        let xz0 = xb.clone() + l0[2].clone() / l0[1].clone();
        let w1 = whole_body(&plan, i, &prog.duration);
        let xz1 = xc.clone() + w1[2].clone() / w1[1].clone();
        let d0 = xz0 - xc.clone() - S::from_decimal(&gait.force.landing_cop);
        let d1 = match &gait.force.liftoff_cop {
            Some(cop) => xb.clone() + S::from_decimal(cop) - xz1,
            None => d0.clone(),
        };
        for t in tenths(&plan, i) {
            let s = t.clone() / prog.duration.clone();
            let a = alpha_of(gait, &s);
            let delta = d0.clone() + (d1.clone() - d0.clone()) * a.clone();
            let st = plan.state(i, &t).unwrap();
            let w = whole_body(&plan, i, &t);
            let (lc, lb) = (&st.reactions[c.index()], &st.reactions[b.index()]);
            let fy = w[1].clone();
            let rel = |x: S| f(&x).abs() / f(&fy);
            for k in 0..2 {
                let keep = S::one() - a.clone();
                out.forces = out
                    .forces
                    .max(rel(lb[k].clone() - keep * w[k].clone()))
                    .max(rel(lc[k].clone() - a.clone() * w[k].clone()));
            }
            if f(&fy) > 0.0 {
                out.min_fy = out.min_fy.min(f(&lb[1])).min(f(&lc[1]));
            }
            let share = f(&a).min(1.0 - f(&a));
            if share >= min_share {
                let xz = xc.clone() + w[2].clone() / fy.clone();
                let cop_b = xb.clone() + lb[2].clone() / lb[1].clone();
                let cop_c = xc.clone() + lc[2].clone() / lc[1].clone();
                let want_b = xz.clone() + a.clone() * delta.clone();
                let want_c = xz - (S::one() - a.clone()) * delta.clone();
                out.cops = out
                    .cops
                    .max(f(&(cop_b - want_b)).abs())
                    .max(f(&(cop_c - want_c)).abs());
            }
        }
    }
    out
}

#[test]
fn blend_splits_the_whole_body_wrench_in_f64() {
    for g in blends() {
        let sp = split::<f64>(&g, 1e-3);
        let what = format!("{:?} p={}", g.force.alpha, g.force.alpha_power);
        // λ_b = (1 − α)W_b directly; λ_c = αW_c through Eq. (6): κ₁(M) ε of F_y (1.6e-12).
        assert!(sp.forces <= 1e-11, "{what}: forces {:e}", sp.forces);
        // A CoP is M/F_y of a foot carrying at least 1e-3 of the load: the reaction's error
        // (≤ 1e-11 F_y, above) over 1e-3 F_y, times the ≤ 0.3 m lever: 3e-9 m; 1e-8 m.
        assert!(sp.cops <= 1e-8, "{what}: CoPs {:e} m", sp.cops);
        // Both feet push wherever the whole body is pushed up (rounding of an exact 0 at the
        // ends: ≤ 1e-11 of F_y ≈ 3e-9 N).
        assert!(sp.min_fy >= -3e-9, "{what}: F_y {:e} N", sp.min_fy);
    }
}

#[test]
fn blend_splits_the_whole_body_wrench_at_256_bits() {
    with_precision(BITS, || {
        for g in blends() {
            let sp = split::<Mp>(&g, 1e-60);
            let what = format!("{:?} p={}", g.force.alpha, g.force.alpha_power);
            // κ₁(M) 2^-255 ≈ 1.2e-73 of F_y; 1e-70.
            assert!(sp.forces <= 1e-70, "{what}: forces {:e}", sp.forces);
            // A CoP is M/F_y of a foot carrying at least 1e-60 of F_y: the reaction's error
            // (≤ 1e-70 F_y, above) over 1e-60 F_y, times the ≤ 0.3 m lever, 3e-11 m; 1e-9 m.
            assert!(sp.cops <= 1e-9, "{what}: CoPs {:e} m", sp.cops);
            assert!(sp.min_fy >= -1e-70, "{what}: F_y {:e} N", sp.min_fy);
        }
    });
}

#[test]
fn paper_program_does_not_split_the_wrench() {
    // The other side of the split property: Eq. (19)'s trailing foot keeps λ_b0's CoP, so the
    // split's CoP formula fails by centimetres (the same measure as above).
    let mut g = blend(BlendShape::Cosine, 1, "0", None);
    g.force.kind = ForceProgramKind::Paper;
    let sp = split::<f64>(&g, 1e-3);
    assert!(
        sp.cops > 1e-3,
        "Eq. (19) unexpectedly follows the split: {:e}",
        sp.cops
    );
}

// --- boundary values -------------------------------------------------------------------------

/// (max |λ_b(T_d)|, max |λ_b(0) − λ_b0| / |λ_b0|, max |λ_c(0)| / |λ_b0|) over the DS phases.
fn ends<S: Real>(gait: &GaitSpec) -> (f64, f64, f64) {
    let plan = WalkPlan::<S>::new(&ModelSpec::default(), gait).unwrap();
    let (mut lift, mut start, mut land) = (0.0f64, 0.0f64, 0.0f64);
    for (i, c, b) in double_supports(&plan) {
        let prog = &plan.programs[i];
        let l0 = plan.lambda_b0[i].clone().unwrap();
        let scale = f(&l0[1]);
        let end = plan.state(i, &prog.duration).unwrap();
        let at0 = plan.state(i, &S::zero()).unwrap();
        for k in 0..3 {
            lift = lift.max(f(&end.reactions[b.index()][k]).abs());
            start =
                start.max(f(&(at0.reactions[b.index()][k].clone() - l0[k].clone())).abs() / scale);
            land = land.max(f(&at0.reactions[c.index()][k]).abs() / scale);
        }
    }
    (lift, start, land)
}

#[test]
fn blend_boundary_values_in_f64() {
    for g in blends() {
        let (lift, start, land) = ends::<f64>(&g);
        // 1 − α(1) is an exact 0 (spec/03 §3.13): λ_b(T_d) = 0 exactly.
        assert_eq!(lift, 0.0);
        // W_b(0⁺) of the DS formulas against λ_c(T⁻) of the SS formulas, and λ_c(0⁺) of Eq. (6):
        // κ₁(M) ε ≈ 1.6e-12 of the load.
        assert!(start <= 1e-11, "λ_b(0) − λ_b0: {start:e}");
        assert!(land <= 1e-11, "λ_c(0): {land:e}");
    }
}

#[test]
fn blend_boundary_values_at_256_bits() {
    with_precision(BITS, || {
        for g in blends() {
            let (lift, start, land) = ends::<Mp>(&g);
            assert_eq!(lift, 0.0);
            // κ₁(M) 2^-255 ≈ 1.2e-73; 1e-70.
            assert!(start <= 1e-70, "λ_b(0) − λ_b0: {start:e}");
            assert!(land <= 1e-70, "λ_c(0): {land:e}");
        }
    });
}

// --- the landing CoP at 0⁺ ---------------------------------------------------------------------

/// The landing foot's CoP (m ahead of its ankle) at t* into the first DS phase.
fn landing_cop_at(plan: &WalkPlan<Mp>, t: &Mp) -> f64 {
    let (i, c, _) = double_supports(plan)[0];
    let st = plan.state(i, t).unwrap();
    f(&(st.reactions[c.index()][2].clone() / st.reactions[c.index()][1].clone()))
}

#[test]
fn landing_cop_tends_to_the_configured_point_from_the_right() {
    // At 256 bits a load of 1e-30 N is carried with 40 digits (the rounding of F_y is 3e-75 N),
    // so M_c/F_yc at t* = 1e-7 s is the limit's value to within the ZMP's motion: |ẋ_Z| ≈ 0.42
    // m/s (spec/03 §3.13) times t*, 4.2e-8 m. f64 cannot see such loads (spec/05 §5.2).
    with_precision(BITS, || {
        for (g, landing) in [
            (blend(BlendShape::Smoothstep, 3, "0.05", None), 0.05),
            (blend(BlendShape::Cosine, 1, "0", None), 0.0),
            (blend(BlendShape::Smoothstep, 2, "-0.03", Some("0")), -0.03),
        ] {
            let plan = WalkPlan::<Mp>::new(&ModelSpec::default(), &g).unwrap();
            let t1 = Mp::from_int(1) / Mp::from_int(10_000_000);
            let t2 = t1.clone() / Mp::from_int(10);
            let (d1, d2) = (landing_cop_at(&plan, &t1), landing_cop_at(&plan, &t2));
            // Within 1 m/s · t* of the configured point (2.4× the ZMP's speed).
            assert!(
                (d1 - landing).abs() <= 1e-7,
                "{d1} at 1e-7 s, want {landing}"
            );
            assert!(
                (d2 - landing).abs() <= 1e-8,
                "{d2} at 1e-8 s, want {landing}"
            );
            // And converging linearly: the offset shrinks with t* (a limit, not a coincidence).
            assert!((d2 - landing).abs() < (d1 - landing).abs());
        }
        // The other side: Eq. (19)'s landing CoP tends to 16.57 m ahead of the ankle.
        let plan = WalkPlan::<Mp>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
        let d = landing_cop_at(&plan, &(Mp::from_int(1) / Mp::from_int(10_000_000)));
        assert!((d - 16.57).abs() < 0.01, "Eq. (19) at 1e-7 s: {d} m");
    });
}

// --- smoothness at the switches (256-bit one-sided differences) ----------------------------------

/// (λ(t + h) − λ(t))/h for the reaction of `leg` in phase `i` (h may be negative: left slopes).
fn slope(plan: &WalkPlan<Mp>, i: usize, leg: Leg, t: &Mp, h: &Mp) -> [f64; 3] {
    let a = plan.state(i, t).unwrap().reactions[leg.index()].clone();
    let b = plan.state(i, &(t.clone() + h.clone())).unwrap().reactions[leg.index()].clone();
    [0, 1, 2].map(|k| f(&((b[k].clone() - a[k].clone()) / h.clone())))
}

/// The same slope of the whole-body wrench at the managed ankle b (W_b = W_c moved to b).
fn whole_body_slope_at_b(plan: &WalkPlan<Mp>, i: usize, t: &Mp, h: &Mp) -> [f64; 3] {
    let prog = &plan.programs[i];
    let (c, b) = (prog.standing, prog.standing.other());
    let at_b = |t: &Mp| {
        let w = whole_body(plan, i, t);
        let lever = prog.ankles[c.index()].clone() - prog.ankles[b.index()].clone();
        [
            w[0].clone(),
            w[1].clone(),
            w[2].clone() + lever * w[1].clone(),
        ]
    };
    let (w0, w1) = (at_b(t), at_b(&(t.clone() + h.clone())));
    [0, 1, 2].map(|k| f(&((w1[k].clone() - w0[k].clone()) / h.clone())))
}

fn max_abs(v: [f64; 3]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn blend_is_smooth_at_the_switches_where_the_motion_is() {
    // h = 1e-30 s: a first difference is off by h |λ''| ≤ 1e-30 · 1e6 N/s² and by the rounding
    // 2^-255 · 300 N / h ≈ 3e-45 N/s; slopes are compared to 1e-20 N/s (N m/s).
    with_precision(BITS, || {
        let h = (0..30).fold(Mp::from_int(1), |h, _| h / Mp::from_int(10));
        let tol = 1e-20;
        let g = blend(BlendShape::Smoothstep, 3, "0.05", None);
        let blend_plan = WalkPlan::<Mp>::new(&ModelSpec::default(), &g).unwrap();
        let paper = WalkPlan::<Mp>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
        for (i, c, b) in double_supports(&blend_plan) {
            let td = blend_plan.programs[i].duration.clone();
            // The landing foot loads with zero rate (C¹ with its swing phase, λ = 0)...
            let landing = max_abs(slope(&blend_plan, i, c, &Mp::from_int(0), &h));
            assert!(landing <= tol, "DS{i}: landing slope {landing:e}");
            // ...which Eq. (19) does not (its rate is Ẇ_c(0⁺), hundreds of N/s).
            let landing_paper = max_abs(slope(&paper, i, c, &Mp::from_int(0), &h));
            assert!(
                landing_paper > 1.0,
                "DS{i}: Eq. (19) landing slope {landing_paper:e}"
            );
            // The trailing foot unloads with zero rate (both programs).
            let off = max_abs(slope(&blend_plan, i, b, &td, &(-h.clone())));
            assert!(off <= tol, "DS{i}: trailing slope at lift-off {off:e}");
            // At touchdown the trailing foot follows W_b: λ̇_b(0⁺) = Ẇ_b(0⁺) (no kink of the
            // program's own), while Eq. (19) starts with zero slope.
            let lb = slope(&blend_plan, i, b, &Mp::from_int(0), &h);
            let wb = whole_body_slope_at_b(&blend_plan, i, &Mp::from_int(0), &h);
            let kink = max_abs([lb[0] - wb[0], lb[1] - wb[1], lb[2] - wb[2]]);
            assert!(kink <= tol, "DS{i}: λ̇_b(0⁺) − Ẇ_b(0⁺) = {kink:e}");
            assert!(max_abs(wb) > 1.0, "DS{i}: W_b does change at touchdown");
            assert!(max_abs(slope(&paper, i, b, &Mp::from_int(0), &h)) <= tol);
            // On the SS side of the same switch λ_c = W: the trailing foot's slope jumps by
            // Ẇ(0⁺) − Ẇ(T⁻), the motion's own kink (spec/03 §3.13: the program of motion is C²,
            // not C³). Shown here, and bounded below so that the statement stays true.
            let prev = i - 1;
            let tp = blend_plan.programs[prev].duration.clone();
            let ss = slope(&blend_plan, prev, b, &tp, &(-h.clone()));
            let jump = max_abs([lb[0] - ss[0], lb[1] - ss[1], lb[2] - ss[2]]);
            eprintln!("DS{i}: the motion's kink in the trailing foot's λ̇ at touchdown: {jump:.3e}");
            assert!(jump > tol, "DS{i}: no kink: the motion would be C³ here");
        }
    });
}

#[test]
fn printed_appendix_certificate_is_refused_for_the_blend_only() {
    use impactless::certify::certificate::{check_law_and_program, ForceLaw};
    use impactless::config::WalkInput;
    let paper = WalkInput::default();
    let zmp = WalkInput {
        gait: blend(BlendShape::Smoothstep, 3, "0.05", None),
        ..WalkInput::default()
    };
    for law in ForceLaw::ALL {
        assert!(check_law_and_program(&paper, law).is_ok(), "{law:?}");
    }
    assert!(check_law_and_program(&zmp, ForceLaw::Derived).is_ok());
    let e = check_law_and_program(&zmp, ForceLaw::PrintedAppendix).unwrap_err();
    assert!(
        e.0.contains("zmp-blend") && e.0.contains("Eq. 19"),
        "{}",
        e.0
    );
}

#[test]
fn a_blend_without_a_zmp_is_refused_as_bad_input_on_one_side_only() {
    // g = 0.01 m/s²: the whole body's F_y at the first touchdown is m (g + ÿ_G) < 0, so the
    // blend has no ZMP there; g = 0.1 pushes the body up at every touchdown and lift-off.
    use impactless::failure::Failure;
    let model = |g: &str| ModelSpec {
        g: dec(g),
        ..ModelSpec::default()
    };
    let gait = blend(BlendShape::Smoothstep, 3, "0.05", None);
    let e = WalkPlan::<f64>::new(&model("0.01"), &gait).unwrap_err();
    assert!(
        e.to_string().contains("does not push the whole body up"),
        "{e}"
    );
    assert!(matches!(Failure::from(e), Failure::BadInput(_)));
    assert!(WalkPlan::<f64>::new(&model("0.1"), &gait).is_ok());
    // The paper's program needs no ZMP: the same model walks.
    assert!(WalkPlan::<f64>::new(&model("0.01"), &GaitSpec::default()).is_ok());
}
