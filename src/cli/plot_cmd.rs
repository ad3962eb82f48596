//! `impactless plot`.

use super::output::FileSet;
use super::PlotArgs;
use crate::failure::Failure;
use crate::figures::{plot_of, FILES};
use std::process::ExitCode;

/// Runs `impactless plot`: every figure, written as one set (README "impactless plot"):
/// the directory and every target checked before the walk is computed, the files renamed
/// into place together.
pub fn run(args: &PlotArgs) -> Result<ExitCode, Failure> {
    let input = args.opts.input();
    // Bad input is reported before the directory is touched.
    let prepared = crate::figures::prepare(&input)?;
    let mut set = FileSet::open(&args.out, &FILES)?;
    let figures = plot_of(&prepared)?;
    for f in &figures {
        set.write(f.file, f.svg.as_bytes())?;
    }
    set.commit()?;
    Ok(ExitCode::SUCCESS)
}
