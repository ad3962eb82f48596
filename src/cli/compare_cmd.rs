//! `impactless compare FILE.csv`: exit 0 when every column agrees within `--tol` relative
//! to its peak, 1 when not, 2 when the file is not a walk CSV (missing columns, rows off
//! the walk).

use crate::app::output::emit;

use crate::failure::Failure;
use std::process::ExitCode;

use super::options::WalkOptions;
use super::values::tolerance;
use crate::config::Precision;
use clap::Args;
use std::path::PathBuf;

/// `impactless compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The CSV to certify (the columns of `impactless walk`).
    pub file: PathBuf,
    /// Input and walk options.
    #[command(flatten)]
    pub opts: WalkOptions,
    /// Reference arithmetic: `f64` or MPFR bits.
    #[arg(
        long,
        value_name = "f64|BITS",
        default_value = "256",
        allow_negative_numbers = true
    )]
    pub against: Precision,
    /// Largest accepted difference, relative to each column's peak.
    #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true, value_parser = tolerance)]
    pub tol: f64,
    /// JSON instead of Markdown.
    #[arg(long)]
    pub json: bool,
}

/// Runs `impactless compare`.
pub fn run(args: &CompareArgs) -> Result<ExitCode, Failure> {
    let report =
        crate::app::compare::compare(&args.file, &args.opts.input(), args.against, args.tol)?;
    let text = if args.json {
        report.json()
    } else {
        report.markdown()
    };
    emit(None, text.as_bytes())?;
    if !args.json {
        // The verdict also goes to stderr so a script piping stdout away still sees it.
        eprintln!("{}", report.verdict());
    }
    Ok(if report.pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
