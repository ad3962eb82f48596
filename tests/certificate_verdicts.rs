//! Every certificate property is shown failing on a walk made to fail it, and passing just
//! inside its tolerance (issue 18): the verdict column of `impactless report` can say
//! FAILED, for the right property. And the certificate's parameter lines are the ones its
//! fingerprint is of, with the values of the input it was given.
//!
//! The walks "made to fail" are the short certified walk (K = 2, dt = 0.05 s) with one
//! quantity of one row moved by a known amount; the properties are then measured by the
//! certificate's own code on the moved rows. Independent references: the SHA-256 of the
//! printed lines computed here, and the values written in the config file.

use impactless::analysis::drift::{drift_of_walk, DriftReport};
use impactless::app::input::{walk_input, InputOptions};
use impactless::certify::certificate::ForceLaw;
use impactless::certify::properties::properties;
use impactless::certify::Property;
use impactless::config::WalkInput;
use impactless::progress::Quiet;
use impactless::walk::{nominal_walk, Sample, WalkPlan};
use sha2::{Digest, Sha256};

fn short() -> InputOptions {
    InputOptions {
        steps: Some(2),
        dt: Some("0.05".parse().unwrap()),
        ..InputOptions::default()
    }
}

struct Walk {
    input: WalkInput,
    plan: WalkPlan<f64>,
    samples: Vec<Sample<f64>>,
}

fn walk() -> Walk {
    let input = walk_input(&short()).unwrap();
    let (plan, samples) =
        nominal_walk::<f64>(&input.model, &input.gait, input.dt.rational()).unwrap();
    Walk {
        input,
        plan,
        samples,
    }
}

fn drift(w: &Walk) -> DriftReport {
    drift_of_walk(&w.input, &w.plan, &w.samples, 256, &Quiet)
        .unwrap()
        .0
}

fn measure(w: &Walk, samples: &[Sample<f64>], drift: &DriftReport) -> Vec<Property> {
    properties(&w.input, &w.plan, samples, drift, ForceLaw::Derived).unwrap()
}

fn named<'a>(props: &'a [Property], start: &str) -> &'a Property {
    let found: Vec<&Property> = props.iter().filter(|p| p.name.starts_with(start)).collect();
    assert_eq!(found.len(), 1, "{start}: {} properties", found.len());
    found[0]
}

/// A mid-phase row of the first single support (not at a switch, not at t = 0).
fn mid_row(w: &Walk) -> usize {
    let r = w
        .samples
        .iter()
        .position(|s| s.phase == 0 && s.t > 0.3)
        .unwrap();
    assert!(w.samples[r - 1].t != w.samples[r].t && w.samples[r + 1].t != w.samples[r].t);
    r
}

/// The second row of the first switch (same t, the next phase).
fn switch_row(w: &Walk) -> usize {
    (1..w.samples.len())
        .find(|&i| w.samples[i - 1].t == w.samples[i].t)
        .unwrap()
}

/// Every property of the unmoved walk passes, so a FAILED below is the move's.
#[test]
fn the_unmoved_walk_passes_every_property() {
    let w = walk();
    let props = measure(&w, &w.samples, &drift(&w));
    for p in &props {
        assert!(p.pass, "{}: {:e} > {:e}", p.name, p.measured, p.tolerance);
    }
    assert!(props.len() >= 10, "{} properties", props.len());
}

#[test]
fn d_c_c_c_transpose_fails_when_c_is_not_the_jacobian_of_the_standing_leg() {
    let w = walk();
    let d = drift(&w);
    let r = mid_row(&w);
    let standing = w.plan.standing(w.samples[r].phase);
    let mut moved = w.samples.clone();
    // One entry of the standing leg's constraint rows (the leg's three rows of C), moved by
    // 1e-9: D_c C_cᵀ then has an entry of the size of D_c's times 1e-9, far above 4 ε.
    let first = impactless::program::ROWS_A + 3 * standing.index();
    moved[r].state.motion.c[(first, 2)] += 1e-9;
    let p = measure(&w, &moved, &d);
    let dc = named(&p, "D_c C_cᵀ = 0");
    assert!(!dc.pass, "{:e}", dc.measured);
    assert!(dc.at.contains(&format!("{}", w.samples[r].t)), "{}", dc.at);
}

