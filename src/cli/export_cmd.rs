//! `impactless export` and `impactless dynamics`.

use crate::app::output::{emit, write_with};

use crate::app::input::{model_input, InputOptions};
use crate::export::{dynamics_of_file, export};
use crate::failure::Failure;
use std::process::ExitCode;

use clap::Args;
use std::path::PathBuf;

/// `impactless export`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// `urdf` or `mjcf`.
    #[arg(long, value_name = "urdf|mjcf")]
    pub format: crate::export::Format,
    /// Read the model from a TOML file (`impactless config --default` prints one).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Write to FILE (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// `impactless dynamics`.
#[derive(Args, Debug)]
pub struct DynamicsArgs {
    /// CSV of states: header `x_H,...,th_T,d_x_H,...,d_th_T`, one y, ẏ per line.
    #[arg(long, value_name = "FILE")]
    pub states: PathBuf,
    /// Read the model from a TOML file.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Write to FILE (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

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
