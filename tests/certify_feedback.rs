//! Certification of the feedback law (Eqs. 10–13, spec/06-feedback-and-simulation.md §6.2–§6.4)
//! from the plant's own sensitivities: at nominal DS and SS states of the default walk, the
//! constrained forward dynamics (the saddle-point system of spec/03 §3.9, as the plant solves
//! it) gives Y = ∂ÿ/∂τ and S_b = ∂λ_b/∂τ, and the controller's G_p, G_f must satisfy
//!
//! * S_b G_f = −I and Y G_f = 0 (the force loop moves λ_b and nothing else; sign §6.4),
//! * S_b G_p = 0 and Y G_p = C⁻¹ on the program columns (the motion loop moves the program
//!   accelerations and not λ_b),
//! * K_c = K_p = 0 and Δλ_b = 0 ⇒ Δτ = 0 exactly.
//!
//! One generic body, run in f64 and at 256 bits, at 7 chosen and 40 seeded random instants
//! covering every phase. Tolerances: c·κ·ε with κ the 1-norm
//! condition numbers of the saddle-point matrix and of C measured in the same run.

use impactless::feedback::{correction, program_errors, program_rows, tables, GainSpec, Tables};
use impactless::linalg::{condition1, norm1, Lu};
use impactless::model::{mass_matrix, Leg, ModelSpec, Reaction, N};
use impactless::program::{GaitSpec, PhaseKind};
use impactless::reference::{with_precision, Mp};
use impactless::simulation::plant::{foot_constraints, forward_dynamics, Support};
use impactless::walk::WalkPlan;
use impactless::Real;
use nalgebra::{SMatrix, SVector};

/// Nominal instants certified: (phase index, t* as a fraction of the phase): SS0, DS1, SS1,
/// DS2 and the stop step, early, middle and late.
const INSTANTS: [(usize, i32, i32); 7] = [
    (0, 1, 3),
    (1, 1, 10),
    (1, 1, 2),
    (2, 1, 2),
    (3, 9, 10),
    (4, 1, 4),
    (10, 2, 3),
];

fn rel<S: Real, const R: usize, const C: usize>(res: &SMatrix<S, R, C>, scale: S) -> f64 {
    (norm1(res) / scale).to_f64()
}

/// The plant's support at the nominal state of phase `p`: standing foot fixed at its
/// footprint, and in DS the managed foot too.
fn support<S: Real>(plan: &WalkPlan<S>, p: usize) -> Support<S> {
    let prog = &plan.programs[p];
    let mut s = Support::single(prog.standing, prog.ankles[prog.standing.index()].clone());
    if prog.kind == PhaseKind::Double {
        let b = prog.standing.other();
        s.feet[b.index()] = Some(prog.ankles[b.index()].clone());
    }
    s
}

/// κ₁ of the saddle-point matrix [M −C_mᵀ; C_m 0] at the nominal state (C_m the material rows).
fn saddle_condition<S: Real>(plan: &WalkPlan<S>, p: usize, tab: &Tables<S>) -> f64 {
    let m = &tab.motion;
    let rows = foot_constraints(&plan.model, &support(plan, p), &m.y, &m.yd);
    let mass = mass_matrix(&plan.model, &m.y);
    let mut a = SMatrix::<S, 15, 15>::zeros();
    a.fixed_view_mut::<N, N>(0, 0).copy_from(&mass);
    let mut k = N;
    for fc in rows.iter().flatten() {
        a.fixed_view_mut::<N, 3>(0, k)
            .copy_from(&(-fc.c.transpose()));
        a.fixed_view_mut::<3, N>(k, 0).copy_from(&fc.c);
        k += 3;
    }
    for i in k..15 {
        a[(i, i)] = S::one(); // pad SS to 15×15 with an identity block (κ unaffected in order)
    }
    condition1(&a)
        .expect("saddle-point matrix regular")
        .to_f64()
}

#[derive(Debug, Default)]
struct Worst {
    force: f64,
    motion: f64,
    bound_ratio: f64,
}

/// The fixed instants and 40 seeded random ones, spread over all 11 phases of the default walk.
fn instants() -> Vec<(usize, i32, i32)> {
    let mut rng = impactless::simulation::NoiseSource::new(10);
    let mut out = INSTANTS.to_vec();
    for i in 0..40 {
        // |N(0,1)| folded into (0, 1): a fraction of the phase, in thousandths.
        let u = (rng.gaussian().abs() * 300.0) as i32 % 999 + 1;
        out.push((i % 11, u, 1000));
    }
    out
}

