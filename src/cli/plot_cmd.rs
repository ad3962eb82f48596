//! `impactless plot`.

use crate::failure::Failure;
use std::process::ExitCode;

use super::options::WalkOptions;
use clap::Args;
use std::path::PathBuf;

/// `impactless plot`.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// Input and walk options.
    #[command(flatten)]
    pub opts: WalkOptions,
    /// Directory the SVG files are written to (created if missing).
    #[arg(long, value_name = "DIR", default_value = "figures")]
    pub out: PathBuf,
}

/// Runs `impactless plot` ([`crate::app::plot::run`]).
pub fn run(args: &PlotArgs) -> Result<ExitCode, Failure> {
    crate::app::plot::run(&args.opts.input(), &args.out)
}
