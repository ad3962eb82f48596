//! Certifies the walk against its goldens (golden/*.snap; spec/04-numerics.md §4.5).
//!
//! Each golden is the 256-bit MPFR reference printed to 30 digits, with a header giving the
//! parameters and their fingerprint. MPFR is correctly rounded, so the reference must
//! reproduce a golden character for character; f64 must match within its drift bound.
//! A mismatch fails with a readable account (changed parameters, largest change per column
//! group) and leaves a pending `.snap.new` for `cargo insta review`.

mod common;

use common::golden::{describe_change, header};
use impactless::model::ModelSpec;
use impactless::program::GaitSpec;
use impactless::report::golden::{fingerprint, parameter_lines, render, Golden, UPDATE_COMMAND};
use impactless::sample::{column_names, values};
use impactless::scalar::Decimal;
use impactless::walk::nominal_walk;
use std::path::PathBuf;

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("golden")
        .join(format!("{name}.snap"))
}

/// The snapshot's content: what follows insta's front matter (`---` … `---`).
fn stored(name: &str) -> Option<String> {
    let text = std::fs::read_to_string(golden_path(name)).ok()?;
    let rest = text.strip_prefix("---\n")?;
    let end = rest.find("\n---\n")?;
    Some(rest[end + 5..].to_string())
}

fn check(golden: Golden) {
    let name = golden.name();
    let text = render(golden, &ModelSpec::default(), &GaitSpec::default()).expect("default walk");
    let old = stored(name);
    if old.as_deref().map(str::trim_end) == Some(text.trim_end()) {
        return;
    }
    // Different (or missing): let insta judge and record the pending snapshot for review,
    // without printing its digit-by-digit diff: the panic below says what moved.
    std::env::set_var("INSTA_OUTPUT", "none");
    let outcome = std::panic::catch_unwind(|| {
        let mut settings = insta::Settings::clone_current();
        settings.set_snapshot_path("../golden");
        settings.set_prepend_module_to_snapshot(false);
        settings.set_omit_expression(true);
        settings.bind(|| insta::assert_snapshot!(name, text.as_str()));
    });
    if outcome.is_err() {
        let why = match &old {
            Some(old) => describe_change(name, old, &text).unwrap_or_default(),
            None => format!(
                "golden `{name}` does not exist yet; review and accept it: {UPDATE_COMMAND}"
            ),
        };
        panic!("{why}");
    }
}

#[test]
fn default_walk_matches_golden_exactly() {
    check(Golden::DefaultWalk);
}

#[test]
fn shortest_walk_matches_golden_exactly() {
    check(Golden::ShortestWalk);
}

#[test]
fn long_walk_matches_golden_exactly() {
    check(Golden::LongWalk);
}

#[test]
fn phase_summary_matches_golden_exactly() {
    check(Golden::Summary);
}

#[test]
fn model_matrices_match_golden_exactly() {
    check(Golden::ModelMatrices);
}

#[test]
fn errata_table_matches_golden_exactly() {
    check(Golden::Errata);
}

/// Parses the golden walk body: (header, rows of cells).
fn golden_walk(name: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let body = stored(name).expect("golden present");
    let mut lines = body.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn f64_matches_golden(golden: Golden) {
    // A golden made with other parameters is reported as such, not as a wall of digits.
    let stored_text = stored(golden.name()).expect("golden present");
    let lines = parameter_lines(golden, &ModelSpec::default(), &GaitSpec::default());
    let stored_fp = header(&stored_text)
        .into_iter()
        .find(|(k, _)| k == "fingerprint")
        .map(|(_, v)| v);
    if stored_fp.as_deref() != Some(fingerprint(&lines).as_str()) {
        let now = render(golden, &ModelSpec::default(), &GaitSpec::default()).unwrap();
        panic!(
            "{}",
            describe_change(golden.name(), &stored_text, &now).unwrap_or_default()
        );
    }
    let (gait, dt) = golden.walk_of(&GaitSpec::default());
    let (_, samples) = nominal_walk::<f64>(&ModelSpec::default(), &gait, dt.rational()).unwrap();
    let (header, rows) = golden_walk(golden.name());
    assert_eq!(rows.len(), samples.len(), "row count");
    let names = column_names();
    for (k, name) in names.iter().enumerate() {
        let col = header.iter().position(|h| h == name).unwrap();
        let golden_vals: Vec<f64> = rows
            .iter()
            .map(|r| r[col].parse::<Decimal>().unwrap().to_f64())
            .collect();
        let peak = golden_vals.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, s) in samples.iter().enumerate() {
            let v = values(&s.state).nth(k).copied().unwrap();
            let scale = if peak > 0.0 { peak } else { 1.0 };
            // f64 drifts ≤ 2.7e-14 of the peak on this walk (impactless drift); the bound is
            // ε·κ₁(C)·κ₁(C_c M⁻¹ C_cᵀ) ≈ 2.2e-16·40·850 ≈ 7.5e-12 < 1e-11. The golden's own
            // 30 digits add 1e-30.
            assert!(
                (v - golden_vals[i]).abs() / scale < 1e-11,
                "{}: {name} at row {i} (t = {}): f64 {v} vs golden {}",
                golden.name(),
                rows[i][0],
                golden_vals[i]
            );
        }
    }
}

#[test]
fn f64_default_walk_matches_golden_within_drift_bound() {
    f64_matches_golden(Golden::DefaultWalk);
}

#[test]
fn f64_long_walk_matches_golden_within_drift_bound() {
    f64_matches_golden(Golden::LongWalk);
}

#[test]
fn zmp_blend_walk_matches_golden_exactly() {
    check(Golden::ZmpBlendWalk);
}

#[test]
fn f64_zmp_blend_walk_matches_golden_within_drift_bound() {
    f64_matches_golden(Golden::ZmpBlendWalk);
}

#[test]
fn describe_change_names_the_parameter_and_the_group() {
    let old = "# impactless golden: x\n# model: m1=5.3 m2=2.25\n# fingerprint: aa\nt,phase,x_H,tau_R1\n0,SS0,1.5,2.0\n0.1,SS0,1.6,2.5\n";
    let new = "# impactless golden: x\n# model: m1=5.31 m2=2.25\n# fingerprint: bb\nt,phase,x_H,tau_R1\n0,SS0,1.5,2.0\n0.1,SS0,1.6,2.75\n";
    let msg = describe_change("x", old, new).unwrap();
    assert!(msg.contains("model parameter m1: 5.3 → 5.31"), "{msg}");
    assert!(
        msg.contains("tau: 2.500e-1 in tau_R1 at row 2 (0.1, SS0)"),
        "{msg}"
    );
    assert!(!msg.contains("x_H"), "unchanged column reported: {msg}");
    assert!(msg.contains(UPDATE_COMMAND));
    assert!(describe_change("x", old, old).is_none());
}
