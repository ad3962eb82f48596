//! The golden fingerprint (the first 16 hex digits of SHA-256 over a golden's parameter lines)
//! must change when any single parameter a golden depends on changes: each of the 15 model
//! parameters of Table 1, the knee branch, each of the 8 gait decimals, the sampling (steps K
//! and dt) and the precision. A fingerprint blind to one of them would let a golden computed
//! with a different value of it pass as "same parameters, the code changed the results".
//!
//! Each parameter is moved by the smallest step a user would write, 1e-9 in its last digit, so
//! the test also shows the fingerprint sees the exact decimal, not a rounded f64 of it.

use impactless::config::{Config, KeyKind, Param, Section, FORCE_PROGRAM_KEYS, PARAMS};
use impactless::force_program::{BlendShape, ForceProgramKind};
use impactless::model::{KneeBranch, ModelSpec};
use impactless::program::GaitSpec;
use impactless::report::golden::{fingerprint, parameter_lines, Golden};
use impactless::Decimal;
use rug::Rational;
use std::collections::BTreeMap;

/// Every decimal key of the parameter table that a walk (and so a golden header) depends on:
/// [model], [gait] and [pose]; the table is the one home of the parameters, so a key added
/// there is covered here without a new test line.
fn decimal_keys() -> Vec<&'static Param> {
    PARAMS
        .iter()
        .filter(|p| matches!(p.section, Section::Model | Section::Gait | Section::Pose))
        .filter(|p| matches!(p.kind(), KeyKind::Number | KeyKind::Derived))
        .filter(|p| !FORCE_PROGRAM_KEYS.contains(&p.key))
        .collect()
}

/// The default configuration with `key` moved by 1e-9 from the value in effect.
fn nudged_config(key: &Param) -> Config {
    let mut c = Config::default();
    let d = key
        .effective(&c)
        .expect("a decimal key has a value in effect");
    key.set_number(&mut c, nudged(&d));
    c
}

/// `d + 1e-9`, exactly.
fn nudged(d: &Decimal) -> Decimal {
    Decimal::from_rational(d.rational() + Rational::from((1, 1_000_000_000)))
}

fn fp(golden: Golden, model: &ModelSpec, gait: &GaitSpec) -> String {
    fingerprint(&parameter_lines(golden, model, gait))
}

