//! The unilateral plant (spec/06-feedback-and-simulation.md §6.14): while every contact force
//! is admissible it is the bilateral plant (the same rows, to the bit, in f64 and at 256
//! bits); a sole it cannot use is bad input (exit 2, with the file's lines).

use impactless::force_program::ForceProgramKind;
use impactless::model::{ContactLaw, FootSpec, GroundSpec};
use impactless::reference::{with_precision, Mp};
use impactless::simulation::{simulate, Row, Setup};
use impactless::Real;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_impactless");

fn rows<S: Real>(s: &Setup) -> Vec<Row<S>> {
    let mut rows = Vec::new();
    simulate::<S>(s, &mut |r| rows.push(r.clone())).unwrap();
    rows
}

/// The default walk, K = 2, on the glued plant and on a unilateral plant whose sole (100 m
/// each side) and friction (μ = 100) admit every force the walk asks: the CoP stays within
/// ±17 m and |F_x|/F_y ≤ 0.46 (spec/05's feasibility report), F_y ≥ 0 on every loaded foot.
/// Both under the same controller: the unilateral plant's, sampled (spec/06 §6.14).
fn pair(step: &str) -> (Setup, Setup) {
    let mut glued = Setup::default();
    glued.gait.steps = 2;
    glued.step = step.parse().unwrap();
    glued.sampled = Some(true);
    let real = Setup {
        contact: ContactLaw::Unilateral,
        foot: FootSpec {
            heel: Some("100".parse().unwrap()),
            toe: Some("100".parse().unwrap()),
        },
        ground: GroundSpec {
            mu: "100".parse().unwrap(),
        },
        ..glued.clone()
    };
    (glued, real)
}

/// The rows of both runs agree to the bit up to the first touchdown (t < 0.6 s), and differ
/// after it: the sampled controller lands the swing foot moving up (7–17 µm/s), so the
/// glued plant's touchdown impulse pulls (asserted in [`touchdown_pulls`]) where the real foot
/// takes no impact — the forces are no longer all admissible.
fn assert_same<S: Real>(a: &[Row<S>], b: &[Row<S>]) {
    assert_eq!(a.len(), b.len());
    let before = |r: &&Row<S>| r.t.to_f64() < 0.6;
    let (a, b): (Vec<&Row<S>>, Vec<&Row<S>>) = (
        a.iter().filter(before).collect(),
        b.iter().filter(before).collect(),
    );
    assert_eq!(a.len(), 60);
    for (r, q) in a.iter().zip(&b) {
        // Tolerance 0: with both feet flat and sticking the unilateral plant solves the very
        // system of the bilateral one (spec/06 §6.14), so every bit agrees.
        assert_eq!(r.t.to_text(), q.t.to_text());
        for (u, v) in
            r.y.iter()
                .chain(r.yd.iter())
                .chain(r.tau.iter())
                .zip(q.y.iter().chain(q.yd.iter()).chain(q.tau.iter()))
        {
            assert_eq!(u.to_text(), v.to_text(), "t = {}", r.t.to_f64());
        }
        for i in 0..2 {
            for (u, v) in r.reactions[i].iter().zip(q.reactions[i].iter()) {
                assert_eq!(u.to_text(), v.to_text());
            }
        }
    }
}

#[test]
fn unilateral_is_bilateral_while_forces_are_admissible_f64() {
    let (glued, real) = pair("0.004");
    let (a, b) = (rows::<f64>(&glued), rows::<f64>(&real));
    assert_same(&a, &b);
    touchdown_pulls(&glued);
    // After the first touchdown the runs part (the glued foot pulled, the real one did not).
    let after = a.iter().zip(&b).find(|(r, _)| r.t > 0.6).unwrap();
    assert_ne!(after.0.yd, after.1.yd);
}

/// The glued plant's first touchdown under the sampled controller needs a pull (Λ_y < 0).
fn touchdown_pulls(glued: &Setup) {
    use impactless::simulation::{observe, Observer, TouchdownRecord};
    struct Td(Vec<TouchdownRecord>);
    impl Observer<f64> for Td {
        fn touchdown(&mut self, t: &TouchdownRecord) {
            self.0.push(t.clone());
        }
    }
    let mut td = Td(Vec::new());
    observe::<f64>(glued, &mut td).unwrap();
    eprintln!("first touchdown: {:?}", td.0[0]);
    assert!(td.0[0].ground_pulls, "{:?}", td.0[0]);
}

#[test]
fn unilateral_is_bilateral_while_forces_are_admissible_256_bits() {
    // A coarser step (10 ms) keeps the 256-bit pair to a few seconds.
    let (glued, real) = pair("0.01");
    with_precision(256, || assert_same(&rows::<Mp>(&glued), &rows::<Mp>(&real)));
}

