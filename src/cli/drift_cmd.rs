//! `impactless drift`.

use super::output::emit;
use super::DriftArgs;
use crate::certify::drift::drift_of;
use crate::failure::Failure;
use std::io::IsTerminal;
use std::process::ExitCode;

/// Runs `impactless drift`.
pub fn run(args: &DriftArgs) -> Result<ExitCode, Failure> {
    let report = drift_of(
        &args.opts.input(),
        args.precision,
        std::io::stderr().is_terminal(),
    )?;
    let text = if args.json {
        report.json()
    } else {
        report.markdown()
    };
    emit(None, text.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
