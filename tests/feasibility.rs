//! Physical feasibility of the ground reactions (issue 5 §3): the sign of the centre of
//! pressure, the force program's CoP, the touchdown finding (the new standing foot asked for
//! an ankle moment at near-zero load), unilateral contact and the foot excursions.

use impactless::analysis::feasibility::{feasibility, FeasibilityReport, FootExtent, Role, Side};
use impactless::config::{self, Config};
use impactless::model::{Leg, Model};
use impactless::program::PhaseKind;
use impactless::reference::{with_precision, Mp};
use impactless::walk::{nominal_walk, WalkPlan};
use impactless::Real;
use rug::Rational;
use std::process::Command;

fn plan_of(text: &str) -> (Config, WalkPlan<f64>) {
    let c = config::parse(text, "t.toml").unwrap();
    let plan = WalkPlan::<f64>::new(&c.model, &c.gait).unwrap();
    (c, plan)
}

fn report(text: &str) -> FeasibilityReport {
    let (c, plan) = plan_of(text);
    feasibility(&plan, c.dt.rational(), FootExtent::of(&c.foot)).unwrap()
}

/// Reaction [F_x, F_y, M] of `leg` at `local` seconds into phase `p`.
fn reaction(plan: &WalkPlan<f64>, p: usize, leg: Leg, local: f64) -> [f64; 3] {
    let r = plan.state(p, &local).unwrap().reactions[leg.index()];
    [r[0], r[1], r[2]]
}

/// x of the whole-body centre of mass, from the body positions of spec/01 §1.1 written out
/// here (leg links along e(θ) = (sin θ, −cos θ), the trunk along (sin θ_T, cos θ_T)).
fn com_x(m: &Model<f64>, y: &[f64]) -> f64 {
    let mut sum = m.m_t * (y[0] + m.c_t * y[8].sin());
    for leg in [[2, 3, 4], [5, 6, 7]] {
        let (t1, t2, t3) = (y[leg[0]], y[leg[1]], y[leg[2]]);
        let knee = y[0] + m.l1 * t1.sin();
        let ankle = knee + m.l2 * t2.sin();
        sum += m.m1 * (y[0] + m.c1 * t1.sin());
        sum += m.m2 * (knee + m.c2 * t2.sin());
        sum += m.m3 * (ankle + m.c3 * t3.sin());
    }
    sum / m.mass
}

/// At rest (t = 0 and the end of the walk) the whole weight stands on one foot, so the
/// ground force must pass under the centre of mass: CoP = M/F_y = x_com − x_A. This fixes
/// the sign of the CoP formula (with −M/F_y it would be mirrored about the ankle).
#[test]
fn centre_of_pressure_at_rest_is_under_the_centre_of_mass() {
    let (_, plan) = plan_of("");
    let last = plan.timeline.phases.len() - 1;
    let end = f64::from_rational(&plan.timeline.phases[last].duration);
    for (p, local, leg) in [(0, 0.0, Leg::L), (last, end, Leg::R)] {
        let st = plan.state(p, &local).unwrap();
        let y: Vec<f64> = st.motion.y.iter().copied().collect();
        let x_a = f64::from_rational(&plan.timeline.phases[p].ankles[leg.index()]);
        let [fx, fy, m] = reaction(&plan, p, leg, local);
        let weight = plan.model.mass * plan.model.g;
        // Statics: the exact loads are m g and 0; the solve leaves ~1e-13 relative.
        assert!((fy - weight).abs() < 1e-9 * weight && fx.abs() < 1e-9 * weight);
        let d = com_x(&plan.model, &y) - x_a;
        // CoP from Eq. (6) vs body kinematics: the same 0.1 m-scale length from two
        // computations agrees to rounding (1e-12 m).
        assert!(
            (m / fy - d).abs() < 1e-12,
            "CoP {} vs com − ankle {d}",
            m / fy
        );
        assert!(d.abs() > 0.01, "a non-trivial lever arm: {d}");
    }
    // The report's CoP range of the L foot over SS0 contains the value at rest, −0.056 m.
    let r = report("");
    let ss0 = r.feet.iter().find(|f| f.phase == "SS0").unwrap();
    assert_eq!(ss0.leg, Leg::L);
    let (lo, hi) = (ss0.cop_min.unwrap().value, ss0.cop_max.unwrap().value);
    let st = plan.state(0, &0.0).unwrap();
    let at_rest = st.reactions[1][2] / st.reactions[1][1];
    assert!(
        lo <= at_rest && at_rest <= hi && at_rest < -0.05,
        "{lo} {at_rest} {hi}"
    );
}

