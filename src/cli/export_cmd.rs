//! `impactless export` and `impactless dynamics`.

use super::output::{emit, write_with};
use super::{DynamicsArgs, ExportArgs};
use crate::config::{model_input, InputOptions};
use crate::export::{dynamics_of_file, export};
use crate::failure::Failure;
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
    // The states are given: only the model is read, so only the model is checked.
    let model = model_input(&opts)?;
    write_with(args.out.as_deref(), |out| {
        dynamics_of_file(&model, &args.states, out)
    })?;
    Ok(ExitCode::SUCCESS)
}
