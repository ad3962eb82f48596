//! What `impactless simulate` writes (README "Closed loop"): the CSV of the walk's columns plus
//! the feedback signals, in the walk's row convention, streamed row by row as the loop
//! produces them (the command line writes them into a temporary file it renames only on
//! success, so a failure never leaves a partial file), and the per-step summary in Markdown
//! or JSON; and the table of every named scenario with and without feedback.

use super::closed_loop::observe;
use super::observer::{Observer, PhiTrace, Row};
use super::scenario::Scenario;
use super::setup::{Setup, SimError};
use super::summary::{write_markdown, Outcome};
use super::validate::validate_setup;
use crate::failure::Failure;
use crate::feedback::GainSpec;
use crate::model::{GroundSpec, ModelSpec};
use crate::program::{GaitSpec, Timeline};
use crate::progress::Progress;
use crate::reference::{with_precision, Mp};
use crate::report::{csv_header, WalkColumns};
use crate::sample::feedback_column_names;
use crate::scalar::Real;
use serde::Serialize;
use std::fmt::Write as _;

/// The header line (without newline): `impactless walk`'s columns, then the closed loop's
/// ([`feedback_column_names`]).
pub fn header() -> String {
    format!("{},{}", csv_header(), feedback_column_names().join(","))
}

/// A row's numbers after `t`, `phase` and `standing_leg`, in the CSV's order ([`header`]):
/// the walk's columns, then φ*, Δλ_b and Δτ.
fn numbers<S: Real>(row: &Row<S>) -> impl Iterator<Item = &S> {
    row.y
        .iter()
        .chain(row.yd.iter())
        .chain(row.ydd.iter())
        .chain(row.tau.iter())
        .chain(row.reactions[0].iter())
        .chain(row.reactions[1].iter())
        .chain(std::iter::once(&row.phi_star))
        .chain(row.delta_lambda.iter())
        .chain(row.delta_tau.iter())
}

fn push_row<S: Real>(out: &mut String, names: &[String], row: &Row<S>) {
    out.push_str(&row.t.to_text());
    let _ = write!(out, ",{},{}", names[row.phase], row.standing.name());
    for v in numbers(row) {
        out.push(',');
        out.push_str(&v.to_text());
    }
    out.push('\n');
}

/// Arithmetic of a run: `None` for f64, `Some(bits)` for MPFR.
pub type Bits = Option<u32>;

/// The CSV as an [`Observer`]: each row written to `out` (when given) as it comes, one
/// `progress` unit per row; the first write error is kept and stops the writing.
struct CsvRows<'w, 'a> {
    out: Option<&'w mut dyn std::io::Write>,
    names: Vec<String>,
    line: String,
    written: std::io::Result<()>,
    progress: &'a dyn Progress,
}

impl<S: Real> Observer<S> for CsvRows<'_, '_> {
    fn row(&mut self, row: &Row<S>) {
        self.progress.advance(1);
        if let (Some(w), Ok(())) = (self.out.as_mut(), &self.written) {
            self.line.clear();
            push_row(&mut self.line, &self.names, row);
            self.written = w.write_all(self.line.as_bytes());
        }
    }
}

fn run_in<S: Real>(
    setup: &Setup,
    mut csv: Option<&mut dyn std::io::Write>,
    progress: &dyn Progress,
) -> Result<Outcome, Failure> {
    let names: Vec<String> = Timeline::new(&setup.gait)
        .phases
        .iter()
        .map(|p| p.name())
        .collect();
    let mut line = header();
    line.push('\n');
    let written = match csv.as_mut() {
        Some(w) => w.write_all(line.as_bytes()),
        None => Ok(()),
    };
    let mut rows = CsvRows {
        out: csv,
        names,
        line,
        written,
        progress,
    };
    let outcome = observe::<S>(setup, &mut rows)?;
    rows.written?;
    Ok(outcome)
}

/// Runs `setup` in f64 or at `bits` bits, streaming the CSV rows to `csv` as they are produced
/// (memory does not grow with the number of rows), one `progress` unit per row; returns the
/// summary. The caller announces the stage (its length is the walk's number of rows).
pub fn run_streaming(
    setup: &Setup,
    bits: Bits,
    csv: Option<&mut dyn std::io::Write>,
    progress: &dyn Progress,
) -> Result<Outcome, Failure> {
    match bits {
        None => run_in::<f64>(setup, csv, progress),
        Some(b) => with_precision(b, || run_in::<Mp>(setup, csv, progress)),
    }
}

/// The rows as typed columns ([`WalkColumns`], the CSV's columns in its order), as an
/// [`Observer`]: each number's nearest f64 and, at MPFR, the text the CSV prints of it.
struct ColumnRows<'a> {
    columns: WalkColumns,
    phases: Vec<String>,
    progress: &'a dyn Progress,
}

impl<S: Real> Observer<S> for ColumnRows<'_> {
    fn row(&mut self, row: &Row<S>) {
        self.progress.advance(1);
        // The row's numbers, `t` first, read twice (values, texts) rather than collected.
        let all = || std::iter::once(&row.t).chain(numbers(row));
        let texts = self
            .columns
            .texts
            .is_some()
            .then(|| all().map(|v| v.to_text()));
        self.columns.push_row(
            self.phases[row.phase].clone(),
            row.standing.name(),
            all().map(|v| v.to_f64()),
            texts,
        );
    }
}

