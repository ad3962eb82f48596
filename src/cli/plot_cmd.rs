//! `impactless plot`.

use super::output::emit;
use super::PlotArgs;
use crate::failure::{BadInput, Failure};
use crate::figures::plot_of;
use std::process::ExitCode;

/// Runs `impactless plot`: every figure, each file written whole (temporary file, rename).
pub fn run(args: &PlotArgs) -> Result<ExitCode, Failure> {
    let figures = plot_of(&args.opts.input())?;
    std::fs::create_dir_all(&args.out).map_err(|e| {
        BadInput(format!(
            "cannot create the directory `{}`: {e}",
            args.out.display()
        ))
    })?;
    for f in &figures {
        emit(Some(&args.out.join(f.file)), f.svg.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}
