//! `impactless walk`.

use super::output::write_with;
use super::WalkArgs;
use crate::failure::Failure;
use crate::report::{WalkJob, WalkOutput};
use std::process::ExitCode;

/// Runs `impactless walk`: validation first (nothing is opened for a refused input), then
/// the walk streams into the output.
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
    let job = WalkJob::prepare(&args.opts.input(), what, args.precision)?;
    let show = std::io::IsTerminal::is_terminal(&std::io::stderr());
    write_with(args.out.as_deref(), |out| {
        job.write_with_progress(out, show)
    })?;
    Ok(ExitCode::SUCCESS)
}
