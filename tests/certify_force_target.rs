//! The force loop's target `[feedback] force_target` (spec/06-feedback-and-simulation.md §6.16):
//! the whole-body wrench from the rigid modes is the plant's own (the sum of its reactions); the
//! `wrench` target is the program's λ_bn on the nominal state and moves off it with the state;
//! the finding that the landing foot's load at touchdown is the sampled hold's wrench error, not
//! the commanded motion's; what the target changes on real feet; bad input.

use impactless::feedback::{
    force_target, program_errors, tables, target_acceleration, whole_body_wrench_at, ForceTarget,
};
use impactless::force_program::ForceProgramKind;
use impactless::model::{ankle, ContactLaw, FootSpec, Reaction};
use impactless::program::PhaseKind;
use impactless::reference::{with_precision, Mp};
use impactless::simulation::{simulate, Outcome, Row, Setup};
use impactless::walk::WalkPlan;
use impactless::Real;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_impactless");

fn zmp_setup() -> Setup {
    let mut s = Setup::default();
    s.gait.force.kind = ForceProgramKind::ZmpBlend;
    s
}

fn norm<S: Real>(a: &Reaction<S>) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.to_f64().abs()))
}

/// On the nominal state (y_n, ẏ_n: φ* = φ̇* = 0, so ÿ* = ÿ_n) the wrench target is the program's
/// λ_bn: the rigid-mode wrench of §6.16 and Eq. (6)'s solve (§3.13's W) are two routes to the
/// same W. Off the nominal state (y_n + 10⁻³, ẏ_n − 10⁻²) it moves (by 0.024 N or more).
fn target_is_the_program_on_the_nominal<S: Real>(tol: f64) {
    let s = zmp_setup();
    let plan = WalkPlan::<S>::new(&s.model, &s.gait).unwrap();
    let mut spec = s.gains.clone();
    spec.force_target = ForceTarget::Wrench;
    let gains = spec.to_gains::<S>();
    let mut checked = 0;
    for (p, phase) in plan.timeline.phases.iter().enumerate() {
        if phase.kind != PhaseKind::Double {
            continue;
        }
        for k in [1, 3, 5, 7] {
            let t = plan.programs[p].duration.clone() * S::from_int(k) / S::from_int(8);
            let tab = tables(&plan, p, &t).unwrap();
            let (y, yd) = (&tab.motion.y, &tab.motion.yd);
            let target = force_target(&plan, &tab, &gains, y, yd).unwrap();
            let d = norm(&(target - tab.lambda_bn.clone()));
            assert!(d < tol * norm(&tab.lambda_bn), "phase {p} k {k}: {d:e}");
            let (dy, dyd) = (
                S::from_int(1) / S::from_int(1000),
                S::from_int(1) / S::from_int(100),
            );
            let y2 = y.map(|v| v + dy.clone());
            let yd2 = yd.map(|v| v - dyd.clone());
            let moved = force_target(&plan, &tab, &gains, &y2, &yd2).unwrap();
            let d = norm(&(moved - tab.lambda_bn.clone()));
            // Measured ≥ 0.024 N; 10⁻³ N is 10⁴ above the roundoff bound of the first check.
            assert!(d > 1e-3, "phase {p} k {k}: {d:e}");
            // `program` never moves.
            let same = force_target(&plan, &tab, &s.gains.to_gains::<S>(), &y2, &yd2).unwrap();
            assert_eq!(norm(&(same - tab.lambda_bn.clone())), 0.0);
            checked += 1;
        }
    }
    assert_eq!(checked, 4 * 5);
}

#[test]
fn the_wrench_target_is_the_program_on_the_nominal_state_f64() {
    // κ₁(M)·ε·(a few hundred operations) ≈ 10⁻¹¹ relative; the measured gap is ≈ 10⁻¹⁴.
    target_is_the_program_on_the_nominal::<f64>(1e-10);
}

#[test]
fn the_wrench_target_is_the_program_on_the_nominal_state_256_bits() {
    // The same operations at 256 bits (ε ≈ 10⁻⁷⁷): 10⁻⁶⁰ is 10¹⁵ above their roundoff.
    with_precision(256, || target_is_the_program_on_the_nominal::<Mp>(1e-60));
}