/// Eq. (19) scales all of λ_b0 by the same factor, so the managed (trailing) foot keeps the
/// CoP it had at the end of the preceding single support throughout double support.
#[test]
fn managed_foot_keeps_its_centre_of_pressure() {
    let (_, plan) = plan_of("");
    for (p, phase) in plan.timeline.phases.iter().enumerate() {
        if phase.kind != PhaseKind::Double {
            continue;
        }
        let managed = phase.standing.other();
        let prev_end = f64::from_rational(&plan.timeline.phases[p - 1].duration);
        let [_, fy0, m0] = reaction(&plan, p - 1, managed, prev_end);
        let t_d = f64::from_rational(&phase.duration);
        for k in 0..20 {
            let local = t_d * k as f64 / 20.0;
            let [_, fy, m] = reaction(&plan, p, managed, local);
            // Two roundings of the same ratio: 1e-12 relative.
            assert!(
                ((m / fy) - m0 / fy0).abs() < 1e-12 * (m0 / fy0).abs(),
                "{} at {local}",
                phase.name()
            );
        }
    }
    let r = report("");
    for f in r.feet.iter().filter(|f| f.role == Role::Managed) {
        let (lo, hi) = (f.cop_min.unwrap().value, f.cop_max.unwrap().value);
        assert!(hi - lo < 1e-12, "{}: {lo} .. {hi}", f.phase);
    }
}

/// The known finding: right after every touchdown the new standing foot is asked for an ankle
/// moment while its vertical load is still near zero, so the CoP lies metres ahead of it.
#[test]
fn touchdown_puts_the_centre_of_pressure_metres_ahead() {
    let r = report("");
    assert_eq!(r.touchdowns.len(), 5);
    for td in &r.touchdowns {
        let at = |a: f64| td.probes.iter().find(|p| p.after == a).unwrap();
        let (p1us, p1ms, p20ms) = (at(1e-6), at(1e-3), at(2e-2));
        // Near-zero load: 1 ms after touchdown the foot carries < 0.01 % of m g.
        assert!(
            p1ms.fy > 0.0 && p1ms.fy < 1e-4 * r.weight,
            "{}: F_y {}",
            td.phase,
            p1ms.fy
        );
        // ... but a moment: the CoP is > 10 m ahead at 1 µs, > 4 m at 1 ms, < 0.25 m at 20 ms.
        assert!(p1us.cop.unwrap() > 10.0, "{:?}", p1us);
        assert!(p1ms.cop.unwrap() > 4.0, "{:?}", p1ms);
        assert!(p20ms.cop.unwrap() < 0.25, "{:?}", p20ms);
        // M grows linearly from touchdown (M/t* the same at 1 µs and 10 µs to 1 %), F_y with
        // a small slope: the ratio has a finite but metres-large limit.
        let p10us = at(1e-5);
        let (s1, s10) = (p1us.m / 1e-6, p10us.m / 1e-5);
        assert!((s1 - s10).abs() < 0.01 * s1, "dM/dt {s1} vs {s10}");
        // The CoP falls monotonically back towards the foot over the probes up to 20 ms.
        let cops: Vec<f64> = td
            .probes
            .iter()
            .filter(|p| p.after <= 2e-2)
            .map(|p| p.cop.unwrap())
            .collect();
        assert!(cops.windows(2).all(|w| w[1] < w[0]), "{cops:?}");
        // Times to come within 1 m, 0.5 m, 0.25 m of the ankle: a few to ~20 ms.
        let within: Vec<f64> = td.within.iter().map(|(_, t)| t.unwrap()).collect();
        assert!(within.windows(2).all(|w| w[1] > w[0]), "{within:?}");
        assert!(within[0] > 1e-3 && within[2] < 3e-2, "{within:?}");
    }
    // The same with the walk sampled at dt = 0.001 (the CSV itself): the first row after each
    // touchdown already shows the new standing foot's CoP metres ahead of the ankle.
    let (c, _) = plan_of("");
    let dt = Rational::from((1, 1000));
    let (plan, samples) = nominal_walk::<f64>(&c.model, &c.gait, &dt).unwrap();
    let mut seen = 0;
    for s in &samples {
        let phase = &plan.timeline.phases[s.phase];
        if phase.kind == PhaseKind::Double && (s.t_local - 1e-3).abs() < 1e-12 {
            let r = s.state.reactions[phase.standing.index()];
            assert!(
                r[2] / r[1] > 4.0,
                "{} at t = {}: CoP {}",
                phase.name(),
                s.t,
                r[2] / r[1]
            );
            seen += 1;
        }
    }
    assert_eq!(seen, 5);
}

