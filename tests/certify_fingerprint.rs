//! The golden fingerprint (the first 16 hex digits of SHA-256 over a golden's parameter lines)
//! must change when any single parameter a golden depends on changes: each of the 15 model
//! parameters of Table 1, the knee branch, each of the 8 gait decimals, the sampling (steps K
//! and dt) and the precision. A fingerprint blind to one of them would let a golden computed
//! with a different value of it pass as "same parameters, the code changed the results".
//!
//! Each parameter is moved by the smallest step a user would write, 1e-9 in its last digit, so
//! the test also shows the fingerprint sees the exact decimal, not a rounded f64 of it.

use impactless::model::{KneeBranch, ModelSpec};
use impactless::program::GaitSpec;
use impactless::report::golden::{fingerprint, parameter_lines, Golden};
use impactless::Decimal;
use rug::Rational;
use std::collections::BTreeMap;

/// An accessor of one decimal field.
type Field<T> = fn(&mut T) -> &mut Decimal;

macro_rules! field {
    ($t:ty, $f:ident) => {{
        fn get(x: &mut $t) -> &mut Decimal {
            &mut x.$f
        }
        get as Field<$t>
    }};
}

/// Every decimal model parameter, under its name in `ModelSpec::entries`.
fn model_fields() -> Vec<(&'static str, Field<ModelSpec>)> {
    vec![
        ("m1", field!(ModelSpec, m1)),
        ("m2", field!(ModelSpec, m2)),
        ("m3", field!(ModelSpec, m3)),
        ("J1", field!(ModelSpec, j1)),
        ("J2", field!(ModelSpec, j2)),
        ("J3", field!(ModelSpec, j3)),
        ("l1", field!(ModelSpec, l1)),
        ("l2", field!(ModelSpec, l2)),
        ("c1", field!(ModelSpec, c1)),
        ("c2", field!(ModelSpec, c2)),
        ("c3", field!(ModelSpec, c3)),
        ("mT", field!(ModelSpec, m_t)),
        ("JT", field!(ModelSpec, j_t)),
        ("cT", field!(ModelSpec, c_t)),
        ("g", field!(ModelSpec, g)),
    ]
}

/// Every decimal gait parameter, under its name in `GaitSpec::entries`.
fn gait_fields() -> Vec<(&'static str, Field<GaitSpec>)> {
    vec![
        ("s", field!(GaitSpec, s)),
        ("s0", field!(GaitSpec, s0)),
        ("s_d", field!(GaitSpec, s_d)),
        ("v0", field!(GaitSpec, v0)),
        ("h0", field!(GaitSpec, h0)),
        ("h_A", field!(GaitSpec, h_a)),
        ("x_stance0", field!(GaitSpec, x_stance0)),
        ("x_swing0", field!(GaitSpec, x_swing0)),
    ]
}

/// `d + 1e-9`, exactly.
fn nudged(d: &Decimal) -> Decimal {
    Decimal::from_rational(d.rational() + Rational::from((1, 1_000_000_000)))
}

fn fp(golden: Golden, model: &ModelSpec, gait: &GaitSpec) -> String {
    fingerprint(&parameter_lines(golden, model, gait))
}

/// Every variant's fingerprint, keyed by what was changed; panics on a collision.
fn collect(variants: Vec<(String, String)>) -> BTreeMap<String, String> {
    let mut by_fp: BTreeMap<String, String> = BTreeMap::new();
    for (what, f) in variants {
        if let Some(other) = by_fp.insert(f.clone(), what.clone()) {
            panic!("{what} and {other} have the same fingerprint {f}");
        }
    }
    by_fp
}