#[test]
fn the_equation_of_motion_fails_when_a_torque_is_off() {
    let w = walk();
    let d = drift(&w);
    let r = mid_row(&w);
    let mut moved = w.samples.clone();
    // τ_R2 moved by 1e-8 of itself: a residual of ~1e-8 of the largest term, against ε κ₁.
    moved[r].state.tau[1] *= 1.0 + 1e-8;
    let p = measure(&w, &moved, &d);
    let eom = named(&p, "Eqs. (6), (9) satisfy");
    assert!(!eom.pass, "{:e} ≤ {:e}", eom.measured, eom.tolerance);
    // The other rows' properties are untouched by it.
    assert!(named(&p, "D_c C_cᵀ = 0").pass);
}

/// Moves one value of one row by `amount`, measures, returns the named property.
fn moved_by(
    w: &Walk,
    d: &DriftReport,
    name: &str,
    edit: &dyn Fn(&mut [Sample<f64>], f64),
    amount: f64,
) -> Property {
    let mut moved = w.samples.clone();
    edit(&mut moved, amount);
    named(&measure(w, &moved, d), name).clone()
}

/// The amounts just outside and just inside a tolerance: a measure that grows by the move
/// (relative measure `m0` unmoved, tolerance `tol`) fails at 2 tol and passes at m0 + half
/// the room left.
fn both_sides(
    w: &Walk,
    d: &DriftReport,
    name: &str,
    scale: f64,
    edit: &dyn Fn(&mut [Sample<f64>], f64),
) {
    let clean = named(&measure(w, &w.samples, d), name).clone();
    let (m0, tol) = (clean.measured, clean.tolerance);
    assert!(m0 < tol && tol > 0.0, "{name}: {m0:e} {tol:e}");
    let out = moved_by(w, d, name, edit, 2.0 * tol * scale);
    assert!(
        !out.pass,
        "{name}: moved by 2 tol, measured {:e}",
        out.measured
    );
    // Measured relative to `scale`, the move adds at most its own size to m0: half the room
    // left keeps it inside.
    let inside = moved_by(w, d, name, edit, 0.5 * (tol - m0) * scale);
    assert!(
        inside.pass,
        "{name}: moved by half the room, measured {:e} > {tol:e}",
        inside.measured
    );
}

#[test]
fn continuity_at_a_switch_fails_just_above_its_bound_and_passes_below() {
    let w = walk();
    let d = drift(&w);
    let i = switch_row(&w);
    // τ_L2's peak over the walk: continuity is relative to each column's peak.
    let peak = w
        .samples
        .iter()
        .map(|s| s.state.tau[4].abs())
        .fold(0.0, f64::max);
    both_sides(
        &w,
        &d,
        "continuity of τ, λ, ÿ",
        peak,
        &|s: &mut [Sample<f64>], a| s[i].state.tau[4] += a,
    );
}

#[test]
fn the_static_check_fails_with_a_horizontal_force_at_rest() {
    let w = walk();
    let d = drift(&w);
    let standing = w.plan.standing(0).index();
    let weight = w.plan.model.mass * w.plan.model.g;
    both_sides(
        &w,
        &d,
        "static check at t = 0",
        weight,
        &|s: &mut [Sample<f64>], a| s[0].state.reactions[standing][0] += a,
    );
}

#[test]
fn an_unloaded_lift_off_is_exact_and_any_load_fails_it() {
    let w = walk();
    let d = drift(&w);
    // The last row of the first double support: the managed leg lifts off there.
    let ds = w.plan.timeline.phases[1].clone();
    let managed = ds.managed().unwrap().index();
    let r = w.samples.iter().rposition(|s| s.phase == 1).unwrap();
    let clean = named(
        &measure(&w, &w.samples, &d),
        "managed leg's reaction exactly 0",
    )
    .clone();
    assert!(clean.pass && clean.measured == 0.0);
    // The smallest load there is: one subnormal newton.
    let out = moved_by(
        &w,
        &d,
        "managed leg's reaction exactly 0",
        &|s: &mut [Sample<f64>], a| s[r].state.reactions[managed][1] += a,
        f64::from_bits(1),
    );
    assert!(!out.pass);
}

