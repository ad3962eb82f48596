//! `impactless config`: the configuration file format (README "Configuration file").

use super::output::emit;
use crate::config::default_toml;
use crate::failure::{BadInput, Failure};
use std::process::ExitCode;

/// Runs `impactless config`: with `default`, the default configuration file (every key,
/// commented, with units) on standard output; without, nothing to do (bad input).
pub fn config(default: bool) -> Result<ExitCode, Failure> {
    if !default {
        return Err(BadInput(
            "nothing to do: `impactless config --default` prints the default configuration file"
                .into(),
        )
        .into());
    }
    emit(None, default_toml().as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
