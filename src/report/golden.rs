//! Golden files (issue 4; README "Goldens"): exact snapshots of the reference (MPFR, 256 bits,
//! 30 significant digits), each with a header naming the parameters it was made with, their
//! fingerprint, and the commands that regenerate and update it.
//!
//! MPFR is correctly rounded, so these texts are the same on every platform: the reference
//! run must reproduce them character for character (the diffing that explains a mismatch is
//! the tests' own, tests/common/golden.rs).

use super::csv::write_csv_with;
use super::summary::{phase_summaries, write_summary};
use crate::force_program::ForceProgramKind;
use crate::model::{forces, forces_printed_appendix, mass_matrix, Coords, Leg, ModelSpec};
use crate::program::{complement, velocity_products, GaitSpec};
use crate::reference::{with_precision, Mp};
use crate::scalar::{dec, Real};
use crate::walk::{nominal_walk, WalkError, WalkPlan};
use rug::Rational;
use sha2::{Digest, Sha256};
use std::fmt::Write as _;

/// Precision the goldens are computed in.
pub const GOLDEN_BITS: u32 = 256;
/// Significant digits printed in goldens (the f64 comparison needs ~16; 30 leaves room to see
/// a change far below f64's resolution while keeping files small).
pub const GOLDEN_DIGITS: usize = 30;

/// The golden set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Golden {
    /// K = 6, dt = 0.01.
    DefaultWalk,
    /// K = 2, dt = 0.01.
    ShortestWalk,
    /// K = 40, dt = 0.1, plus all switch rows.
    LongWalk,
    /// The per-phase summary of the default walk.
    Summary,
    /// M, h, C, D_c, c0 at fixed states.
    ModelMatrices,
    /// Printed (Appendix) against derived h at a fixed state.
    Errata,
    /// K = 6, dt = 0.01, with the ZMP-blend force program (spec/03 §3.13) and its defaults.
    ZmpBlendWalk,
}

impl Golden {
    /// Every golden.
    pub const ALL: [Golden; 7] = [
        Golden::DefaultWalk,
        Golden::ShortestWalk,
        Golden::LongWalk,
        Golden::Summary,
        Golden::ModelMatrices,
        Golden::Errata,
        Golden::ZmpBlendWalk,
    ];

    /// File stem under `golden/` and the argument of `impactless golden`.
    pub fn name(self) -> &'static str {
        match self {
            Golden::DefaultWalk => "default-walk",
            Golden::ShortestWalk => "shortest-walk",
            Golden::LongWalk => "long-walk",
            Golden::Summary => "summary",
            Golden::ModelMatrices => "model-matrices",
            Golden::Errata => "errata",
            Golden::ZmpBlendWalk => "zmp-blend-walk",
        }
    }

    /// The golden called `name`.
    pub fn from_name(name: &str) -> Option<Golden> {
        Golden::ALL.into_iter().find(|g| g.name() == name)
    }

    /// (steps, dt) of a walk golden.
    fn sampling(self) -> (u32, &'static str) {
        match self {
            Golden::DefaultWalk
            | Golden::Summary
            | Golden::ModelMatrices
            | Golden::Errata
            | Golden::ZmpBlendWalk => (6, "0.01"),
            Golden::ShortestWalk => (2, "0.01"),
            Golden::LongWalk => (40, "0.1"),
        }
    }

    /// The gait of this golden: `gait` with its steps (and, for the blend golden, the
    /// ZMP-blend force program), and its dt.
    pub fn walk_of(self, gait: &GaitSpec) -> (GaitSpec, crate::scalar::Decimal) {
        let (steps, dt) = self.sampling();
        let mut gait = GaitSpec {
            steps,
            ..gait.clone()
        };
        if self == Golden::ZmpBlendWalk {
            gait.force.kind = ForceProgramKind::ZmpBlend;
        }
        (gait, dec(dt))
    }
}

/// `key=value` lines of the parameters a golden depends on (model, gait, sampling, precision).
pub fn parameter_lines(
    golden: Golden,
    model: &ModelSpec,
    gait: &GaitSpec,
) -> Vec<(&'static str, String)> {
    let (gait, dt) = golden.walk_of(gait);
    let mut m: Vec<String> = model
        .entries()
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    m.push(format!("knee={}", model.knee.name()));
    let mut g: Vec<String> = gait
        .entries()
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    g.push(format!("steps={}", gait.steps));
    g.extend(gait.force.words());
    vec![
        ("model", m.join(" ")),
        ("gait", g.join(" ")),
        ("sampling", format!("dt={dt}")),
        (
            "precision",
            format!("{GOLDEN_BITS} bits, {GOLDEN_DIGITS} significant digits"),
        ),
    ]
}

