//! Certification of the plant, the integrator and the closed loop
//! (spec/06-feedback-and-simulation.md §6.7–§6.12):
//!
//! * RK4 convergence order measured by halving the step, for the plant alone and for the whole
//!   closed loop (switches, touchdowns and all);
//! * τ = 0 with one foot fixed conserves the mechanical energy to the integrator's accuracy;
//! * an f64 run against the same run at 256 bits: the difference is roundoff, orders of
//!   magnitude below the truncation error;
//! * the scenarios of issue 10: the nominal scenario reproduces the nominal walk, the offset
//!   decays within two steps with impulses below the bound of §6.12, feedforward alone does
//!   measurably worse, and the feedforward-only walk without perturbation diverges.

use impactless::feedback::{GainSpec, Measurement};
use impactless::model::{Coords, Leg, ModelSpec, Torques};
use impactless::program::GaitSpec;
use impactless::reference::{with_precision, Mp};
use impactless::simulation::integrator::{rk4_step, OdeState};
use impactless::simulation::plant::{forward_dynamics, mechanical_energy, Support};
use impactless::simulation::{
    observe, simulate, Fall, Liftoff, Observer, Outcome, Row, Scenario, Setup, StepSample,
    TouchdownRecord, WalkEnd,
};
use impactless::walk::WalkPlan;
use impactless::Real;

#[derive(Clone)]
struct Xs<S: Real> {
    y: Coords<S>,
    yd: Coords<S>,
}

impl<S: Real> OdeState<S> for Xs<S> {
    fn add_scaled(&self, k: &S, d: &Self) -> Self {
        Xs {
            y: self.y.clone() + d.y.clone() * k.clone(),
            yd: self.yd.clone() + d.yd.clone() * k.clone(),
        }
    }
}

/// The plant alone from the start pose, L foot fixed, constant τ, `n` RK4 steps of `h`.
/// Returns the final state and the largest |E − E(0)| on the way.
fn plant_run(tau: &Torques<f64>, h: f64, n: usize) -> (Xs<f64>, f64) {
    let plan = WalkPlan::<f64>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
    let model = &plan.model;
    let st = plan.state(0, &0.0).unwrap();
    let support = Support::single(Leg::L, plan.programs[0].ankles[1]);
    let zero = Coords::<f64>::zeros();
    let f = |x: &Xs<f64>| -> Result<Xs<f64>, ()> {
        let r = forward_dynamics(model, &support, &x.y, &x.yd, &zero, &20.0).map_err(|_| ())?;
        Ok(Xs {
            y: x.yd,
            yd: r.at(tau).0,
        })
    };
    let mut x = Xs {
        y: st.motion.y,
        yd: st.motion.yd,
    };
    let e0 = mechanical_energy(model, &x.y, &x.yd);
    let mut drift = 0.0f64;
    for _ in 0..n {
        let k1 = f(&x).unwrap();
        x = rk4_step(&x, &h, &k1, |_, xs| f(xs)).unwrap();
        drift = drift.max((mechanical_energy(model, &x.y, &x.yd) - e0).abs());
    }
    (x, drift)
}

fn diff(a: &Xs<f64>, b: &Xs<f64>) -> f64 {
    (a.y - b.y).amax().max((a.yd - b.yd).amax())
}

#[test]
fn plant_rk4_converges_with_order_four() {
    // τ = 0 over 0.2 s: the biped collapses about the fixed L foot, a smooth motion.
    let tau = Torques::<f64>::zeros();
    let runs: Vec<Xs<f64>> = [10usize, 20, 40, 80]
        .iter()
        .map(|&n| plant_run(&tau, 0.2 / n as f64, n).0)
        .collect();
    let d: Vec<f64> = runs.windows(2).map(|w| diff(&w[0], &w[1])).collect();
    let orders: Vec<f64> = d.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("plant: successive differences {d:?}, orders {orders:.3?}");
    // RK4 on a smooth ODE: order 4; ±0.4 leaves room for the pre-asymptotic first halving.
    for p in orders {
        assert!((3.6..4.4).contains(&p), "order {p}");
    }
}