#[test]
fn ending_at_rest_fails_just_above_its_bound_and_passes_below() {
    let w = walk();
    let d = drift(&w);
    let last = w.samples.len() - 1;
    let v_peak = w
        .samples
        .iter()
        .map(|s| s.state.motion.yd.amax())
        .fold(0.0, f64::max);
    both_sides(
        &w,
        &d,
        "the walk ends at rest",
        v_peak,
        &|s: &mut [Sample<f64>], a| s[last].state.motion.yd[0] += a,
    );
}

#[test]
fn the_precision_verdicts_follow_the_drift_measured() {
    let w = walk();
    let clean = drift(&w);
    for (name, tol) in [
        ("f64 agrees with the 256-bit", 1e-11),
        ("the 256-bit reference agrees with 512 bits", 1e-70),
    ] {
        for (factor, pass) in [(2.0, false), (0.5, true)] {
            let mut d = drift(&w);
            let worst = if name.starts_with("f64") {
                d.worst.as_mut().unwrap()
            } else {
                d.ladder
                    .iter_mut()
                    .find(|r| r.bits_low == 256 && r.bits_high == 512)
                    .unwrap()
                    .worst
                    .as_mut()
                    .unwrap()
            };
            worst.max_rel = factor * tol;
            let p = measure(&w, &w.samples, &d);
            let prop = named(&p, name);
            assert_eq!(prop.tolerance, tol, "{name}");
            assert_eq!(prop.pass, pass, "{name} at {factor} tol");
            assert_eq!(prop.measured, factor * tol);
        }
    }
    // Unmoved: both pass, with the drift measured, not a constant.
    let p = measure(&w, &w.samples, &clean);
    let f = named(&p, "f64 agrees with the 256-bit");
    assert_eq!(f.measured, clean.worst.as_ref().unwrap().max_rel);
    assert!(f.measured > 1e-17 && f.pass);
}

/// The Markdown's parameter table is what the fingerprint printed beside it hashes, and its
/// values are the config file's.
#[test]
fn the_parameter_lines_are_the_fingerprinted_ones_and_the_inputs() {
    let dir = tempdir();
    let config = dir.join("c.toml");
    std::fs::write(
        &config,
        "[model]\nm1 = 5.4\nl2 = 0.36\n[gait]\nv0 = 0.45\n[foot]\nheel = 0.06\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_impactless"))
        .args(["report", "--steps", "2", "--dt", "0.05", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(dir.join("cert"))
        .output()
        .unwrap();
    assert!(
        out.status.code() == Some(0) || out.status.code() == Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(dir.join("cert/certificate.md")).unwrap();
    let printed = md
        .split("Fingerprint (SHA-256 of these lines, first 16 hex digits, as in the goldens): `")
        .nth(1)
        .unwrap()
        .split('`')
        .next()
        .unwrap();
    let table = md
        .split("| parameters | exact values |\n|---|---|\n")
        .nth(1)
        .unwrap();
    let lines: Vec<(String, String)> = table
        .lines()
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split('|').map(str::trim).collect();
            (cells[0].to_string(), cells[1].trim_matches('`').to_string())
        })
        .collect();
    let keys: Vec<&str> = lines.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(
        keys,
        ["model", "gait", "foot", "sampling", "forces", "precision"]
    );
    let mut h = Sha256::new();
    for (k, v) in &lines {
        h.update(format!("{k}: {v}\n").as_bytes());
    }
    let hex: String = h
        .finalize()
        .iter()
        .take(8)
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(hex, printed, "the fingerprint is not of the printed lines");
    let value = |k: &str| lines.iter().find(|(key, _)| key == k).unwrap().1.clone();
    let model = value("model");
    for kv in ["m1=5.4 ", "l2=0.36 ", "m2=2.25 ", "g=9.81 ", "knee=forward"] {
        assert!(model.contains(kv), "{kv} not in {model}");
    }
    assert!(value("gait").contains("v0=0.45 ") && value("gait").ends_with("steps=2"));
    assert_eq!(value("foot"), "heel=0.06 toe=-");
    assert_eq!(value("sampling"), "dt=0.05");
    assert_eq!(value("forces"), "derived");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn tempdir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("impactless-verdicts-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}