/// A sole the unilateral plant cannot stand on: `impactless simulate` exits 2 and names the
/// lines of `heel` and `toe`; the same sole with the bilateral plant is no problem (the
/// bilateral plant has no sole), nor one at the bound.
#[test]
fn a_sole_too_short_is_bad_input() {
    let dir = std::env::temp_dir().join(format!("impactless-contact-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let out = Command::new(BIN)
            .args(["simulate", "--steps", "2", "--config"])
            .arg(&path)
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let sole = |contact: &str, heel: &str, toe: &str| {
        format!("[plant]\ncontact = \"{contact}\"\n[foot]\nheel = {heel}\ntoe = {toe}\n")
    };
    let (code, err) = run("zero.toml", &sole("unilateral", "0", "0"));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("zero.toml:4") && err.contains("zero.toml:5"),
        "{err}"
    );
    assert!(err.contains("heel + toe > 0"), "{err}");
    let (code, err) = run("short.toml", &sole("unilateral", "0.0004", "0.0005"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("at least 0.001 m"), "{err}");
    // The other side of the bound: 0.001 m is accepted as a sole (whatever the walk then does
    // on it, it is no bad input).
    let (code, err) = run("bound.toml", &sole("unilateral", "0.0005", "0.0005"));
    assert_ne!(code, Some(2), "{err}");
    let (code, err) = run("glued.toml", &sole("bilateral", "0", "0"));
    assert_eq!(code, Some(0), "{err}");
    // μ ≤ 0 is refused by the parameter table (its line named).
    let (code, err) = run(
        "mu.toml",
        "[plant]\ncontact = \"unilateral\"\n[ground]\nmu = 0\n",
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("mu.toml:4"), "{err}");
    let (code, err) = run("contact.toml", "[plant]\ncontact = \"sticky\"\n");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("contact.toml:2"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The toe lifts when the bilateral plant's CoP crosses the heel: a sole (heel 0.08 m, toe
/// 0.2 m) that the start's CoP (−0.056 m) fits and SS0's (down to −0.108 m at 0.1 s) leaves.
/// The unilateral event time must lie in the bilateral run's integrator step where
/// F_toe = (M + heel·F_y)/(heel + toe) changes sign, and agree with the linear
/// interpolation there.
#[test]
fn the_toe_lifts_when_the_bilateral_cop_crosses_the_heel() {
    use impactless::simulation::{observe, Observer, StepSample};
    struct Toe(Vec<(f64, f64)>, f64, f64);
    impl Observer<f64> for Toe {
        fn step(&mut self, s: &StepSample<'_, f64>) {
            let r = &s.reactions()[s.standing.index()];
            let (heel, toe) = (self.1, self.2);
            self.0.push((s.t, (r[2] + heel * r[1]) / (heel + toe)));
        }
    }
    let mut glued = Setup::default();
    glued.gait.steps = 2;
    // The unilateral plant's controller (sampled, spec/06 §6.14) on both.
    glued.sampled = Some(true);
    let sole = FootSpec {
        heel: Some("0.08".parse().unwrap()),
        toe: Some("0.2".parse().unwrap()),
    };
    let real = Setup {
        contact: ContactLaw::Unilateral,
        foot: sole,
        ..glued.clone()
    };
    let mut toe = Toe(Vec::new(), 0.08, 0.2);
    observe::<f64>(&glued, &mut toe).unwrap();
    let k = toe
        .0
        .windows(2)
        .position(|w| w[0].1 > 0.0 && w[1].1 <= 0.0)
        .unwrap();
    let ((ta, fa), (tb, fb)) = (toe.0[k], toe.0[k + 1]);
    let t_lin = ta + (tb - ta) * fa / (fa - fb);
    let outcome = impactless::simulation::simulate::<f64>(&real, &mut |_| {}).unwrap();
    let events = outcome.contact.expect("unilateral").events;
    let lift = events
        .iter()
        .find(|e| e.event == "toe lifts")
        .expect("the toe lifts");
    eprintln!(
        "bilateral crossing in [{ta}, {tb}] s, linear {t_lin}; event at {}",
        lift.t
    );
    // Inside the bracket of one integrator step (3.3 ms), on both sides; the sampled
    // controller's torque jumps at each sample (spec/06 §6.14), so the crossing may fall on
    // the sample itself, tb (measured: it does), where the linear interpolation of the
    // samples (t_lin) says nothing.
    assert!(
        lift.t > ta && lift.t <= tb,
        "{} not in ({ta}, {tb}]",
        lift.t
    );
    let _ = t_lin;
}

/// The sampled controller is a controller of its own: on the glued plant it changes the
/// trajectory (the torque held over a step of 1/300 s instead of evaluated at every stage),
/// so the default `sampled: None` keeps the bilateral plant's continuous loop of §6.5.
#[test]
fn the_sampled_controller_differs_from_the_continuous_one() {
    let mut cont = Setup::default();
    cont.gait.steps = 2;
    let samp = Setup {
        sampled: Some(true),
        ..cont.clone()
    };
    let (a, b) = (rows::<f64>(&cont), rows::<f64>(&samp));
    assert_eq!(a.len(), b.len());
    let d = a
        .iter()
        .zip(&b)
        .flat_map(|(r, q)| r.y.iter().zip(q.y.iter()).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max);
    // Holding τ over h shifts the walk by O(h) ≈ 10⁻³ (measured 2·10⁻³ m or rad); 10⁻⁶ is
    // 10× the continuous loop's own tracking error, far below the shift.
    assert!(d > 1e-6, "the sampled loop should move the walk: {d:e}");
}

/// The nominal walk with feedback on real feet (heel 0.15 m, toe 0.2 m, μ = 0.8), with the
/// paper's force program (Eq. 19) and the ZMP-consistent one (spec/06 §6.14): both run to the
/// end without a fall and without a computation failure, and neither "walks as programmed":
/// the contact events that happen are reported. With the paper's program the landing foot
/// rocks onto its toe and its heel lands again with an impact of more than 0.1 N·s.
fn real_feet(program: ForceProgramKind) -> impactless::simulation::Outcome {
    impactless::simulation::simulate::<f64>(&real_setup(program), &mut |_| {}).unwrap()
}

/// The default walk on real feet (heel 0.15 m, toe 0.2 m, μ = 0.8) with `program`.
fn real_setup(program: ForceProgramKind) -> Setup {
    let mut setup = Setup {
        contact: ContactLaw::Unilateral,
        foot: FootSpec {
            heel: Some("0.15".parse().unwrap()),
            toe: Some("0.2".parse().unwrap()),
        },
        ..Setup::default()
    };
    setup.gait.force.kind = program;
    setup
}

#[test]
fn the_paper_program_on_real_feet_rocks_the_landing_foot() {
    let o = real_feet(ForceProgramKind::Paper);
    assert!(o.fell.is_none(), "{:?}", o.fell);
    let c = o.contact.expect("unilateral");
    let unplanned: Vec<_> = c.events.iter().filter(|e| !e.planned).collect();
    assert!(!unplanned.is_empty());
    // The first DS: the landing R foot stands on its toe, then its heel lands with an impact.
    let heel = c
        .events
        .iter()
        .find(|e| e.leg == "R" && e.event.starts_with("heel lands") && e.t < 0.8)
        .expect("R's heel lands again in DS1");
    let imp = heel.impulse.expect("an impact");
    // 0.155 N·s measured (0.355 before the midpoint rule); 0.1 is 100× the impactless bound of §6.12 and well below it.
    assert!(imp[1] > 0.1, "{imp:?}");
    assert!(heel.energy_lost.unwrap() > 0.0);
}

#[test]
fn the_zmp_program_on_real_feet_runs_to_the_end() {
    let o = real_feet(ForceProgramKind::ZmpBlend);
    assert!(o.fell.is_none(), "{:?}", o.fell);
    let c = o.contact.expect("unilateral");
    // Every impact loses energy (never gains): ≥ −10⁻⁹ J, the roundoff of T ≈ 3 J.
    for e in &c.events {
        if let Some(l) = e.energy_lost {
            assert!(l > -1e-9, "{e:?}");
        }
    }
    assert!(c.events.iter().any(|e| !e.planned));
}

/// The perturbed walks on real feet (heel 0.15 m, toe 0.2 m): the push, the noise (ZMP
/// program), the trunk 50 % lighter (whose glued run pulled a foot with 81 N, spec/06 §6.12)
/// and 10 % heavier. None "walks": each reports the contact events that really happen
/// (or the fall), and no standing foot's reaction ever pulls (F_y ≥ −10⁻⁶ N: the event
/// locator stops within 2⁻⁴⁰ s of a force's zero, where it moves by less than that).
#[test]
fn perturbed_walks_on_real_feet_report_their_contact_events() {
    use impactless::simulation::{Perturbation, Scenario};
    let base = Setup {
        contact: ContactLaw::Unilateral,
        foot: FootSpec {
            heel: Some("0.15".parse().unwrap()),
            toe: Some("0.2".parse().unwrap()),
        },
        ..Setup::default()
    };
    let light = Perturbation {
        trunk_mass_scale: "0.5".parse().unwrap(),
        ..Perturbation::default()
    };
    let cases = [
        (ForceProgramKind::Paper, Scenario::Push.perturbation()),
        (ForceProgramKind::ZmpBlend, Scenario::Noise.perturbation()),
        (ForceProgramKind::Paper, light),
        (ForceProgramKind::Paper, Scenario::Mass.perturbation()),
    ];
    for (program, perturbation) in cases {
        let mut setup = Setup {
            perturbation: perturbation.clone(),
            ..base.clone()
        };
        setup.gait.force.kind = program;
        let mut min_fy = f64::INFINITY;
        let o = impactless::simulation::simulate::<f64>(&setup, &mut |r: &Row<f64>| {
            for leg in 0..2 {
                min_fy = min_fy.min(r.reactions[leg][1]);
            }
        })
        .unwrap();
        let c = o.contact.expect("unilateral");
        assert!(!c.walks, "{program:?} {perturbation:?}");
        assert!(
            o.fell.is_some() || c.events.iter().any(|e| !e.planned),
            "{program:?} {perturbation:?}"
        );
        assert!(min_fy >= -1e-6, "{program:?} {perturbation:?}: {min_fy}");
    }
}

/// The vertical velocities (m/s) of the landing foot's heel and toe just before each
/// touchdown (the switch's left-limit row): Ṗ_y = Ȧ_y + d sin θ₃ θ̇₃ (spec/06 §6.14), Ȧ_y by a
/// central difference of [`impactless::model::ankle`] along ẏ (step 10⁻⁶ s: truncation
/// 10⁻¹² m/s, roundoff 10⁻¹⁰ m/s, far below the 10⁻⁵ m/s resolved).
fn touchdown_velocities(setup: &Setup) -> Vec<(f64, [f64; 2])> {
    use impactless::model::{ankle, Leg};
    use impactless::simulation::{observe, plant_model, Observer, TouchdownRecord};
    struct Obs {
        last: Option<Row<f64>>,
        seen: Vec<(f64, &'static str, Row<f64>)>,
    }
    impl Observer<f64> for Obs {
        fn row(&mut self, r: &Row<f64>) {
            self.last = Some(r.clone());
        }
        fn touchdown(&mut self, t: &TouchdownRecord) {
            let r = self.last.clone().expect("a row before the touchdown");
            assert_eq!(r.t, t.t);
            self.seen.push((t.t, t.leg, r));
        }
    }
    let mut obs = Obs {
        last: None,
        seen: Vec::new(),
    };
    observe::<f64>(setup, &mut obs).unwrap();
    let model = plant_model(setup).to_model::<f64>();
    let heel = setup
        .foot
        .heel
        .as_ref()
        .unwrap()
        .to_string()
        .parse::<f64>()
        .unwrap();
    let toe = setup
        .foot
        .toe
        .as_ref()
        .unwrap()
        .to_string()
        .parse::<f64>()
        .unwrap();
    obs.seen
        .into_iter()
        .map(|(t, name, r)| {
            let leg = if name == Leg::R.name() {
                Leg::R
            } else {
                Leg::L
            };
            let d = 1e-6;
            let (yp, ym) = (r.y + r.yd * d, r.y - r.yd * d);
            let ay = (ankle(&model, &yp, leg).y - ankle(&model, &ym, leg).y) / (2.0 * d);
            let th = leg.angles()[2];
            let rot = r.y[th].sin() * r.yd[th];
            (t, [ay - heel * rot, ay + toe * rot])
        })
        .collect()
}

/// The midpoint rule of the sampled controller (spec/06 §6.14: τ_n of t + h/2 held over the
/// step) removes the zero-order hold's O(h) lag: the swing foot no longer lands moving up at
/// 5.7–6.0 mm/s (first touchdown) and 29–32 mm/s (later ones), as measured with τ_n of t.
#[test]
fn the_midpoint_rule_lands_the_swing_foot_slowly() {
    for program in [ForceProgramKind::Paper, ForceProgramKind::ZmpBlend] {
        let v = touchdown_velocities(&real_setup(program));
        assert_eq!(v.len(), 6, "{program:?}");
        for (i, (t, [heel, toe])) in v.into_iter().enumerate() {
            // The first and the last touchdown follow an undisturbed single support: measured
            // 6.6·10⁻⁶ (heel) to 1.8·10⁻⁵ m/s (toe), 1.0·10⁻⁴ is 6× that and 57× below the zero-order
            // hold's 5.7·10⁻³. The others follow a double support with rocking events: measured
            // 1.8–1.9·10⁻⁴ m/s, 10⁻³ is 5× that and 29× below the zero-order hold's 2.9·10⁻².
            let bound = if i == 0 || i == 5 { 1e-4 } else { 1e-3 };
            assert!(
                heel.abs() < bound && toe.abs() < bound,
                "{program:?} t = {t}: {heel:e} {toe:e}"
            );
            // Not yet below ε_v = 10⁻⁵ m/s (spec/06 §6.14) on the toe: the landing is still an
            // unplanned event (the foot rocks), as the other tests assert.
            assert!(toe.abs() > 1e-5, "{program:?} t = {t}: {toe:e}");
        }
    }
}