/// W_b(y, ẏ, ÿ) of §6.16 from a row's own state and acceleration equals the plant's reactions
/// summed and moved to the managed ankle (T of spec/03 §3.13 built here from the ankles'
/// kinematics): the plant solves the constrained equations with its own rows, so this is an
/// independent check of the rigid-mode formula (every DS row of the glued nominal walk).
#[test]
fn the_rigid_mode_wrench_is_the_sum_of_the_plant_reactions() {
    let s = zmp_setup();
    let plan = WalkPlan::<f64>::new(&s.model, &s.gait).unwrap();
    let mut rows: Vec<Row<f64>> = Vec::new();
    simulate::<f64>(&s, &mut |r| rows.push(r.clone())).unwrap();
    let mut n = 0;
    for r in rows
        .iter()
        .filter(|r| plan.timeline.phases[r.phase].kind == PhaseKind::Double)
    {
        let (c, b) = (r.standing, r.standing.other());
        let w = whole_body_wrench_at(&plan.model, (&r.y, &r.yd, &r.ydd), b);
        let (xb, xc) = (ankle(&plan.model, &r.y, b).x, ankle(&plan.model, &r.y, c).x);
        let (lc, lb) = (&r.reactions[c.index()], &r.reactions[b.index()]);
        let sum = [
            lc[0] + lb[0],
            lc[1] + lb[1],
            lb[2] + lc[2] + (xc - xb) * lc[1],
        ];
        for i in 0..3 {
            // |W| ≈ 300 N and 40 N·m; M ÿ − h and the saddle-point solve each lose κ·ε ≈ 10⁻¹²
            // relative: 10⁻⁸ is 10⁴ above that and 10⁷ below the effects measured below.
            assert!(
                (w[i] - sum[i]).abs() < 1e-8,
                "t {} i {i}: {} {}",
                r.t,
                w[i],
                sum[i]
            );
        }
        n += 1;
    }
    assert!(n > 50, "{n} DS rows");
}

/// The finding of §6.16: at the first instant of the first double support (t = 0.6 s, its right
/// limit) the commanded motion's wrench W* (Eq. 10's ÿ* at the measured state) is the nominal one
/// to 0.01 N, while the plant's wrench under the sampled controller differs from it by more than
/// 0.1 N (the hold: τ_n of the step's midpoint, held) — the difference the landing foot, which
/// carries nothing there, is left with. Under the continuous controller it is below 10⁻³ N.
#[test]
fn at_touchdown_the_landing_load_is_the_sampled_holds_wrench_error() {
    let gap = |sampled: bool| -> (f64, f64) {
        let mut s = zmp_setup();
        s.sampled = Some(sampled);
        s.gait.steps = 2;
        let plan = WalkPlan::<f64>::new(&s.model, &s.gait).unwrap();
        let gains = s.gains.to_gains::<f64>();
        let mut rows: Vec<Row<f64>> = Vec::new();
        simulate::<f64>(&s, &mut |r| rows.push(r.clone())).unwrap();
        let r = rows
            .iter()
            .find(|r| plan.timeline.phases[r.phase].kind == PhaseKind::Double)
            .expect("a DS row");
        assert_eq!(r.t, 0.6);
        let start = plan.timeline.phases[r.phase].start.to_f64();
        let tab = tables(&plan, r.phase, &(r.t - start)).unwrap();
        let (phi, dphi) = program_errors(&plan, &tab, &r.y, &r.yd);
        let ydd = target_acceleration(&plan.model, &tab, &gains, (&r.y, &r.yd), (&phi, &dphi));
        let b = r.standing.other();
        let w_star = whole_body_wrench_at(&plan.model, (&r.y, &r.yd, &ydd.unwrap()), b);
        let w_act = whole_body_wrench_at(&plan.model, (&r.y, &r.yd, &r.ydd), b);
        let m = &tab.motion;
        let w_n = whole_body_wrench_at(&plan.model, (&m.y, &m.yd, &m.ydd), b);
        (norm(&(w_star - w_n)), norm(&(w_act - w_star)))
    };
    let (commanded, held) = gap(true);
    // Measured: 1.0·10⁻³ N and 0.42 N.
    assert!(commanded < 0.01, "{commanded:e}");
    assert!(held > 0.1, "{held:e}");
    let (commanded, continuous) = gap(false);
    // Measured: 1.1·10⁻⁵ and 4.9·10⁻⁷ N.
    assert!(
        commanded < 0.01 && continuous < 1e-3,
        "{commanded:e} {continuous:e}"
    );
}

fn real_feet(target: ForceTarget, scenario: &str) -> Outcome {
    let mut s = Setup {
        contact: ContactLaw::Unilateral,
        foot: FootSpec {
            heel: Some("0.15".parse().unwrap()),
            toe: Some("0.2".parse().unwrap()),
        },
        ..zmp_setup()
    };
    s.perturbation = impactless::simulation::Scenario::parse(scenario)
        .unwrap()
        .perturbation();
    s.gains.force_target = target;
    simulate::<f64>(&s, &mut |_| {}).unwrap()
}

/// On real feet (heel 0.15, toe 0.2 m, μ = 0.8, zmp-blend) the pushed walk falls with the
/// program's target (support lost at 1.823 s) and does not with the wrench target: the push
/// changes the motion the loop commands, and the wrench target shares that change between the
/// feet instead of leaving it to the foot the program unloads.
#[test]
fn the_wrench_target_keeps_the_pushed_walk_on_its_feet() {
    let fell = real_feet(ForceTarget::Program, "push").fell;
    assert!(fell.is_some(), "the program's target should fall");
    let o = real_feet(ForceTarget::Wrench, "push");
    assert!(o.fell.is_none(), "{:?}", o.fell);
    // Not "walks": the landing foot still rocks (the hold's error at zero load).
    assert!(o.contact.unwrap().events.iter().any(|e| !e.planned));
}