fn certify<S: Real>() -> Worst {
    let plan = WalkPlan::<S>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
    let eps = S::epsilon().to_f64();
    let mut w = Worst::default();
    for (p, num, den) in instants() {
        let prog = &plan.programs[p];
        let t = prog.duration.clone() * S::from_int(num) / S::from_int(den);
        let tab = tables(&plan, p, &t).unwrap();
        let m = &tab.motion;
        // The tables carry the nominal walk's own τ_n and λ_bn, to the last bit.
        let st = plan.state(p, &t).unwrap();
        assert!(tab.tau_n == st.tau && tab.motion.y == st.motion.y);
        if tab.kind == PhaseKind::Double {
            assert!(tab.lambda_bn == st.reactions[tab.standing.other().index()]);
        }
        let zero = SVector::<S, N>::zeros();
        let resp = forward_dynamics(
            &plan.model,
            &support(&plan, p),
            &m.y,
            &m.yd,
            &zero,
            &S::zero(),
        )
        .unwrap();
        // The plant reproduces the nominal acceleration with τ_n (so these are the sensitivities
        // at the nominal state, not elsewhere).
        let (ydd, _) = resp.at(&tab.tau_n);
        let y_scale = norm1(&m.ydd) + S::one();
        assert!(rel(&(ydd - m.ydd.clone()), y_scale) < 1e3 * 1e4 * eps);
        let c_inv = Lu::new(m.c.clone()).unwrap().inverse();
        let (k_sp, k_c) = (
            saddle_condition(&plan, p, &tab),
            condition1(&m.c).unwrap().to_f64(),
        );
        let kappa = k_sp + k_c;
        // First-order forward-error bound of the backward-stable solves behind Y, S_b (saddle
        // point) and C⁻¹: (κ(saddle) + κ(C))·ε. Measured residuals are ~ε, 1e-3 of it.
        let bound = kappa * eps;
        let y_tau = &resp.ydd_dirs;
        let cols = program_rows(tab.kind, tab.standing);
        let prog_cols: Vec<usize> = (0..N).filter(|&j| cols[j]).collect();
        let gp = &tab.g_p;
        // Y G_p − C⁻¹ on the program columns; S_b G_p there (DS).
        let ygp = y_tau.clone() * gp.clone();
        let mut res_m = SMatrix::<S, N, N>::zeros();
        for &j in &prog_cols {
            res_m.set_column(j, &(ygp.column(j) - c_inv.column(j)));
        }
        let mut motion = rel(&res_m, norm1(y_tau) * norm1(gp) + norm1(&c_inv));
        if tab.kind == PhaseKind::Double {
            let b = tab.standing.other().index();
            let s_b = &resp.lambda_dirs[b];
            let sgp = s_b.clone() * gp.clone();
            let mut res_s = SMatrix::<S, 3, N>::zeros();
            for &j in &prog_cols {
                res_s.set_column(j, &sgp.column(j));
            }
            motion = motion.max(rel(&res_s, norm1(s_b) * norm1(gp)));
            let gf = &tab.g_f;
            let res_f = s_b.clone() * gf.clone() + SMatrix::<S, 3, 3>::identity();
            let res_y = y_tau.clone() * gf.clone();
            let force =
                rel(&res_f, norm1(s_b) * norm1(gf)).max(rel(&res_y, norm1(y_tau) * norm1(gf)));
            assert!(
                force <= bound,
                "phase {p}: S_b G_f + I, Y G_f: {force:e} > {bound:e}"
            );
            w.force = w.force.max(force);
            w.bound_ratio = w.bound_ratio.max(force / bound);
            // The printed sign is the right one: with +G_f the force error shrinks.
            assert!((s_b.clone() * gf.clone())[(1, 1)].to_f64() < 0.0);
        }
        assert!(
            motion <= bound,
            "phase {p}: Y G_p − C⁻¹, S_b G_p: {motion:e} > {bound:e}"
        );
        w.motion = w.motion.max(motion);
        w.bound_ratio = w.bound_ratio.max(motion / bound);
    }
    w
}

#[test]
fn decoupling_holds_in_f64() {
    let w = certify::<f64>();
    eprintln!(
        "f64: force loop {:.3e}, motion loop {:.3e}, worst/bound {:.3e}",
        w.force, w.motion, w.bound_ratio
    );
}

#[test]
fn decoupling_holds_at_256_bits() {
    let w = with_precision(256, certify::<Mp>);
    eprintln!(
        "256 bits: force loop {:.3e}, motion loop {:.3e}, worst/bound {:.3e}",
        w.force, w.motion, w.bound_ratio
    );
}

