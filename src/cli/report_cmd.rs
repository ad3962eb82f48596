//! `impactless report`.

use crate::failure::Failure;
use std::process::ExitCode;

use super::options::WalkOptions;
use clap::Args;
use std::path::PathBuf;

/// `impactless report`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Input and walk options.
    #[command(flatten)]
    pub opts: WalkOptions,
    /// Directory certificate.html, certificate.md and the SVG figures are written to.
    #[arg(long, value_name = "DIR", default_value = "certificate")]
    pub out: PathBuf,
    /// The h of Eq. (1) to certify: `derived`, or the paper's `printed-appendix` (erratum E1).
    #[arg(
        long,
        value_name = "derived|printed-appendix",
        default_value = "derived"
    )]
    pub forces: crate::certify::ForceLaw,
}

/// Runs `impactless report` ([`crate::app::report::run`]).
pub fn run(args: &ReportArgs) -> Result<ExitCode, Failure> {
    crate::app::report::run(&args.opts.input(), &args.out, args.forces)
}
