//! `impactless drift`.

use crate::app::output::emit;
use crate::app::progress::{on_terminal, Bars};

use crate::failure::Failure;
use std::process::ExitCode;

use super::options::WalkOptions;
use super::values::reference_bits;
use clap::Args;

/// `impactless drift`.
#[derive(Args, Debug)]
pub struct DriftArgs {
    /// Input and walk options.
    #[command(flatten)]
    pub opts: WalkOptions,
    /// Precision of the reference, in bits.
    #[arg(long, value_name = "BITS", default_value_t = crate::reference::DEFAULT_PRECISION,
          allow_negative_numbers = true, value_parser = reference_bits)]
    pub precision: u32,
    /// JSON instead of Markdown.
    #[arg(long)]
    pub json: bool,
}

/// Runs `impactless drift`.
pub fn run(args: &DriftArgs) -> Result<ExitCode, Failure> {
    let report = crate::app::drift::drift(
        &args.opts.input(),
        args.precision,
        &Bars::new(on_terminal(), ""),
    )?;
    let text = if args.json {
        report.json()
    } else {
        report.markdown()
    };
    emit(None, text.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}
