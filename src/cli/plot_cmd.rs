//! `impactless plot`.

use crate::app::output::FileSet;

use crate::failure::Failure;
use crate::figures::{plot_of, FILES};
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