/// The touchdown transient at 128 bits against f64. λ_c is a difference of m g-sized terms,
/// so f64 leaves absolute errors of about 1e-13 m g in F_y and 1e-13 m g · 0.1 m in M; the
/// relative error of M/F_y is bounded by 1e-12 m g (1/F_y + 0.1 m/|M|) with 10× headroom
/// (measured: 1e-7 relative 1 µs after touchdown, where F_y is 2.5e-8 of m g; 1e-14 at 0.1 s).
#[test]
fn touchdown_numbers_hold_at_reference_precision() {
    let c = config::parse("[gait]\nsteps = 2\n[output]\ndt = 0.1\n", "t").unwrap();
    let f = {
        let plan = WalkPlan::<f64>::new(&c.model, &c.gait).unwrap();
        feasibility(&plan, c.dt.rational(), FootExtent::default()).unwrap()
    };
    let m = with_precision(128, || {
        let plan = WalkPlan::<Mp>::new(&c.model, &c.gait).unwrap();
        feasibility(&plan, c.dt.rational(), FootExtent::default()).unwrap()
    });
    assert_eq!(f.touchdowns[0].probes.len(), m.touchdowns[0].probes.len());
    for (pf, pm) in f.touchdowns[0].probes.iter().zip(&m.touchdowns[0].probes) {
        let (a, b) = (pf.cop.unwrap(), pm.cop.unwrap());
        let tol = 1e-12 * f.weight * (1.0 / pm.fy + 0.1 / pm.m.abs());
        assert!(
            (a - b).abs() <= tol * b.abs(),
            "after {}: f64 {a} vs 128-bit {b}",
            pf.after
        );
    }
    // The reference confirms the finding itself: > 10 m ahead 1 µs after touchdown.
    assert!(m.touchdowns[0].probes[0].cop.unwrap() > 10.0);
}

#[test]
fn the_ground_never_pulls_in_the_default_walk_but_does_when_walking_fast() {
    let r = report("");
    assert!(r.pulling().is_empty());
    for f in &r.feet {
        // Up to rounding at the instant of touchdown (exact load 0): 1e-9 of m g.
        assert!(
            f.min_fy.value >= -1e-9 * r.weight,
            "{}: {:?}",
            f.phase,
            f.min_fy
        );
    }
    let (foot, e) = r.max_friction().unwrap();
    // The largest friction need is in steady single support, well below 1.
    assert!(
        e.value > 0.3 && e.value < 0.6 && foot.phase.starts_with("SS"),
        "{e:?}"
    );
    // Three times faster: the stance foot would have to be pulled down in every steady step.
    let fast = report("[gait]\nv0 = 1.5\n");
    let pulling: Vec<&str> = fast.pulling().iter().map(|f| f.phase.as_str()).collect();
    assert_eq!(pulling, ["SS1", "SS2", "SS3", "SS4"]);
    assert!(fast.pulling().iter().all(|f| f.min_fy.value < -500.0));
}