/// A golden's parameter lines (`parameter_lines`).
type Lines = Vec<(&'static str, String)>;

/// Every variant's fingerprint, keyed by what was changed; panics when two variants with
/// different parameter lines share a fingerprint. Two changes that give the same lines are the
/// same input (e.g. x_stance0 + 1e-9 and x_swing0 + 1e-9: giving one pose key fixes the other
/// s behind it, spec/02-program-of-motion.md §2.6) and must share one.
fn collect(variants: Vec<(String, Lines)>) -> BTreeMap<String, String> {
    let mut by_fp: BTreeMap<String, (String, Lines)> = BTreeMap::new();
    for (what, lines) in variants {
        let f = fingerprint(&lines);
        if let Some((other, other_lines)) = by_fp.get(&f) {
            assert_eq!(
                &lines, other_lines,
                "{what} and {other} have the same fingerprint {f}"
            );
            continue;
        }
        by_fp.insert(f, (what, lines));
    }
    by_fp.into_iter().map(|(f, (what, _))| (f, what)).collect()
}

#[test]
fn the_table_keys_are_the_golden_header_entries() {
    // The header lists `entries()`; the test nudges the table's keys: they must be the same
    // names, and nudging a key must change its own entry and no other.
    let names = |e: &[(&'static str, Decimal)]| e.iter().map(|(k, _)| *k).collect::<Vec<_>>();
    let c0 = Config::default();
    let mut header = names(&c0.model.entries());
    header.extend(names(&c0.gait.entries()));
    let keys: Vec<&str> = decimal_keys().iter().map(|p| p.key).collect();
    assert_eq!(keys, header);
    let values = |c: &Config| {
        let mut v: Vec<(&str, String)> = c
            .model
            .entries()
            .iter()
            .map(|(k, v)| (*k, v.to_string()))
            .collect();
        v.extend(c.gait.entries().iter().map(|(k, v)| (*k, v.to_string())));
        v
    };
    let before = values(&c0);
    for key in decimal_keys() {
        let after = values(&nudged_config(key));
        let changed: Vec<&str> = before
            .iter()
            .zip(&after)
            .filter(|(b, a)| b.1 != a.1)
            .map(|(b, _)| b.0)
            .collect();
        // The key's own entry changes; besides it only derived keys may follow (the pose is
        // derived from s and s_d, and one pose key given fixes the other:
        // spec/02-program-of-motion.md §2.6).
        assert!(
            changed.contains(&key.key),
            "nudging {} changed {changed:?}",
            key.key
        );
        for other in changed.iter().filter(|k| **k != key.key) {
            let p = PARAMS.iter().find(|p| p.key == *other).unwrap();
            assert_eq!(
                p.kind(),
                KeyKind::Derived,
                "nudging {} changed {other}",
                key.key
            );
        }
    }
}

#[test]
fn fingerprint_changes_when_any_one_parameter_changes() {
    let golden = Golden::DefaultWalk;
    let (m0, g0) = (ModelSpec::default(), GaitSpec::default());
    let base = fp(golden, &m0, &g0);
    // Same parameters, same fingerprint (it is a function of the parameters alone).
    assert_eq!(base, fp(golden, &m0.clone(), &g0.clone()));
    let lines_of = |golden, m: &ModelSpec, g: &GaitSpec| parameter_lines(golden, m, g);
    let mut variants = vec![("(defaults)".to_string(), lines_of(golden, &m0, &g0))];
    for key in decimal_keys() {
        let c = nudged_config(key);
        variants.push((
            format!("[{}] {} + 1e-9", key.section.name(), key.key),
            lines_of(golden, &c.model, &c.gait),
        ));
    }
    let backward = ModelSpec {
        knee: KneeBranch::Backward,
        ..m0.clone()
    };
    variants.push(("knee = backward".into(), lines_of(golden, &backward, &g0)));
    // Sampling: K and dt are the golden's own (`Golden::walk_of`); the shortest walk differs
    // from the default walk in K alone (2 vs 6, both dt = 0.01), the long walk in both.
    variants.push((
        "steps K = 2 (shortest walk)".into(),
        lines_of(Golden::ShortestWalk, &m0, &g0),
    ));
    variants.push((
        "K = 40, dt = 0.1 (long walk)".into(),
        lines_of(Golden::LongWalk, &m0, &g0),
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
        variants.push((format!("{key}: {from} → {to}"), changed));
    }
    let count = variants.len();
    let distinct = collect(variants);
    // 1 + 15 model + knee + 6 gait + 2 pose + 2 sampling goldens + dt + precision; the two
    // pose nudges are one input (above), every other variant has its own fingerprint.
    assert_eq!(count, 29);
    assert_eq!(distinct.len(), count - 1);
    eprintln!(
        "{count} parameter variants, {} distinct fingerprints (base {base})",
        distinct.len()
    );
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

#[test]
fn force_program_keys_change_the_blend_goldens_fingerprint_and_no_other() {
    // The force program's keys (spec/03 §3.13) are no part of the paper's walk: its goldens'
    // fingerprints must not see them (every paper golden predates them), and the blend
    // golden's must see each one.
    let (m0, g0) = (ModelSpec::default(), GaitSpec::default());
    let mut variants: Vec<(&str, GaitSpec)> = Vec::new();
    let mut g = g0.clone();
    g.force.alpha = BlendShape::Cosine;
    variants.push(("alpha", g));
    let mut g = g0.clone();
    g.force.alpha_power = 4;
    variants.push(("alpha_power", g));
    let mut g = g0.clone();
    g.force.landing_cop = nudged(&g0.force.landing_cop);
    variants.push(("landing_cop", g));
    let mut g = g0.clone();
    g.force.liftoff_cop = Some("0.06".parse().unwrap());
    variants.push(("liftoff_cop", g));
    let keys: Vec<&str> = variants.iter().map(|(k, _)| *k).collect();
    assert_eq!(
        keys,
        FORCE_PROGRAM_KEYS[1..],
        "every force-program key has a variant"
    );
    for (key, g) in &variants {
        for golden in Golden::ALL
            .into_iter()
            .filter(|g| *g != Golden::ZmpBlendWalk)
        {
            assert_eq!(
                fp(golden, &m0, &g0),
                fp(golden, &m0, g),
                "{key}: {golden:?}"
            );
        }
        assert_ne!(
            fp(Golden::ZmpBlendWalk, &m0, &g0),
            fp(Golden::ZmpBlendWalk, &m0, g),
            "{key}"
        );
    }
    // force_program itself: the default walk's lines with the blend are the blend golden's.
    let mut blend = g0.clone();
    blend.force.kind = ForceProgramKind::ZmpBlend;
    assert_ne!(
        fp(Golden::DefaultWalk, &m0, &g0),
        fp(Golden::DefaultWalk, &m0, &blend)
    );
    assert_eq!(
        fp(Golden::DefaultWalk, &m0, &blend),
        fp(Golden::ZmpBlendWalk, &m0, &g0)
    );
}