#[test]
fn zero_torque_conserves_energy_to_integrator_accuracy() {
    let tau = Torques::<f64>::zeros();
    let (_, d1) = plant_run(&tau, 0.005, 40);
    let (_, d2) = plant_run(&tau, 0.0025, 80);
    let (x, _) = plant_run(&tau, 0.0025, 80);
    let plan = WalkPlan::<f64>::new(&ModelSpec::default(), &GaitSpec::default()).unwrap();
    let kinetic = mechanical_energy(&plan.model, &x.y, &x.yd)
        - impactless::simulation::plant::potential_energy(&plan.model, &x.y);
    eprintln!("τ = 0, 0.2 s: |ΔE| ≤ {d1:.3e} J (h = 5 ms), {d2:.3e} J (h = 2.5 ms); kinetic energy at the end {kinetic:.3} J");
    // Not conserved by construction (RK4 is not symplectic) but by accuracy: the drift falls
    // like h⁴ (ratio 16; > 8 allows for the pre-asymptotic range) ...
    assert!(d1 / d2 > 8.0, "energy drift ratio {}", d1 / d2);
    // ... and is a tiny fraction of the energy exchanged (kinetic energy gained by falling).
    assert!(d2 < 1e-6 * kinetic, "drift {d2} J vs kinetic {kinetic} J");
    // The motion is not trivial: the biped falls with several joules of kinetic energy.
    assert!(kinetic > 1.0);
}

fn setup(sc: Scenario, feedback: bool) -> Setup {
    Setup {
        perturbation: sc.perturbation(),
        feedback,
        ..Setup::default()
    }
}

fn run<S: Real>(s: &Setup) -> (Outcome, Vec<Row<S>>) {
    let mut rows = Vec::new();
    let o = simulate::<S>(s, &mut |r| rows.push(r.clone())).unwrap();
    (o, rows)
}

fn two_steps(mut s: Setup) -> Setup {
    s.gait.steps = 2;
    s
}

