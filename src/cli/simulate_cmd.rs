//! `impactless simulate`.

use super::output::{emit, write_with};
use super::SimulateArgs;
use crate::failure::Failure;
use crate::simulation::command::{simulate_to, SimulateOptions};
use std::process::ExitCode;

/// Runs `impactless simulate`: the CSV (with `--out`) streams into its file as the closed loop
/// runs (written whole or not at all), then the summary goes to standard output.
pub fn run(args: &SimulateArgs) -> Result<ExitCode, Failure> {
    let opts = SimulateOptions {
        input: args.opts.input(),
        scenario: args.scenario.clone(),
        no_feedback: args.no_feedback,
        step: args.step.clone(),
        precision: Some(args.precision),
        seed: args.seed,
        json: args.json,
    };
    let show = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let summary = match &args.out {
        Some(path) => {
            let mut summary = Vec::new();
            write_with(Some(path), |out| {
                summary = simulate_to(&opts, Some(out), show)?;
                Ok(())
            })?;
            summary
        }
        None => simulate_to(&opts, None, show)?,
    };
    emit(None, &summary)?;
    Ok(ExitCode::SUCCESS)
}