fn columns_in<S: Real>(
    setup: &Setup,
    exact: bool,
    progress: &dyn Progress,
) -> Result<(Outcome, WalkColumns), Failure> {
    let names = std::iter::once("t".to_string())
        .chain(header().split(',').skip(3).map(String::from))
        .collect();
    let mut rows = ColumnRows {
        columns: WalkColumns::empty(names, exact),
        phases: Timeline::new(&setup.gait)
            .phases
            .iter()
            .map(|p| p.name())
            .collect(),
        progress,
    };
    let outcome = observe::<S>(setup, &mut rows)?;
    Ok((outcome, rows.columns))
}

/// Runs `setup` in f64 or at `bits` bits and keeps its rows as typed columns (the Python
/// package's arrays, never re-read from CSV text), one `progress` unit per row; returns the
/// summary and the columns.
pub fn run_columns(
    setup: &Setup,
    bits: Bits,
    progress: &dyn Progress,
) -> Result<(Outcome, WalkColumns), Failure> {
    match bits {
        None => columns_in::<f64>(setup, false, progress),
        Some(b) => with_precision(b, || columns_in::<Mp>(setup, true, progress)),
    }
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

/// One row of the scenario table: a named scenario with or without feedback, what it
/// measured and its |φ*| (README "Closed loop", the certificate's closed-loop section and
/// figure), from one run.
#[derive(Clone, Debug)]
pub struct ScenarioRun {
    /// The scenario.
    pub scenario: Scenario,
    /// Whether the feedback was on.
    pub feedback: bool,
    /// What the run measured.
    pub outcome: Outcome,
    /// (t, max |φ*|) of every output row of the same run, s and m or rad.
    pub phi_trace: Vec<(f64, f64)>,
}

/// The setup of `scenario` on `model` and `gait` with `gains`, feedback on or off, and the
/// default step, output interval and seed of [`Setup::default`].
fn scenario_setup(
    model: &ModelSpec,
    gait: &GaitSpec,
    gains: &GainSpec,
    ground: &GroundSpec,
    scenario: Scenario,
    feedback: bool,
) -> Setup {
    Setup {
        model: model.clone(),
        gait: gait.clone(),
        gains: gains.clone(),
        ground: ground.clone(),
        feedback,
        perturbation: scenario.perturbation(),
        ..Setup::default()
    }
}

/// The setups of `scenarios` (feedback on, so the gains are checked too), each checked as a
/// run would check it ([`validate_setup`]: the gains and the plant's time scale against the
/// step taken), so that a command refuses them before computing anything else; `sources`
/// says where each value came from, for the messages.
pub fn check_scenarios(
    model: &ModelSpec,
    gait: &GaitSpec,
    gains: &GainSpec,
    scenarios: &[Scenario],
    sources: Option<&crate::config::Sources>,
) -> Result<(), SimError> {
    for scenario in scenarios {
        validate_setup(&Setup {
            sources: sources.cloned(),
            ..scenario_setup(model, gait, gains, &GroundSpec::default(), *scenario, true)
        })?;
    }
    Ok(())
}

/// One run of `scenario` in f64 (feedback on or off, the default step, output interval and
/// seed): its outcome and, recorded during the same run, its |φ*| trace.
pub fn scenario_run(
    model: &ModelSpec,
    gait: &GaitSpec,
    gains: &GainSpec,
    ground: &GroundSpec,
    scenario: Scenario,
    feedback: bool,
) -> Result<ScenarioRun, SimError> {
    let setup = scenario_setup(model, gait, gains, ground, scenario, feedback);
    let mut trace = PhiTrace::default();
    let outcome = observe::<f64>(&setup, &mut trace)?;
    Ok(ScenarioRun {
        scenario,
        feedback,
        outcome,
        phi_trace: trace.0,
    })
}

/// Every named scenario with and without feedback ([`scenario_run`]), in table order.
pub fn scenario_table(
    model: &ModelSpec,
    gait: &GaitSpec,
    gains: &GainSpec,
    ground: &GroundSpec,
) -> Result<Vec<ScenarioRun>, SimError> {
    use rayon::prelude::*;
    let runs: Vec<(Scenario, bool)> = Scenario::ALL
        .into_iter()
        .flat_map(|s| [(s, true), (s, false)])
        .collect();
    // The runs are independent: both cores, in table order.
    runs.into_par_iter()
        .map(|(scenario, feedback)| scenario_run(model, gait, gains, ground, scenario, feedback))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Quiet;

    /// The CSV `run_streaming` writes of `setup`, as (header, rows of fields).
    fn csv(setup: &Setup, bits: Bits) -> (Vec<String>, Vec<Vec<String>>) {
        let mut bytes = Vec::new();
        run_streaming(setup, bits, Some(&mut bytes), &Quiet).unwrap();
        crate::report::split_csv(bytes)
    }

    /// The typed columns (the Python package's arrays) are the CSV read back, to the bit: in
    /// f64 (shortest round-trip text) and at 128 bits (40 digits, whose nearest f64 is the
    /// value's own unless a midpoint of two f64 falls within 1e-40 of it), with the texts;
    /// the same summary either way. Reference: the CSV the command line writes.
    #[test]
    fn columns_are_the_csv_read_back() {
        let setup = Setup {
            gait: crate::program::GaitSpec {
                steps: 2,
                ..Default::default()
            },
            perturbation: Scenario::Push.perturbation(),
            ..Setup::default()
        };
        for bits in [None, Some(128)] {
            let (header, rows) = csv(&setup, bits);
            let (outcome, columns) = run_columns(&setup, bits, &Quiet).unwrap();
            assert!(rows.len() > 100, "{} rows", rows.len());
            columns.assert_reads_back(&header, &rows);
            assert_eq!(columns.texts.is_some(), bits.is_some());
            let streamed = run_streaming(&setup, bits, None, &Quiet).unwrap();
            assert_eq!(
                summary_text("push", &outcome, true),
                summary_text("push", &streamed, true)
            );
        }
    }
}