/// With a foot of 0.22 m (heel 0.06, toe 0.16), the CoP leaves it ahead of the toe for the
/// first ~23 ms after every touchdown; the excursion ends where the CoP crosses the toe.
#[test]
fn excursions_off_the_foot_are_located_and_timed() {
    let text = "[foot]\nheel = 0.06\ntoe = 0.16\n";
    let r = report(text);
    let (_, plan) = plan_of(text);
    let ahead: Vec<_> = r
        .excursions
        .iter()
        .filter(|e| e.side == Side::AheadOfToe && e.phase.starts_with("DS"))
        .collect();
    assert_eq!(ahead.len(), 5);
    for e in &ahead {
        let p = plan
            .timeline
            .phases
            .iter()
            .position(|ph| ph.name() == e.phase)
            .unwrap();
        let start = f64::from_rational(&plan.timeline.phases[p].start);
        // It starts at touchdown (at the first loaded instant, 1 µs later)...
        assert!(e.start - start <= 1e-6 + 1e-12, "{e:?}");
        // ... and lasts 15–30 ms (measured: 22.96 ms).
        assert!(e.duration() > 0.015 && e.duration() < 0.03, "{e:?}");
        assert!(e.extreme.value > 10.0);
        // The end is the crossing of the toe, to the bisection's resolution.
        let local = e.end - start;
        let cop = |l: f64| {
            let [_, fy, m] = reaction(&plan, p, e.leg, l);
            m / fy
        };
        assert!(
            cop(local - 1e-5) > 0.16 && cop(local + 1e-5) < 0.16,
            "{e:?}"
        );
        // |dCoP/dt| ≈ 10 m/s there and the bisection stops at 1e-7 s: 1e-5 m suffices.
        assert!((cop(local) - 0.16).abs() < 1e-5, "{}", cop(local));
        // The touchdown table says the same.
        let td = r.touchdowns.iter().find(|t| t.phase == e.phase).unwrap();
        let behind_toe = td
            .within
            .iter()
            .find(|(n, _)| n.contains("toe"))
            .unwrap()
            .1
            .unwrap();
        assert!((behind_toe - local).abs() < 1e-6, "{behind_toe} vs {local}");
    }
    // The heel is left in single support too (the CoP reaches 0.13 m behind the ankle).
    assert!(r
        .excursions
        .iter()
        .any(|e| e.side == Side::BehindHeel && e.phase == "SS1"));
    // A foot longer than every CoP excursion: none.
    let big = report("[foot]\nheel = 1\ntoe = 100\n");
    assert!(big.excursions.is_empty());
    // Only the toe given: only excursions ahead of it.
    let toe_only = report("[foot]\ntoe = 0.16\n");
    assert!(!toe_only.excursions.is_empty());
    assert!(toe_only
        .excursions
        .iter()
        .all(|e| e.side == Side::AheadOfToe));
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_impactless"))
}

