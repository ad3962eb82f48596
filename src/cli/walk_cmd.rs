//! `impactless walk`: its arguments, and their conversion into a [`WalkRequest`].

use super::options::WalkOptions;
use crate::app::walk::{walk, WalkRequest};
use crate::config::Precision;
use crate::export::Coordinates;
use crate::failure::Failure;
use crate::report::WalkOutput;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// `impactless walk`.
#[derive(Args, Debug)]
pub struct WalkArgs {
    /// Input and walk options.
    #[command(flatten)]
    pub opts: WalkOptions,
    /// Arithmetic: `f64` or MPFR bits (e.g. 256).
    #[arg(
        long,
        value_name = "f64|BITS",
        default_value = "f64",
        allow_negative_numbers = true
    )]
    pub precision: Precision,
    /// Write the CSV to FILE (atomically) instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print the per-phase summary table instead of the CSV.
    #[arg(long)]
    pub summary: bool,
    /// Print the ground-feasibility report (F_y >= 0, friction, centre of pressure) instead
    /// of the CSV.
    #[arg(long, conflicts_with = "summary")]
    pub feasibility: bool,
    /// `absolute` (the paper's y) or `joint` (the exported model's joint coordinates and
    /// ankle wrenches; README "Joint-coordinate CSV").
    #[arg(long, value_name = "absolute|joint", default_value = "absolute",
          conflicts_with_all = ["summary", "feasibility"])]
    pub coordinates: Coordinates,
}

/// Runs `impactless walk` ([`crate::app::walk`]).
pub fn run(args: &WalkArgs) -> Result<ExitCode, Failure> {
    let what = if args.feasibility {
        WalkOutput::Feasibility
    } else if args.summary {
        WalkOutput::Summary
    } else if args.coordinates == Coordinates::Joint {
        WalkOutput::JointCsv
    } else {
        WalkOutput::Csv
    };
    walk(&WalkRequest {
        input: args.opts.input(),
        what,
        precision: args.precision,
        out: args.out.clone(),
    })
}
