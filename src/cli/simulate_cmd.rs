//! `impactless simulate`.

use super::output::emit;
use super::SimulateArgs;
use crate::failure::Failure;
use crate::simulation::command::{simulate_output, SimulateOptions};
use std::process::ExitCode;

/// Runs `impactless simulate`: everything is computed first; then the CSV (with `--out`) and
/// the summary on standard output.
pub fn run(args: &SimulateArgs) -> Result<ExitCode, Failure> {
    let out = simulate_output(&SimulateOptions {
        input: args.opts.input(),
        scenario: args.scenario.clone(),
        no_feedback: args.no_feedback,
        step: args.step.clone(),
        precision: Some(args.precision),
        seed: args.seed,
        json: args.json,
    })?;
    if let Some(path) = &args.out {
        emit(Some(path), &out.csv)?;
    }
    emit(None, &out.summary)?;
    Ok(ExitCode::SUCCESS)
}
