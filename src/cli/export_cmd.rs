//! `impactless export` and `impactless dynamics`: their arguments, and the calls of
//! [`crate::app::export`].

use crate::app::export::{dynamics, export};
use crate::export::Format;
use crate::failure::Failure;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// `impactless export`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// `urdf` or `mjcf`.
    #[arg(long, value_name = "urdf|mjcf")]
    pub format: Format,
    /// MJCF only: feet that touch the ground (heel and toe spheres from `[foot]`, a ground
    /// plane with `[ground] mu`, stiff contact; spec/07 §7.8).
    #[arg(long)]
    pub contact: bool,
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
    export(
        args.format,
        args.contact,
        args.config.as_deref(),
        args.out.as_deref(),
    )
}

/// Runs `impactless dynamics`: M and h at the states of a file.
pub fn run_dynamics(args: &DynamicsArgs) -> Result<ExitCode, Failure> {
    dynamics(&args.states, args.config.as_deref(), args.out.as_deref())
}