#[test]
fn feasibility_report_and_summary_section_on_the_command_line() {
    let o = bin().args(["walk", "--feasibility"]).output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for heading in [
        "# Feasibility of the ground reactions",
        "## Per phase and loaded foot",
        "## Touchdown: the new standing foot",
        "| DS1 | R | standing |",
        "| DS1 | L | managed |",
        "F_y >= 0 on every loaded foot",
    ] {
        assert!(text.contains(heading), "missing `{heading}`:\n{text}");
    }
    assert!(!text.contains("outside the foot"), "no foot given");
    let o = bin().args(["walk", "--summary"]).output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("## Feasibility (ground reactions)")
            && text.contains("| SS5 | R | standing |"),
        "{text}"
    );
    let o = bin()
        .args(["walk", "--summary", "--feasibility"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// The instants evaluated are bounded in advance (a resource limit): the bound holds for the
/// default walk, and a walk of 40 000 phases is refused before anything is computed.
#[test]
fn feasibility_work_is_bounded_before_computing() {
    let c = Config::default();
    let checks = impactless::validation::validate(&c, 5_000_000).unwrap();
    let r = report("");
    let phases = c.gait.phase_count();
    let bound = impactless::analysis::feasibility::instant_bound(checks.rows, phases);
    assert!(r.instants as u64 <= bound, "{} > {bound}", r.instants);
    // Not a loose bound either: the zoom windows and probes are most of the instants.
    assert!(bound < 2 * r.instants as u64, "{bound} vs {}", r.instants);
    let o = bin()
        .args(["walk", "--steps", "20000", "--dt", "1", "--feasibility"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(
        err.contains("feasibility diagnostics would evaluate about") && err.contains("--max-rows"),
        "{err}"
    );
}

#[test]
fn feet_carry_a_wrench_exactly_when_some_cop_on_each_sole_gives_it() {
    // spec/05 §5.2: Σ M ∈ [−heel, toe] · Σ F_y. One foot: its CoP on the sole's edge is carried,
    // 1 mm beyond is not (both sides of each edge).
    let foot = FootExtent {
        heel: Some(0.05),
        toe: Some(0.15),
    };
    assert!(foot.carries(&[(100.0, 15.0)]));
    assert!(!foot.carries(&[(100.0, 15.1)]));
    assert!(foot.carries(&[(100.0, -5.0)]));
    assert!(!foot.carries(&[(100.0, -5.1)]));
    // Two feet each with its own CoP off its sole (0.2 m, −0.1 m) share a moment both soles can
    // carry (Σ M = 10 of Σ F_y = 100): the moments could be shared otherwise.
    assert!(foot.carries(&[(50.0, 10.0), (50.0, -5.0)]));
    // A foot that would have to pull is never carried.
    assert!(!foot.carries(&[(-1.0, 0.0), (101.0, 0.0)]));
}

#[test]
fn each_excursion_has_its_cause() {
    use impactless::analysis::feasibility::Cause;
    use impactless::force_program::ForceProgramKind;
    let foot = FootExtent {
        heel: Some(0.05),
        toe: Some(0.15),
    };
    let dt = Rational::from((1, 100));
    for kind in ForceProgramKind::ALL {
        let mut c = Config::default();
        c.gait.force.kind = kind;
        let plan = WalkPlan::<f64>::new(&c.model, &c.gait).unwrap();
        let r = feasibility(&plan, &dt, foot).unwrap();
        for e in &r.excursions {
            let ds = e.phase.starts_with("DS");
            assert!(e.forced >= 0.0 && e.forced <= e.duration(), "{e:?}");
            match e.cause {
                // Single support: one foot, its CoP is the ZMP: all of it is forced.
                Cause::Motion => assert!(!ds && e.forced == e.duration(), "{e:?}"),
                Cause::LiftoffZmp => assert!(ds && e.role == Role::Standing, "{e:?}"),
                Cause::ForceProgram => assert!(ds && e.forced == 0.0, "{e:?}"),
            }
        }
        let ds: Vec<_> = r
            .excursions
            .iter()
            .filter(|e| e.phase.starts_with("DS"))
            .collect();
        match kind {
            ForceProgramKind::Paper => {
                // Eq. (19): the touchdown spike ahead of the toe is the program's...
                assert!(ds
                    .iter()
                    .any(|e| e.cause == Cause::ForceProgram && e.side == Side::AheadOfToe));
            }
            ForceProgramKind::ZmpBlend => {
                // ...the blend leaves only excursions that run to lift-off, each with a forced
                // part (the ZMP is 5.38 cm behind the landing ankle there) shorter than itself.
                assert!(!ds.is_empty());
                for e in &ds {
                    assert_eq!(e.cause, Cause::LiftoffZmp, "{e:?}");
                    assert!(e.forced > 0.0 && e.forced < e.duration(), "{e:?}");
                }
            }
        }
    }
}
