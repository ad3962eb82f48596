//! `impactless config`: the configuration file format.

use crate::app::output::emit;
use crate::config::default_toml;
use crate::failure::{BadInput, Failure};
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
    if !args.default {
        return Err(BadInput(
            "nothing to do: `impactless config --default` prints the default configuration file"
                .into(),
        )
        .into());
    }
    emit(None, default_toml().as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
