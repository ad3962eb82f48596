//! `impactless config`: its argument, and the call of [`crate::app::config`].

use crate::failure::Failure;
use clap::Args;
use std::process::ExitCode;

/// `impactless config`.
#[derive(Args, Debug)]
pub struct ConfigArgs {
    /// Print the default configuration file (every key, commented, with units); loading it
    /// back with `--config` gives exactly the built-in defaults.
    #[arg(long)]
    pub default: bool,
}

/// Runs `impactless config`.
pub fn run(args: &ConfigArgs) -> Result<ExitCode, Failure> {
    crate::app::config::config(args.default)
}
