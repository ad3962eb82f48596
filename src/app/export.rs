//! `impactless export` (the model as URDF or MJCF) and `impactless dynamics` (M and h at the
//! states of a file): both read the model alone, so only the model is checked
//! (spec/07-interoperability.md).

use super::input::{model_input, InputOptions};
use super::output::{emit, write_with};
use crate::export::{dynamics_of_file, export as model_file, Format};
use crate::failure::{BadInput, Failure};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Runs `impactless export`: the model of `config` (Table 1 without one) in `format`,
/// written to `out` (standard output when `None`).
pub fn export(
    format: Format,
    config: Option<&Path>,
    out: Option<&Path>,
) -> Result<ExitCode, Failure> {
    let text = export_text(format, config)?;
    emit(out, text.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}

/// The text `impactless export` writes (also the Python package's `export`).
pub fn export_text(format: Format, config: Option<&Path>) -> Result<String, BadInput> {
    model_file(&model_input(&model_only(config))?, format)
}

/// Runs `impactless dynamics`: M and h of the model of `config` at the states of the file
/// `states`, written to `out`.
pub fn dynamics(
    states: &Path,
    config: Option<&Path>,
    out: Option<&Path>,
) -> Result<ExitCode, Failure> {
    // The states are given: only the model is read, so only the model is checked.
    let model = model_input(&model_only(config))?;
    write_with(out, |out| dynamics_of_file(&model, states, out))?;
    Ok(ExitCode::SUCCESS)
}

/// The input of a command that reads only the model: a file or the defaults, no overrides.
fn model_only(config: Option<&Path>) -> InputOptions {
    InputOptions {
        config: config.map(PathBuf::from),
        ..InputOptions::default()
    }
}