/// With K_c = K_p = 0 and Δλ_b = 0 (and no integral) Δτ is exactly zero, whatever the state.
fn zero_gains_give_zero<S: Real>() {
    let plan = WalkPlan::<S>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
    let spec = GainSpec {
        omega: "0".parse().unwrap(),
        ..GainSpec::default()
    };
    let gains = spec.to_gains::<S>();
    for (p, num, den) in INSTANTS {
        let t = plan.programs[p].duration.clone() * S::from_int(num) / S::from_int(den);
        let tab = tables(&plan, p, &t).unwrap();
        // A state off the program: y_n + 0.01·(1, 2, …, 9), ẏ_n − 0.1·(1, …, 9).
        let y = tab.motion.y.clone()
            + SVector::<S, N>::from_fn(|i, _| S::from_int(i as i32 + 1) / S::from_int(100));
        let yd = tab.motion.yd.clone()
            - SVector::<S, N>::from_fn(|i, _| S::from_int(i as i32 + 1) / S::from_int(10));
        let (phi, dphi) = program_errors(&plan, &tab, &y, &yd);
        assert!(
            phi.iter().any(|v| !v.is_zero()),
            "the state is off the program"
        );
        let z = Reaction::<S>::zeros();
        let dtau = correction(&tab, &gains, &phi, &dphi, &z, &z);
        assert!(dtau.iter().all(|v| v.is_zero()), "phase {p}: Δτ = {dtau:?}");
    }
}

#[test]
fn zero_gains_give_exactly_zero_correction() {
    zero_gains_give_zero::<f64>();
    with_precision(256, zero_gains_give_zero::<Mp>);
}

/// φ* keeps exactly the motion program rows: (a) and the swing leg's (b1) in SS, (a) in DS.
#[test]
fn program_rows_are_a_and_b1() {
    let ss = program_rows(PhaseKind::Single, Leg::L);
    assert_eq!(
        ss,
        [true, true, true, true, true, true, false, false, false]
    );
    let ds = program_rows(PhaseKind::Double, Leg::R);
    assert_eq!(
        ds,
        [true, true, true, false, false, false, false, false, false]
    );
}

// ---------------------------------------------------------------------------------------
// The per-evaluation f64 path of the closed loop allocates nothing (HELPERS: fixed-size
// nalgebra throughout): a counting global allocator, counting only on a thread that asks.

#[path = "common/counting.rs"]
mod counting;

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

#[test]
fn closed_loop_evaluation_allocates_nothing_in_f64() {
    use counting::allocations_in;
    use impactless::feedback::{force_correction, motion_correction, Controller};
    use impactless::simulation::plant::{plastic_impact, respond};
    // The counter counts: a Vec registers.
    assert!(allocations_in(|| vec![0.0f64; 8]).0 >= 1);
    let plan = WalkPlan::<f64>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
    let controller = Controller::new(&plan);
    let gains = GainSpec::default().to_gains::<f64>();
    let zero9 = SVector::<f64, N>::zeros();
    let mut total = 0;
    for (p, num, den) in INSTANTS {
        let t = plan.programs[p].duration * f64::from(num) / f64::from(den);
        let sup = support(&plan, p);
        let (n, ()) = allocations_in(|| {
            let tab = controller.tables(p, &t).unwrap();
            let y = tab.motion.y + SVector::<f64, N>::repeat(1e-3);
            let (phi, dphi) = program_errors(&plan, &tab, &y, &tab.motion.yd);
            let z = Reaction::<f64>::zeros();
            // α = 20/s below is the default Baumgarte rate; what is counted does not depend on it.
            let tau = tab.tau_n
                + motion_correction(&tab, &gains, &phi, &dphi)
                + force_correction(&tab, &gains, &z, &z);
            let r1 = respond(
                &plan.model,
                &sup,
                &y,
                &tab.motion.yd,
                &zero9,
                &20.0,
                &tau,
                None,
            );
            let r4 = respond(
                &plan.model,
                &sup,
                &y,
                &tab.motion.yd,
                &zero9,
                &20.0,
                &tau,
                Some(&tab.g_f),
            );
            let full = forward_dynamics(&plan.model, &sup, &y, &tab.motion.yd, &zero9, &20.0);
            let imp = plastic_impact(&plan.model, &sup, &y, &tab.motion.yd);
            std::hint::black_box((r1.unwrap(), r4.unwrap(), full.unwrap(), imp.unwrap()));
        });
        total += n;
    }
    assert_eq!(
        total,
        0,
        "{total} allocations in {} evaluations",
        INSTANTS.len()
    );
}
