//! `impactless golden NAME`: a golden file's text, rendered now.

use crate::app::output;
use crate::failure::{BadInput, Failure};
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
    use crate::report::golden::{render, Golden};
    let golden = Golden::from_name(&args.name).ok_or_else(|| {
        let names: Vec<&str> = Golden::ALL.iter().map(|g| g.name()).collect();
        BadInput(format!(
            "no golden `{}`; the goldens are {}",
            args.name,
            names.join(", ")
        ))
    })?;
    let text = render(
        golden,
        &crate::model::ModelSpec::default(),
        &crate::program::GaitSpec::default(),
    )?;
    output::emit(None, text.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
