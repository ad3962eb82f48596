//! `impactless export` and `impactless dynamics`.

use super::output::emit;
use super::{DynamicsArgs, ExportArgs};
use crate::config::{walk_input, InputOptions};
use crate::export::{dynamics_at_states, export};
use crate::failure::{BadInput, Failure};
use std::process::ExitCode;

/// Runs `impactless export`: the model as URDF or MJCF.
pub fn run(args: &ExportArgs) -> Result<ExitCode, Failure> {
    let opts = InputOptions {
        config: args.config.clone(),
        ..InputOptions::default()
    };
    let text = export(&opts, args.format)?;
    emit(args.out.as_deref(), text.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}

/// Runs `impactless dynamics`: M and h at the states of a file.
pub fn run_dynamics(args: &DynamicsArgs) -> Result<ExitCode, Failure> {
    let opts = InputOptions {
        config: args.config.clone(),
        ..InputOptions::default()
    };
    let input = walk_input(&opts)?;
    let source = args.states.display().to_string();
    let text = std::fs::read_to_string(&args.states)
        .map_err(|e| BadInput(format!("cannot read `{source}`: {e}")))?;
    let out = dynamics_at_states(&input.model, &text, &source)?;
    emit(args.out.as_deref(), out.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