/// The nominal walk on the same feet: with either target the landing foot's heel lifts at the
/// first instant of the first double support (t = 0.6 s), unplanned.
#[test]
fn with_either_target_the_landing_heel_lifts_at_touchdown() {
    for target in ForceTarget::ALL {
        let c = real_feet(target, "nominal").contact.unwrap();
        let first = c
            .events
            .iter()
            .find(|e| !e.planned)
            .expect("an unplanned event");
        assert_eq!((first.t, first.leg), (0.6, "R"), "{target:?}");
        assert_eq!(first.event, "heel lifts", "{target:?}");
    }
}

fn run(name: &str, text: &str) -> (i32, String) {
    let dir = std::env::temp_dir().join(format!("impactless-force-target-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let out = Command::new(BIN)
        .current_dir(&dir)
        .args(["simulate", "--steps", "2", "--config", name])
        .output()
        .unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    (
        out.status.code().unwrap(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// `force_target = "wrench"` needs the ZMP blend: with the paper's program a clear error naming
/// both keys' lines (exit 2); with the blend it runs; a misspelling is refused.
#[test]
fn the_wrench_target_needs_the_zmp_blend() {
    let (code, err) = run("paper.toml", "[feedback]\nforce_target = \"wrench\"\n");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("paper.toml:2") && err.contains("zmp-blend"),
        "{err}"
    );
    let (code, err) = run(
        "blend.toml",
        "[gait]\nforce_program = \"zmp-blend\"\n[feedback]\nforce_target = \"wrench\"\n",
    );
    assert_eq!(code, 0, "{err}");
    let (code, err) = run("typo.toml", "[feedback]\nforce_target = \"wrenches\"\n");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("typo.toml:2"), "{err}");
}

/// The landing foot's CoP on the ground during every double support, read from the `simulate
/// --out` CSV at every row where it carries more than 1 mN: the point of y = 0 where the ankle
/// wrench [F_x, F_y, M] has no moment, x − A_x = (M − A_y F_x)/F_y, with the ankle height
/// A_y = y_H − l1 cos θ1 − l2 cos θ2 (Table 1: l1 = 0.3, l2 = 0.35 m) from the row's own
/// columns. `(min, max)` over the walk, m ahead of the ankle.
fn landing_cops(config: &str) -> (f64, f64) {
    let dir = std::env::temp_dir().join(format!("impactless-cop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("c.toml"), config).unwrap();
    let out = Command::new(BIN)
        .current_dir(&dir)
        .args(["simulate", "--config", "c.toml", "--out", "walk.csv"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("walk.csv")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (phase, leg) = (col("phase"), col("standing_leg"));
    let (mut lo, mut hi, mut n) = (f64::INFINITY, f64::NEG_INFINITY, 0);
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        if !f[phase].starts_with("DS") {
            continue;
        }
        let v = |name: String| -> f64 { f[col(&name)].parse().unwrap() };
        let l = f[leg];
        let (fx, fy, m) = (
            v(format!("F_{l}x")),
            v(format!("F_{l}y")),
            v(format!("M_{l}")),
        );
        let a_y = v("y_H".into())
            - 0.3 * v(format!("th_{l}1")).cos()
            - 0.35 * v(format!("th_{l}2")).cos();
        if fy > 1e-3 {
            let cop = (m - a_y * fx) / fy;
            lo = lo.min(cop);
            hi = hi.max(cop);
            n += 1;
        }
    }
    assert!(n > 50, "{n} loaded DS rows");
    (lo, hi)
}

/// On real feet (heel 0.15, toe 0.2 m) the landing foot's CoP stays on its sole in every double
/// support, with either target (the unilateral plant's modes admit nothing else); the same
/// config on the glued plant with the paper's program (Eq. 19) puts it far ahead of the toe.
#[test]
fn the_landing_cop_stays_on_the_sole_in_double_support() {
    let feet = "[foot]\nheel = 0.15\ntoe = 0.2\n";
    for target in ["program", "wrench"] {
        let (lo, hi) = landing_cops(&format!(
            "[plant]\ncontact = \"unilateral\"\n{feet}[gait]\nforce_program = \"zmp-blend\"\n\
             [feedback]\nforce_target = \"{target}\"\n"
        ));
        // ε_g = 10⁻⁶ m, the contact's gap tolerance (spec/06 §6.14: a closed point may sit that
        // far off where its rows put it); measured: at most 3.4·10⁻⁷ m past the toe.
        assert!(
            lo >= -0.15 - 1e-6 && hi <= 0.2 + 1e-6,
            "{target}: {lo} … {hi}"
        );
    }
    let (_, hi) = landing_cops(&format!("[plant]\ncontact = \"bilateral\"\n{feet}"));
    // Measured 0.52 m at the rows (1.7 m between them): 0.3 m is well past the 0.2 m toe.
    assert!(hi > 0.3, "the glued paper program: {hi}");
}
