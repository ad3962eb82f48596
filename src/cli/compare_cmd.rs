//! `impactless compare FILE.csv`: exit 0 when every column agrees within `--tol` relative
//! to its peak, 1 when not, 2 when the file is not a walk CSV (missing columns, rows off
//! the walk).

use super::output::emit;
use super::CompareArgs;
use crate::certify::compare_file;
use crate::failure::Failure;
use std::process::ExitCode;

/// Runs `impactless compare`.
pub fn run(args: &CompareArgs) -> Result<ExitCode, Failure> {
    let report = compare_file(&args.file, &args.opts.input(), args.against, args.tol)?;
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
