//! `impactless simulate` as one library call (README "Closed loop"): resolve and validate the
//! configuration (with its `[feedback]` and `[perturbation]` sections), apply the scenario and
//! the flags, run the closed loop in the requested arithmetic, render the summary and the CSV.

use super::closed_loop::{validate_run, Setup};
use super::output::{run_streaming, summary_text};
use super::scenario::{Perturbation, Scenario};
use crate::app::input::{resolve_walk, InputOptions};
use crate::config::Precision;
use crate::failure::{BadInput, Failure};
use crate::scalar::Decimal;
use crate::validation::Scope;

/// What `impactless simulate` was asked.
#[derive(Clone, Debug, Default)]
pub struct SimulateOptions {
    /// Model, gait, dt, gains and perturbation: defaults, `--config`, `--steps`, `--dt`.
    pub input: InputOptions,
    /// A named scenario (replaces the file's `[perturbation]`).
    pub scenario: Option<String>,
    /// `--no-feedback`: τ_n only.
    pub no_feedback: bool,
    /// Integrator step bound, s (default [`Setup::default`]'s).
    pub step: Option<Decimal>,
    /// `--precision` (f64 if `None`).
    pub precision: Option<Precision>,
    /// `--seed` of the noise.
    pub seed: Option<u64>,
    /// The summary as JSON instead of Markdown.
    pub json: bool,
}

/// The rendered results: the summary (Markdown or JSON) and the CSV.
pub struct SimulateOutput {
    /// The summary (Markdown or JSON).
    pub summary: Vec<u8>,
    /// The CSV.
    pub csv: Vec<u8>,
}

/// Runs `impactless simulate` and collects its results in memory (the Python package; the
/// command line streams with [`simulate_to`]).
pub fn simulate_output(opts: &SimulateOptions) -> Result<SimulateOutput, Failure> {
    let mut csv = Vec::new();
    let summary = simulate_to(opts, Some(&mut csv), false)?;
    Ok(SimulateOutput { summary, csv })
}

/// Runs `impactless simulate`: bad configuration, gains, scenario or perturbation is
/// [`Failure::BadInput`] (one line per problem), a failed computation [`Failure::Computation`];
/// a fall is a result (in the summary), not a failure. The CSV rows stream to `csv` (when
/// given) as the closed loop produces them; a bar over the rows shows on standard error when
/// `show_progress` (and it is a terminal). Returns the summary (Markdown or JSON).
pub fn simulate_to(
    opts: &SimulateOptions,
    csv: Option<&mut dyn std::io::Write>,
    show_progress: bool,
) -> Result<Vec<u8>, Failure> {
    // Checked: what this run reads — the gains only with feedback, the file's perturbation
    // only when no named scenario replaces it.
    let scope = Scope::ClosedLoop {
        feedback: !opts.no_feedback,
        perturbation: opts.scenario.is_none(),
    };
    let (config, checks) = resolve_walk(&opts.input, scope)?;
    let (name, perturbation) = match &opts.scenario {
        Some(text) => {
            let sc = Scenario::parse(text).map_err(|e| BadInput(e.0))?;
            (sc.name().to_string(), sc.perturbation())
        }
        None if config.perturbation == Perturbation::default() => {
            ("nominal".to_string(), Perturbation::default())
        }
        None => ("[perturbation]".to_string(), config.perturbation.clone()),
    };
    let defaults = Setup::default();
    let setup = Setup {
        model: config.model,
        gait: config.gait,
        gains: config.feedback,
        feedback: !opts.no_feedback,
        perturbation,
        dt: config.dt,
        step: opts.step.clone().unwrap_or(defaults.step),
        seed: opts.seed.unwrap_or(defaults.seed),
        baumgarte: defaults.baumgarte,
        sources: Some(config.sources),
    };
    let bits = match opts.precision.unwrap_or(Precision::F64) {
        Precision::F64 => None,
        Precision::Bits(b) => Some(b),
    };
    validate_run(&setup, bits)?;
    let label = format!("closed loop `{name}`");
    let bar = crate::app::progress::bar(checks.rows, show_progress, label, "rows");
    let outcome = run_streaming(&setup, bits, csv, &bar);
    bar.finish_and_clear();
    Ok(summary_text(&name, &outcome?, opts.json).into_bytes())
}
