//! What `impactless simulate` writes (README "Closed loop"): the CSV of the walk's columns plus
//! the feedback signals, in the walk's row convention, and the per-step summary in Markdown or
//! JSON. Everything is computed into memory first, so a failure never leaves a partial file.

use super::closed_loop::{simulate, Row, Setup, SimError};
use super::scenario::Scenario;
use super::summary::{write_markdown, Outcome};
use crate::program::Timeline;
use crate::reference::{with_precision, Mp};
use crate::report::csv_header;
use crate::scalar::Real;
use serde::Serialize;
use std::fmt::Write as _;

/// The columns after the walk's: max |φ*|, Δλ_b, Δτ.
pub const FEEDBACK_COLUMNS: [&str; 10] = [
    "phi_star", "dlam_Fx", "dlam_Fy", "dlam_M", "dtau_R1", "dtau_R2", "dtau_R3", "dtau_L1",
    "dtau_L2", "dtau_L3",
];

/// The header line (without newline): `impactless walk`'s columns, then [`FEEDBACK_COLUMNS`].
pub fn header() -> String {
    format!("{},{}", csv_header(), FEEDBACK_COLUMNS.join(","))
}

fn push_row<S: Real>(out: &mut String, names: &[String], row: &Row<S>) {
    out.push_str(&row.t.to_text());
    let _ = write!(out, ",{},{}", names[row.phase], row.standing.name());
    let values = row
        .y
        .iter()
        .chain(row.yd.iter())
        .chain(row.ydd.iter())
        .chain(row.tau.iter())
        .chain(row.reactions[0].iter())
        .chain(row.reactions[1].iter())
        .chain(std::iter::once(&row.phi_star))
        .chain(row.delta_lambda.iter())
        .chain(row.delta_tau.iter());
    for v in values {
        out.push(',');
        out.push_str(&v.to_text());
    }
    out.push('\n');
}

/// Arithmetic of a run: `None` for f64, `Some(bits)` for MPFR.
pub type Bits = Option<u32>;

/// A run's results: the CSV text (numbers loss-free, as `impactless walk`) and the outcome.
pub struct Run {
    /// The run's CSV.
    pub csv: String,
    /// What the run measured.
    pub outcome: Outcome,
}

fn run_in<S: Real>(
    setup: &Setup,
    mut csv: Option<&mut dyn std::io::Write>,
    bar: &indicatif::ProgressBar,
) -> Result<Outcome, crate::failure::Failure> {
    let names: Vec<String> = Timeline::new(&setup.gait)
        .phases
        .iter()
        .map(|p| p.name())
        .collect();
    let mut line = header();
    line.push('\n');
    let mut written: std::io::Result<()> = match csv.as_mut() {
        Some(w) => w.write_all(line.as_bytes()),
        None => Ok(()),
    };
    let outcome = simulate::<S>(setup, &mut |row| {
        bar.inc(1);
        if let (Some(w), Ok(())) = (csv.as_mut(), &written) {
            line.clear();
            push_row(&mut line, &names, row);
            written = w.write_all(line.as_bytes());
        }
    })?;
    written?;
    Ok(outcome)
}

/// Runs `setup` in f64 or at `bits` bits, streaming the CSV rows to `csv` as they are produced
/// (memory does not grow with the number of rows), ticking `bar` once per row; returns the
/// summary.
pub fn run_streaming(
    setup: &Setup,
    bits: Bits,
    csv: Option<&mut dyn std::io::Write>,
    bar: &indicatif::ProgressBar,
) -> Result<Outcome, crate::failure::Failure> {
    match bits {
        None => run_in::<f64>(setup, csv, bar),
        Some(b) => with_precision(b, || run_in::<Mp>(setup, csv, bar)),
    }
}

/// Runs `setup` in f64 or at `bits` bits and collects the CSV and the summary.
pub fn run(setup: &Setup, bits: Bits) -> Result<Run, crate::failure::Failure> {
    let mut csv = Vec::new();
    let outcome = run_streaming(
        setup,
        bits,
        Some(&mut csv),
        &indicatif::ProgressBar::hidden(),
    )?;
    Ok(Run {
        csv: String::from_utf8(csv).expect("the CSV is UTF-8"),
        outcome,
    })
}

#[derive(Serialize)]
struct JsonReport<'a> {
    scenario: &'a str,
    #[serde(flatten)]
    outcome: &'a Outcome,
}

/// The summary as Markdown, or as JSON (`json`), titled with the scenario's name.
pub fn summary_text(scenario: &str, outcome: &Outcome, json: bool) -> String {
    if json {
        let report = JsonReport { scenario, outcome };
        let mut s = serde_json::to_string_pretty(&report).expect("the summary is plain data");
        s.push('\n');
        s
    } else {
        let mut out = Vec::new();
        write_markdown(
            &mut out,
            &format!("impactless simulate: scenario `{scenario}`"),
            outcome,
        )
        .expect("writing to memory");
        String::from_utf8(out).expect("the summary is UTF-8")
    }
}

/// One row of the scenario table: a named scenario with or without feedback, and what it
/// measured (README "Closed loop", the certificate's closed-loop section).
#[derive(Clone, Debug)]
pub struct ScenarioRun {
    /// The scenario.
    pub scenario: Scenario,
    /// Whether the feedback was on.
    pub feedback: bool,
    /// What the run measured.
    pub outcome: Outcome,
}

/// The setups of [`scenario_table`], each checked as a run would check it
/// ([`super::validate_setup`]: the gains and the plant's time scale against the step taken),
/// so that a command refuses them before computing anything else.
pub fn check_scenarios(
    model: &crate::model::ModelSpec,
    gait: &crate::program::GaitSpec,
    gains: &crate::feedback::GainSpec,
) -> Result<(), crate::failure::Failure> {
    for scenario in Scenario::ALL {
        super::validate_setup(&Setup {
            model: model.clone(),
            gait: gait.clone(),
            gains: gains.clone(),
            perturbation: scenario.perturbation(),
            ..Setup::default()
        })?;
    }
    Ok(())
}

/// Every named scenario with and without feedback, in f64, on `model` and `gait` with `gains`
/// and the default step, output interval and seed of [`Setup::default`].
pub fn scenario_table(
    model: &crate::model::ModelSpec,
    gait: &crate::program::GaitSpec,
    gains: &crate::feedback::GainSpec,
) -> Result<Vec<ScenarioRun>, SimError> {
    use rayon::prelude::*;
    let runs: Vec<(Scenario, bool)> = Scenario::ALL
        .into_iter()
        .flat_map(|s| [(s, true), (s, false)])
        .collect();
    // The runs are independent: both cores, in table order.
    runs.into_par_iter()
        .map(|(scenario, feedback)| {
            let setup = Setup {
                model: model.clone(),
                gait: gait.clone(),
                gains: gains.clone(),
                feedback,
                perturbation: scenario.perturbation(),
                ..Setup::default()
            };
            let outcome = simulate::<f64>(&setup, &mut |_| {})?;
            Ok(ScenarioRun {
                scenario,
                feedback,
                outcome,
            })
        })
        .collect()
}
