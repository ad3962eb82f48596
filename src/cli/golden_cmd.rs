//! `impactless golden NAME`: its argument, and the call of [`crate::app::golden`].

use crate::failure::Failure;
use clap::Args;
use std::process::ExitCode;

/// `impactless golden`.
#[derive(Args, Debug)]
pub struct GoldenArgs {
    /// default-walk, shortest-walk, long-walk, summary, model-matrices or errata.
    pub name: String,
}

/// Runs `impactless golden`: the named golden's text for the compiled-in defaults.
pub fn run(args: &GoldenArgs) -> Result<ExitCode, Failure> {
    crate::app::golden::golden(&args.name)
}
