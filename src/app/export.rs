//! `impactless export` (the model as URDF or MJCF) and `impactless dynamics` (M and h at the
//! states of a file): both read the model alone, so only the model is checked
//! (spec/07-interoperability.md).

use super::input::{model_input, resolve_walk, InputOptions};
use super::output::{emit, write_with};
use crate::config::{param, Slot};
use crate::export::{dynamics_of_file, export as model_file, mjcf_with, Contact, Format};
use crate::failure::{BadInput, Failure};
use crate::scalar::Decimal;
use crate::validation::Scope;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Runs `impactless export`: the model of `config` (Table 1 without one) in `format`,
/// written to `out` (standard output when `None`).
pub fn export(
    format: Format,
    contact: bool,
    config: Option<&Path>,
    out: Option<&Path>,
) -> Result<ExitCode, Failure> {
    let text = if contact {
        contact_text(format, config)?
    } else {
        export_text(format, config)?
    };
    emit(out, text.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}

/// The text of `impactless export --format mjcf --contact` (spec/07 §7.8): the whole config is
/// validated as for a walk (the file is for running the walk's controller in MuJoCo); the sole
/// is `[foot] heel`, `toe`, each left out taken as the parameter table's example value (0.05 m,
/// 0.15 m: the feasibility example's foot), the friction `[ground] mu`.
pub fn contact_text(format: Format, config: Option<&Path>) -> Result<String, BadInput> {
    if format != Format::Mjcf {
        return Err(BadInput(
            "--contact is for --format mjcf (URDF has no contact parameters)".into(),
        ));
    }
    let opts = model_only(config);
    let (config, _) = resolve_walk(&opts, Scope::Walk)?;
    let side = |given: &Option<Decimal>, key: &str| -> Result<Decimal, BadInput> {
        if let Some(d) = given {
            return Ok(d.clone());
        }
        match param(key).map(|p| p.slot) {
            Some(Slot::Optional(_, _, ex)) => ex.parse().ok(),
            _ => None,
        }
        .ok_or_else(|| {
            BadInput(format!(
                "[foot] {key}: no example value in the parameter table"
            ))
        })
    };
    let contact = Contact {
        heel: side(&config.foot.heel, "heel")?,
        toe: side(&config.foot.toe, "toe")?,
        mu: config.ground.mu.clone(),
    };
    mjcf_with(&config.model, Some(&contact))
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