fn max_row_diff<A: Real, B: Real>(a: &[Row<A>], b: &[Row<B>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(r, q)| {
            r.y.iter()
                .zip(q.y.iter())
                .chain(r.yd.iter().zip(q.yd.iter()))
                .map(|(u, v)| (u.to_f64() - v.to_f64()).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

#[test]
fn closed_loop_converges_with_order_four() {
    // The offset scenario, K = 2 (SS0, DS1, SS1): feedback, a switch, two touchdowns.
    let mut rows = Vec::new();
    for h in ["0.01", "0.005", "0.0025"] {
        let mut s = two_steps(setup(Scenario::Offset, true));
        s.step = h.parse().unwrap();
        rows.push(run::<f64>(&s).1);
    }
    let d1 = max_row_diff(&rows[0], &rows[1]);
    let d2 = max_row_diff(&rows[1], &rows[2]);
    let p = (d1 / d2).log2();
    eprintln!("closed loop: differences {d1:.3e}, {d2:.3e}: order {p:.3}");
    assert!((3.5..4.5).contains(&p), "order {p}");
}

#[test]
fn f64_and_256_bits_differ_by_roundoff_only() {
    let mut s = two_steps(setup(Scenario::Offset, true));
    s.step = "0.005".parse().unwrap();
    let (_, f) = run::<f64>(&s);
    let (_, m) = with_precision(256, || run::<Mp>(&s));
    let mut s2 = s.clone();
    s2.step = "0.0025".parse().unwrap();
    let (_, f2) = run::<f64>(&s2);
    let roundoff = max_row_diff(&f, &m);
    let truncation = max_row_diff(&f, &f2);
    eprintln!("f64 vs 256 bits (h = 5 ms): {roundoff:.3e}; h vs h/2 (f64): {truncation:.3e}");
    // The same arithmetic sequence in two precisions: ~1e3 ε (hundreds of steps, κ ~ 1e4 solves)
    // — and far below the truncation error, so the f64 run is as good as its step allows.
    assert!(roundoff < 1e-11, "roundoff {roundoff:e}");
    assert!(roundoff < 1e-3 * truncation);
}

#[test]
fn nominal_scenario_with_feedback_reproduces_the_nominal_walk() {
    let (o, rows) = run::<f64>(&setup(Scenario::Nominal, true));
    eprintln!(
        "nominal with feedback: max |y − y_n| {:.3e}, max impulse {:.3e} N·s, drift {:.3e}",
        o.max_y_error, o.max_impulse, o.drift_position
    );
    // The criterion, 1e-6 m or rad (measured 2.0e-7 at the default h = 1/300 s).
    assert!(o.max_y_error < 1e-6);
    assert!(o.fell.is_none());
    // The walk's row convention: 351 rows for the default walk, t = i·dt or a switch.
    assert_eq!(rows.len(), 351);
    let max_dev = rows
        .iter()
        .map(|r| (r.y - r.y_nominal).amax())
        .fold(0.0, f64::max);
    assert!(max_dev <= o.max_y_error);
    // Touchdowns with feedback on the nominal walk: truncation-level, 1e-6 N·s.
    assert!(o.max_impulse < 1e-5, "impulse {}", o.max_impulse);
}

/// The bound on a touchdown impulse (spec/06 §6.12): 1e-3 N·s changes the speed of the
/// 30.9 kg biped by 3e-5 m/s, 6e-5 of v0 = 0.5 m/s.
const IMPULSE_BOUND: f64 = 1e-3;

#[test]
fn offset_error_decays_within_two_steps_and_stays_impactless() {
    let (o, _) = run::<f64>(&setup(Scenario::Offset, true));
    let decay = o.decay_time.expect("the error settles");
    eprintln!(
        "offset, feedback: peak |φ*| {:.3e} at t = {} s, below 1 % after {decay} s; max impulse {:.3e} N·s; min F_y {:.2} N",
        o.phi_peak, o.phi_peak_t, o.max_impulse, o.min_fy
    );
    assert!(o.fell.is_none());
    // The initial error is the peak (2° of trunk = 0.0349 rad).
    assert!(o.phi_peak_t == 0.0 && (o.phi_peak - 2f64.to_radians()).abs() < 1e-12);
    // Two steps end with DS2 at 1.3 s.
    assert!(o.phi_peak_t + decay <= 1.3, "decay {decay} s");
    for s in &o.steps {
        let td = s.touchdown.as_ref().unwrap();
        assert!(
            td.impulse[0].abs().max(td.impulse[1].abs()) < IMPULSE_BOUND,
            "{td:?}"
        );
    }
    // Without feedback the same offset is measurably worse: a fall, or impulses 100× larger.
    let (ff, _) = run::<f64>(&setup(Scenario::Offset, false));
    eprintln!(
        "offset, feedforward only: fell {:?}, max impulse {:.3e} N·s",
        ff.fell, ff.max_impulse
    );
    assert!(ff.fell.is_some() || ff.max_impulse > 100.0 * o.max_impulse);
    assert!(ff.max_impulse > 100.0 * o.max_impulse);
}

#[test]
fn delayed_force_measurement_is_stable_too() {
    let mut s = setup(Scenario::Offset, true);
    s.gains = GainSpec::default().with_measurement(Measurement::Delayed);
    let (o, _) = run::<f64>(&s);
    let (exact, _) = run::<f64>(&setup(Scenario::Offset, true));
    let dl = |o: &Outcome| {
        o.steps
            .iter()
            .filter_map(|s| s.max_delta_lambda)
            .fold(0.0, f64::max)
    };
    eprintln!(
        "offset, delayed λ_b: decay {:?} s, max |Δλ_b| {:.3e} (exact loop {:.3e}), max impulse {:.3e}",
        o.decay_time,
        dl(&o),
        dl(&exact),
        o.max_impulse
    );
    assert!(o.fell.is_none());
    assert!(o.decay_time.unwrap() <= 1.3);
    assert!(o.max_impulse < IMPULSE_BOUND);
}

#[test]
fn every_scenario_stays_up_on_glued_feet_with_feedback() {
    for sc in Scenario::ALL {
        let (o, _) = run::<f64>(&setup(sc, true));
        eprintln!(
            "{}: fell {:?}, max impulse {:.3e}, min F_y {:.2}, max friction {:.3}, end {:?}",
            sc.name(),
            o.fell,
            o.max_impulse,
            o.min_fy,
            o.max_friction,
            o.end
        );
        assert!(o.fell.is_none(), "{}", sc.name());
    }
}

#[test]
fn feedforward_alone_diverges_even_without_perturbation() {
    // Reported, not hidden (issue 10, item 6): τ_n alone on the exact plant leaves the program
    // by the integrator's truncation and grows: the walk is open-loop unstable.
    let (o, _) = run::<f64>(&setup(Scenario::Nominal, false));
    eprintln!(
        "nominal, feedforward only: fell {:?}, max |y − y_n| {:.3e}",
        o.fell, o.max_y_error
    );
    assert!(o.fell.is_some() || o.max_y_error > 1e-2);
    // The first step is still close to the program: the divergence is growth, not a bug.
    let first = o.steps[0].max_y_error.expect("the first step is measured");
    assert!(first < 1e-4, "{first}");
}

#[test]
fn invalid_gains_and_perturbations_are_refused_with_one_line_each() {
    let mut s = Setup::default();
    s.gains.k_f = "-1".parse().unwrap();
    s.perturbation.trunk_mass_scale = "0".parse().unwrap();
    s.perturbation.noise_y = "-1e-3".parse().unwrap();
    let e = simulate::<f64>(&s, &mut |_| ()).unwrap_err().to_string();
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 3, "{e}");
    assert!(lines[0].contains("K_f = -1: must be > -1"), "{e}");
    assert!(lines[1].contains("trunk_mass_scale = 0"), "{e}");
    // The parameter table's rule (config/table.rs), the one home of the ranges.
    assert!(
        lines[2].contains("noise_y = -1e-3: a noise standard deviation must not be negative"),
        "{e}"
    );
    // The delayed loop needs |K_f| < 1; ω h ≤ 1 bounds the gains by the step.
    let mut s = Setup::default();
    s.gains = s.gains.with_measurement(Measurement::Delayed);
    s.gains.k_f = "1".parse().unwrap();
    assert!(simulate::<f64>(&s, &mut |_| ())
        .unwrap_err()
        .to_string()
        .contains("|K_f| < 1"));
    let mut s = Setup::default();
    s.gains.omega = "301".parse().unwrap();
    assert!(simulate::<f64>(&s, &mut |_| ())
        .unwrap_err()
        .to_string()
        .contains("omega·h ≤ 1"));
    // Boundary: ω h* = 1 exactly is accepted (h* = 1/300 s, the step taken with the bound
    // 0.004 s and dt = 0.01 s; ω = 300), decided in rationals.
    let mut s = two_steps(Setup::default());
    s.gains.omega = "300".parse().unwrap();
    assert!(impactless::simulation::validate_setup(&s).is_ok());
    // The largest step taken (spec/06 §6.8): 1/300 s on the default grid; with dt = 4 ms each
    // interval is one step of 4 ms.
    use impactless::program::Timeline;
    use impactless::simulation::validate::largest_step;
    let q = |s: &Setup| largest_step(s, &Timeline::new(&s.gait));
    assert_eq!(q(&Setup::default()), rug::Rational::from((1, 300)));
    let mut s = Setup {
        dt: "0.004".parse().unwrap(),
        ..Setup::default()
    };
    assert_eq!(q(&s), rug::Rational::from((1, 250)));
    // Against every interval enumerated (the walk's breakpoints: switches, t = i·dt, push
    // edges), on grids that do not divide the switches: dt = 7 ms has [1.596, 1.6], 4 ms long.
    let brute = |s: &Setup| {
        let tl = Timeline::new(&s.gait);
        let dt = s.dt.rational().clone();
        let h = s.step.rational().clone();
        let mut marks: Vec<rug::Rational> = tl.phases.iter().map(|p| p.start.clone()).collect();
        marks.push(tl.end());
        let mut k = rug::Integer::from(1);
        while rug::Rational::from(&dt * &k) < tl.end() {
            marks.push(rug::Rational::from(&dt * &k));
            k += 1;
        }
        if let Some(on) = &s.perturbation.push_start {
            marks.push(on.rational().clone());
            marks.push(rug::Rational::from(
                on.rational() + s.perturbation.push_duration.rational(),
            ));
        }
        marks.sort();
        marks.dedup();
        marks
            .windows(2)
            .map(|w| {
                let len = rug::Rational::from(&w[1] - &w[0]);
                let n = rug::Integer::from(rug::Rational::from(&len / &h).ceil_ref());
                len / n
            })
            .max()
            .unwrap()
    };
    for (dt, push) in [
        ("0.007", None),
        ("0.0123", None),
        ("0.01", Some("1.234")),
        ("0.003", Some("0.05")),
    ] {
        let mut s = Setup {
            dt: dt.parse().unwrap(),
            ..Setup::default()
        };
        if let Some(on) = push {
            s.perturbation.push_force = "50".parse().unwrap();
            s.perturbation.push_start = Some(on.parse().unwrap());
            s.perturbation.push_duration = "0.1".parse().unwrap();
        }
        assert_eq!(q(&s), brute(&s), "dt = {dt}, push at {push:?}");
    }
    s.dt = "0.007".parse().unwrap();
    assert_eq!(q(&s), rug::Rational::from((1, 250)));
    assert!(Scenario::parse("walk")
        .unwrap_err()
        .to_string()
        .contains("unknown scenario `walk`"));
}

fn bin() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_impactless"))
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("impactless-sim-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn simulate_command_writes_summary_and_csv_and_reads_the_config_sections() {
    let dir = scratch("ok");
    let cfg = dir.join("sim.toml");
    // A user's own scenario and gains, from the file.
    std::fs::write(
        &cfg,
        "[feedback]\nforce_delay = 1\n[perturbation]\nhip_offset = -0.005\n",
    )
    .unwrap();
    let csv = dir.join("sim.csv");
    let o = bin()
        .args(["simulate", "--steps", "2", "--json", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&csv)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["scenario"], "[perturbation]");
    assert_eq!(json["measurement"], "delayed");
    assert_eq!(json["steps"].as_array().unwrap().len(), 2);
    assert!(json["fell"].is_null());
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t,phase,standing_leg,x_H,"));
    assert!(header.ends_with(
        ",phi_star,dlam_Fx,dlam_Fy,dlam_M,dtau_R1,dtau_R2,dtau_R3,dtau_L1,dtau_L2,dtau_L3"
    ));
    // K = 2: 1.4 s, 141 grid instants, 2 switches → 143 rows; the first has x_H = −0.005.
    assert_eq!(lines.clone().count(), 143);
    assert!(lines.next().unwrap().starts_with("0,SS0,L,-0.005,0.55,"));
    // The named scenario replaces the file's perturbation; Markdown by default.
    let o = bin()
        .args([
            "simulate",
            "--steps",
            "2",
            "--scenario",
            "offset",
            "--no-feedback",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let md = String::from_utf8(o.stdout).unwrap();
    assert!(
        md.starts_with("# impactless simulate: scenario `offset`"),
        "{md}"
    );
    assert!(md.contains("feedback: off (τ_n only)"), "{md}");
}

#[test]
fn simulate_command_refuses_bad_input_with_exit_2_and_no_file() {
    let dir = scratch("bad");
    let csv = dir.join("never.csv");
    for (args, says) in [
        (vec!["--scenario", "walk"], "unknown scenario `walk`"),
        (vec!["--step", "0"], "--step 0 s must be in (0, 0.05]"),
        (vec!["--step", "0.000000001"], "over the limit of"),
    ] {
        let o = bin()
            .arg("simulate")
            .args(&args)
            .arg("--out")
            .arg(&csv)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(o.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with("impactless: error: ") && err.contains(says),
            "{err}"
        );
        assert!(o.stdout.is_empty() && !csv.exists());
    }
    let cfg = dir.join("bad.toml");
    std::fs::write(
        &cfg,
        "[feedback]\nforce_delay = 2\n[perturbation]\ntrunk_mass_scale = -1\n",
    )
    .unwrap();
    let o = bin()
        .args(["simulate", "--config"])
        .arg(&cfg)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.contains("trunk_mass_scale = -1"), "{err}");
}

#[test]
fn inputs_switching_at_a_phase_switch_are_right_continuous_rows_one_sided() {
    // spec/06 §6.8: inputs are right-continuous (the push acts on [start, end)); at a switch
    // the left-limit row (and the lift-off record) takes the inputs' left limits, the
    // right-limit row their values at the instant. The default push ends exactly at the
    // 1.8 s lift-off (end of DS3); a push starting there is the other side.
    let push = |start: &str, duration: &str| {
        let mut s = Setup::default();
        s.perturbation.push_force = "50".parse().unwrap();
        s.perturbation.push_start = Some(start.parse().unwrap());
        s.perturbation.push_duration = duration.parse().unwrap();
        run::<f64>(&s)
    };
    let at = |rows: &[Row<f64>]| -> (Row<f64>, Row<f64>) {
        let i = rows
            .iter()
            .position(|r| r.t == 1.8)
            .expect("a row at 1.8 s");
        assert_eq!(rows[i + 1].t, 1.8);
        (rows[i].clone(), rows[i + 1].clone())
    };
    let same =
        |a: &Row<f64>, b: &Row<f64>| a.ydd == b.ydd && a.tau == b.tau && a.reactions == b.reactions;
    // Ending at the switch: the left limit is pushed — as a push running past the switch
    // (same inputs before 1.8 s, same history) — and the right limit is not.
    let (ends_o, ends) = push("1.7", "0.1");
    let (runs_on_o, runs_on) = push("1.7", "0.2");
    let (ends_l, ends_r) = at(&ends);
    let (on_l, on_r) = at(&runs_on);
    assert!(
        same(&ends_l, &on_l),
        "left limit of a push ending at the switch"
    );
    assert_eq!(ends_r.y, on_r.y);
    assert!(!same(&ends_r, &on_r), "right limit: the push is off");
    let lift = |o: &Outcome| {
        o.steps[2]
            .liftoff
            .as_ref()
            .expect("lift-off at 1.8 s")
            .reaction
    };
    assert_eq!(
        lift(&ends_o),
        lift(&runs_on_o),
        "the lift-off record is the left limit"
    );
    // Starting at the switch: the left limit is not pushed (as no push at all), the right is.
    let (nominal_o, nominal) = run::<f64>(&Setup::default());
    let (starts_o, starts) = push("1.8", "0.1");
    let (nom_l, nom_r) = at(&nominal);
    let (st_l, st_r) = at(&starts);
    assert!(
        same(&st_l, &nom_l),
        "left limit of a push starting at the switch"
    );
    assert_eq!(st_r.y, nom_r.y);
    assert!(!same(&st_r, &nom_r), "right limit: the push is on");
    assert_eq!(lift(&starts_o), lift(&nominal_o));
}

#[test]
fn the_estimated_work_of_a_precision_is_bounded_on_both_sides() {
    use impactless::simulation::validate_run;
    // spec/06 §6.8: the default walk takes 1020 steps; at 4096 bits 1020·6367 = 6.5e6 f64
    // steps (accepted), at 8192 bits 1020·18 900 = 1.9e7 (over 1e7: refused).
    let s = Setup::default();
    assert!(validate_run(&s, None).is_ok());
    assert!(validate_run(&s, Some(4096)).is_ok());
    let e = validate_run(&s, Some(8192)).unwrap_err().to_string();
    assert!(
        e.contains("precision 8192") && e.contains("over the limit"),
        "{e}"
    );
    // Fewer steps fit more bits.
    assert!(validate_run(&two_steps(Setup::default()), Some(8192)).is_ok());
}

#[test]
fn a_touchdown_out_of_reach_names_the_leg_once() {
    // The nominal walk without feedback falls at its 2.6 s touchdown (README "Closed loop"):
    // the reason names the leg once (issue 25 item 27: "touchdown of leg R: leg R: …").
    let (o, _) = run::<f64>(&setup(Scenario::Nominal, false));
    let reason = &o.fell.expect("falls").reason;
    assert!(
        reason.starts_with("touchdown: leg R: hip–ankle distance"),
        "{reason}"
    );
    assert_eq!(reason.matches("leg R").count(), 1, "{reason}");
}

/// Counts what a run tells its observer.
#[derive(Default)]
struct Told {
    rows: Vec<f64>,
    steps: Vec<f64>,
    touchdowns: Vec<f64>,
    liftoffs: Vec<f64>,
    falls: Vec<f64>,
    ends: usize,
}

impl Observer<f64> for Told {
    fn row(&mut self, row: &Row<f64>) {
        self.rows.push(row.t);
    }
    fn step(&mut self, sample: &StepSample<'_, f64>) {
        self.steps.push(sample.t);
    }
    fn touchdown(&mut self, td: &TouchdownRecord) {
        self.touchdowns.push(td.t);
    }
    fn liftoff(&mut self, lo: &Liftoff) {
        self.liftoffs.push(lo.t);
    }
    fn fall(&mut self, fall: &Fall) {
        self.falls.push(fall.t);
    }
    fn end(&mut self, _: &WalkEnd<'_, f64>) {
        self.ends += 1;
    }
}

/// The observer is told every row (the rows `simulate` hands its closure), every integrator
/// step, and each touchdown, lift-off, fall and end once, in time order: what the summary
/// records, event for event.
#[test]
fn an_observer_is_told_every_row_and_every_event_once() {
    let sorted = |v: &[f64]| v.windows(2).all(|w| w[0] <= w[1]);
    for (scenario, feedback) in [(Scenario::Offset, true), (Scenario::Nominal, false)] {
        let s = setup(scenario, feedback);
        let mut told = Told::default();
        let o = observe::<f64>(&s, &mut told).unwrap();
        let (o2, rows) = run::<f64>(&s);
        assert_eq!(o, o2, "the same run");
        assert_eq!(told.rows, rows.iter().map(|r| r.t).collect::<Vec<_>>());
        let of = |f: fn(&impactless::simulation::StepSummary) -> Option<f64>| {
            o.steps.iter().filter_map(f).collect::<Vec<f64>>()
        };
        assert_eq!(told.touchdowns, of(|s| s.touchdown.as_ref().map(|t| t.t)));
        assert_eq!(told.liftoffs, of(|s| s.liftoff.as_ref().map(|l| l.t)));
        assert_eq!(told.falls, o.fell.iter().map(|f| f.t).collect::<Vec<_>>());
        assert_eq!(told.ends, usize::from(o.fell.is_none()));
        assert!(sorted(&told.rows) && sorted(&told.steps) && sorted(&told.touchdowns));
        // An integrator step between consecutive rows at least (h ≤ 4 ms < dt = 10 ms).
        assert!(told.steps.len() > told.rows.len());
        if feedback {
            // The default walk: K = 6 steps, a touchdown after each, a lift-off in each DS.
            assert_eq!((told.touchdowns.len(), told.liftoffs.len()), (6, 5));
        } else {
            // Feedforward alone falls at a touchdown (README "Closed loop").
            assert_eq!(told.falls.len(), 1);
        }
    }
}

/// The scenario table's run carries the |φ*| of its own rows (one run per scenario: the
/// certificate's table and figure read the same run).
#[test]
fn a_scenario_run_carries_the_trace_of_its_rows() {
    use impactless::simulation::output::scenario_run;
    let s = Setup::default();
    let run_of = scenario_run(
        &s.model,
        &s.gait,
        &s.gains,
        &s.ground,
        Scenario::Offset,
        true,
    )
    .unwrap();
    let (o, rows) = run::<f64>(&setup(Scenario::Offset, true));
    assert_eq!(run_of.outcome, o);
    let phi: Vec<(f64, f64)> = rows.iter().map(|r| (r.t, r.phi_star)).collect();
    assert_eq!(run_of.phi_trace, phi);
}

/// A glued foot holds any load, so "did not fall" on the bilateral plant is no walk when the
/// ground pulled or friction exceeded μ (spec/06 §6.12). Both sides of each bound: the
/// nominal run's smallest F_y is just above 0 (+2.5e-7 N) and the offset run's just below
/// (−0.0039 N); its largest friction ratio 0.461 lies between μ = 0.45 and μ = 0.47.
#[test]
fn glued_feet_that_pull_do_not_walk() {
    use impactless::simulation::summary::write_markdown;
    let verdict = |o: &Outcome| {
        let mut text = Vec::new();
        write_markdown(&mut text, "t", o).unwrap();
        String::from_utf8(text).unwrap()
    };
    let (nominal, _) = run::<f64>(&setup(Scenario::Nominal, true));
    let g = nominal.glued_feet.as_ref().unwrap();
    assert!(
        nominal.min_fy > 0.0 && !g.pulled && !g.beyond_friction,
        "{g:?}"
    );
    assert!(verdict(&nominal).contains("did not fall on glued feet; the ground never pulled"));
    for (sc, pull) in [(Scenario::Offset, -1e-3), (Scenario::Push, -1e-2)] {
        let (o, _) = run::<f64>(&setup(sc, true));
        let g = o.glued_feet.as_ref().unwrap();
        assert!(
            o.fell.is_none() && g.pulled && o.min_fy < pull,
            "{}: {}",
            sc.name(),
            o.min_fy
        );
        let text = verdict(&o);
        assert!(
            text.contains("does not walk on real ground: the ground pulled a foot"),
            "{text}"
        );
        assert!(!text.contains("walks:"));
    }
    for (mu, beyond) in [("0.45", true), ("0.47", false)] {
        let mut s = setup(Scenario::Nominal, true);
        s.ground.mu = mu.parse().unwrap();
        let (o, _) = run::<f64>(&s);
        let g = o.glued_feet.as_ref().unwrap();
        assert_eq!(
            g.beyond_friction, beyond,
            "mu {mu}: ratio {}",
            o.max_friction
        );
        assert_eq!(
            verdict(&o).contains("a foot needed a friction ratio"),
            beyond
        );
    }
}