#[test]
fn the_accessor_lists_cover_every_parameter() {
    // A parameter added to `entries` (so to the golden header) but not here would go untested.
    let (mut m, mut g) = (ModelSpec::default(), GaitSpec::default());
    let names = |e: &[(&'static str, &Decimal)]| e.iter().map(|(k, _)| *k).collect::<Vec<_>>();
    let mf: Vec<&str> = model_fields().iter().map(|(k, _)| *k).collect();
    let gf: Vec<&str> = gait_fields().iter().map(|(k, _)| *k).collect();
    assert_eq!(mf, names(&m.entries()));
    assert_eq!(gf, names(&g.entries()));
    // Each accessor reaches the field of its name: nudging it changes that entry and no other.
    for (name, f) in model_fields() {
        let before: Vec<String> = m.entries().iter().map(|(_, v)| v.to_string()).collect();
        *f(&mut m) = nudged(f(&mut m));
        let after: Vec<String> = m.entries().iter().map(|(_, v)| v.to_string()).collect();
        let changed: Vec<&str> = (0..before.len())
            .filter(|i| before[*i] != after[*i])
            .map(|i| m.entries()[i].0)
            .collect();
        assert_eq!(changed, [name]);
    }
    for (name, f) in gait_fields() {
        let before: Vec<String> = g.entries().iter().map(|(_, v)| v.to_string()).collect();
        *f(&mut g) = nudged(f(&mut g));
        let after: Vec<String> = g.entries().iter().map(|(_, v)| v.to_string()).collect();
        let changed: Vec<&str> = (0..before.len())
            .filter(|i| before[*i] != after[*i])
            .map(|i| g.entries()[i].0)
            .collect();
        assert_eq!(changed, [name]);
    }
}

#[test]
fn fingerprint_changes_when_any_one_parameter_changes() {
    let golden = Golden::DefaultWalk;
    let (m0, g0) = (ModelSpec::default(), GaitSpec::default());
    let base = fp(golden, &m0, &g0);
    // Same parameters, same fingerprint (it is a function of the parameters alone).
    assert_eq!(base, fp(golden, &m0.clone(), &g0.clone()));
    let mut variants = vec![("(defaults)".to_string(), base.clone())];
    for (name, f) in model_fields() {
        let mut m = m0.clone();
        *f(&mut m) = nudged(f(&mut m));
        variants.push((format!("model {name} + 1e-9"), fp(golden, &m, &g0)));
    }
    let backward = ModelSpec {
        knee: KneeBranch::Backward,
        ..m0.clone()
    };
    variants.push(("knee = backward".into(), fp(golden, &backward, &g0)));
    for (name, f) in gait_fields() {
        let mut g = g0.clone();
        *f(&mut g) = nudged(f(&mut g));
        variants.push((format!("gait {name} + 1e-9"), fp(golden, &m0, &g)));
    }
    // Sampling: K and dt are the golden's own (`Golden::walk_of`); the shortest walk differs
    // from the default walk in K alone (2 vs 6, both dt = 0.01), the long walk in both.
    variants.push((
        "steps K = 2 (shortest walk)".into(),
        fp(Golden::ShortestWalk, &m0, &g0),
    ));
    variants.push((
        "K = 40, dt = 0.1 (long walk)".into(),
        fp(Golden::LongWalk, &m0, &g0),
    ));
    // dt alone and the precision alone: the same lines with only that one changed.
    let lines = parameter_lines(golden, &m0, &g0);
    for (key, from, to) in [
        ("sampling", "dt=0.01", "dt=0.010000001"),
        ("precision", "256 bits", "257 bits"),
    ] {
        let changed: Vec<(&'static str, String)> = lines
            .iter()
            .map(|(k, v)| {
                if *k == key {
                    assert!(v.contains(from), "{key}: {v}");
                    (*k, v.replace(from, to))
                } else {
                    (*k, v.clone())
                }
            })
            .collect();
        variants.push((format!("{key}: {from} → {to}"), fingerprint(&changed)));
    }
    let count = variants.len();
    let distinct = collect(variants);
    // 1 + 15 model + knee + 8 gait + 2 sampling goldens + dt + precision, all different.
    assert_eq!(count, 29);
    assert_eq!(distinct.len(), count);
    eprintln!("{count} parameter variants, {count} distinct fingerprints (base {base})");
}

#[test]
fn fingerprint_ignores_what_the_golden_does_not_read() {
    // The golden replaces the gait's K by its own (`Golden::walk_of`), so the K of the gait
    // passed in changes neither its walk nor its fingerprint; the other fields do (above).
    let (m0, g0) = (ModelSpec::default(), GaitSpec::default());
    for golden in Golden::ALL {
        let g = GaitSpec {
            steps: 17,
            ..g0.clone()
        };
        assert_eq!(fp(golden, &m0, &g0), fp(golden, &m0, &g), "{golden:?}");
    }
}
