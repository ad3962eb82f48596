//! The unilateral plant (spec/06-feedback-and-simulation.md §6.14): while every contact force
//! is admissible it is the bilateral plant (the same rows, to the bit, in f64 and at 256
//! bits); a sole it cannot use is bad input (exit 2, with the file's lines).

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
fn pair(step: &str) -> (Setup, Setup) {
    let mut glued = Setup::default();
    glued.gait.steps = 2;
    glued.step = step.parse().unwrap();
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

fn assert_same<S: Real>(a: &[Row<S>], b: &[Row<S>]) {
    assert_eq!(a.len(), b.len());
    for (r, q) in a.iter().zip(b) {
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
    assert_same(&rows::<f64>(&glued), &rows::<f64>(&real));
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