/// First 16 hex digits of SHA-256 over the parameter lines.
pub fn fingerprint(lines: &[(&'static str, String)]) -> String {
    let mut h = Sha256::new();
    for (k, v) in lines {
        h.update(format!("{k}: {v}\n").as_bytes());
    }
    h.finalize()
        .iter()
        .take(8)
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The update command printed in every golden and in every golden failure.
pub const UPDATE_COMMAND: &str = "cargo insta test --test certify_goldens --review";

fn g30(x: &Mp) -> String {
    x.0.to_string_radix(10, Some(GOLDEN_DIGITS))
}

/// The whole golden text: header and body.
pub fn render(golden: Golden, model: &ModelSpec, gait: &GaitSpec) -> Result<String, WalkError> {
    let lines = parameter_lines(golden, model, gait);
    let mut s = format!("# impactless golden: {}\n", golden.name());
    writeln!(s, "# regenerate: impactless golden {}", golden.name()).unwrap();
    writeln!(s, "# update: {UPDATE_COMMAND}").unwrap();
    for (k, v) in &lines {
        writeln!(s, "# {k}: {v}").unwrap();
    }
    writeln!(s, "# fingerprint: {}", fingerprint(&lines)).unwrap();
    let body = with_precision(GOLDEN_BITS, || body(golden, model, gait))?;
    s.push_str(&body);
    Ok(s)
}

fn body(golden: Golden, model: &ModelSpec, gait: &GaitSpec) -> Result<String, WalkError> {
    let (gait, dt) = golden.walk_of(gait);
    let mut out = Vec::new();
    match golden {
        Golden::DefaultWalk | Golden::ShortestWalk | Golden::LongWalk | Golden::ZmpBlendWalk => {
            let (plan, samples) = nominal_walk::<Mp>(model, &gait, dt.rational())?;
            write_csv_with(&mut out, &plan, &samples, &g30).expect("memory");
        }
        Golden::Summary => {
            let (plan, samples) = nominal_walk::<Mp>(model, &gait, dt.rational())?;
            write_summary(&mut out, &phase_summaries(&plan, &samples)).expect("memory");
        }
        Golden::ModelMatrices => return model_matrices(model, &gait),
        Golden::Errata => return Ok(errata(model)),
    }
    Ok(String::from_utf8(out).expect("ASCII"))
}

/// A state off the nominal walk with every coordinate and rate non-zero (θ_T ≠ 0, θ̇_T ≠ 0),
/// so that every term of M and h shows in the golden (on the walk θ_T = θ̇_T = 0).
pub fn probe_state<S: Real>() -> (Coords<S>, Coords<S>) {
    let v = |s: &str| S::from_decimal(&dec(s));
    let y = [
        "0.1", "0.5", "0.3", "-0.2", "1.4", "-0.1", "-0.5", "1.7", "0.15",
    ];
    let yd = [
        "0.3", "-0.2", "1.1", "-0.7", "0.4", "-0.9", "0.6", "-0.3", "0.5",
    ];
    (
        Coords::<S>::from_fn(|i, _| v(y[i])),
        Coords::<S>::from_fn(|i, _| v(yd[i])),
    )
}

fn push_matrix<const R: usize, const C: usize>(
    s: &mut String,
    state: &str,
    q: &str,
    m: &nalgebra::SMatrix<Mp, R, C>,
) {
    for i in 0..R {
        for j in 0..C {
            writeln!(s, "{state},{q},{i},{j},{}", g30(&m[(i, j)])).unwrap();
        }
    }
}

fn model_matrices(spec: &ModelSpec, gait: &GaitSpec) -> Result<String, WalkError> {
    let plan = WalkPlan::<Mp>::new(spec, gait)?;
    let model = &plan.model;
    let mut s = String::from("state,quantity,row,col,value\n");
    // Three nominal states: mid SS0, mid DS1, mid SS1 (times into the phase).
    for (phase, t) in [(0usize, (3, 10)), (1, (1, 10)), (2, (3, 20))] {
        let name = format!(
            "{}@{}",
            plan.timeline.phases[phase].name(),
            crate::scalar::Decimal::from_rational(Rational::from(t))
        );
        let st = plan.state(phase, &Mp::from_rational(&Rational::from(t)))?;
        let m = &st.motion;
        push_matrix(&mut s, &name, "M", &mass_matrix(model, &m.y));
        push_matrix(&mut s, &name, "h", &forces(model, &m.y, &m.yd));
        push_matrix(&mut s, &name, "C", &m.c);
        push_matrix(
            &mut s,
            &name,
            "D_c",
            &complement(model, &m.y, plan.standing(phase)),
        );
        push_matrix(&mut s, &name, "c0", &m.c0);
    }
    let (y, yd) = probe_state::<Mp>();
    push_matrix(&mut s, "probe", "M", &mass_matrix(model, &y));
    push_matrix(&mut s, "probe", "h", &forces(model, &y, &yd));
    push_matrix(
        &mut s,
        "probe",
        "C",
        &crate::program::constraint_jacobian(model, &y),
    );
    push_matrix(&mut s, "probe", "D_c(R)", &complement(model, &y, Leg::R));
    push_matrix(&mut s, "probe", "D_c(L)", &complement(model, &y, Leg::L));
    push_matrix(
        &mut s,
        "probe",
        "Cdot_ydot",
        &velocity_products(model, &y, &yd),
    );
    Ok(s)
}

fn errata(spec: &ModelSpec) -> String {
    let model = spec.to_model::<Mp>();
    let (y, yd) = probe_state::<Mp>();
    let derived = forces(&model, &y, &yd);
    let printed = forces_printed_appendix(&model, &y, &yd);
    let names = crate::sample::COORD_NAMES;
    let mut s = String::from("component,derived_h,printed_h,printed_minus_derived\n");
    for i in 0..9 {
        let d = printed[i].clone() - derived[i].clone();
        writeln!(
            s,
            "h_{},{},{},{}",
            names[i],
            g30(&derived[i]),
            g30(&printed[i]),
            g30(&d)
        )
        .unwrap();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fingerprint_depends_on_every_parameter() {
        let base = parameter_lines(
            Golden::DefaultWalk,
            &ModelSpec::default(),
            &GaitSpec::default(),
        );
        let f0 = fingerprint(&base);
        let m = ModelSpec {
            c3: dec("0.051"),
            ..ModelSpec::default()
        };
        assert_ne!(
            f0,
            fingerprint(&parameter_lines(
                Golden::DefaultWalk,
                &m,
                &GaitSpec::default()
            ))
        );
        let g = GaitSpec {
            h_a: dec("0.11"),
            ..GaitSpec::default()
        };
        assert_ne!(
            f0,
            fingerprint(&parameter_lines(
                Golden::DefaultWalk,
                &ModelSpec::default(),
                &g
            ))
        );
    }
}
