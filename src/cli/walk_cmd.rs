//! `impactless walk`.

use super::output::emit;
use super::WalkArgs;
use crate::failure::Failure;
use crate::report::{walk_output, WalkOutput};
use std::process::ExitCode;

/// Runs `impactless walk`.
pub fn run(args: &WalkArgs) -> Result<ExitCode, Failure> {
    let what = if args.feasibility {
        WalkOutput::Feasibility
    } else if args.summary {
        WalkOutput::Summary
    } else if args.coordinates == crate::export::Coordinates::Joint {
        WalkOutput::JointCsv
    } else {
        WalkOutput::Csv
    };
    let bytes = walk_output(&args.opts.input(), what, args.precision)?;
    emit(args.out.as_deref(), &bytes)?;
    Ok(ExitCode::SUCCESS)
}
