//! `impactless golden NAME`: a golden file's text (256-bit reference, 30 digits) rendered now
//! for the compiled-in defaults.

use super::output::emit;
use crate::failure::{BadInput, Failure};
use crate::model::ModelSpec;
use crate::program::GaitSpec;
use crate::report::golden::{render, Golden};
use std::process::ExitCode;

/// Runs `impactless golden`: the text of the golden called `name`, on standard output.
pub fn golden(name: &str) -> Result<ExitCode, Failure> {
    let golden = Golden::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Golden::ALL.iter().map(|g| g.name()).collect();
        BadInput(format!(
            "no golden `{name}`; the goldens are {}",
            names.join(", ")
        ))
    })?;
    let text = render(golden, &ModelSpec::default(), &GaitSpec::default())?;
    emit(None, text.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
