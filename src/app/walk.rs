//! `impactless walk` (README "impactless walk"): the input resolved and validated first
//! (nothing is opened for a refused input), then the walk streamed into the output with a
//! bar over its rows on a terminal; and the walk as typed columns for the Python package.

use super::input::{walk_input_checked, InputOptions};
use super::output::write_with;
use super::progress::{on_terminal, Bars};
use crate::config::Precision;
use crate::export::Coordinates;
use crate::failure::{BadInput, Failure};
use crate::progress::Progress;
use crate::report::{walk_columns, TooManyInstants, WalkColumns, WalkJob, WalkOutput};
use std::path::PathBuf;
use std::process::ExitCode;

/// What `impactless walk` is asked for.
#[derive(Clone, Debug)]
pub struct WalkRequest {
    /// Where the input comes from.
    pub input: InputOptions,
    /// The CSV, the joint-coordinate CSV, the summary or the feasibility report.
    pub what: WalkOutput,
    /// The arithmetic.
    pub precision: Precision,
    /// The file to write (atomically); standard output when `None`.
    pub out: Option<PathBuf>,
}

/// Runs `impactless walk`.
pub fn walk(request: &WalkRequest) -> Result<ExitCode, Failure> {
    let job = prepare(&request.input, request.what, request.precision)?;
    let bars = Bars::new(on_terminal(), "");
    write_with(request.out.as_deref(), |out| job.write(out, &bars))?;
    Ok(ExitCode::SUCCESS)
}

/// Resolves and validates the input of a walk that writes `what` in `precision`.
pub fn prepare(
    input: &InputOptions,
    what: WalkOutput,
    precision: Precision,
) -> Result<WalkJob, Failure> {
    let (walk, checks) = walk_input_checked(input)?;
    WalkJob::prepare(walk, checks, what, precision, input.max_rows())
        .map_err(|e| too_many_instants(&e).into())
}

/// The row limit's refusal, worded for the command line.
fn too_many_instants(e: &TooManyInstants) -> BadInput {
    BadInput(format!(
        "{}; use fewer steps or raise the limit with --max-rows",
        e.problem()
    ))
}

/// The walk of the resolved `input` in `precision` as columns in `coordinates` (the Python
/// package's `walk`), its rows counted on `progress`.
pub fn columns(
    input: &InputOptions,
    coordinates: Coordinates,
    precision: Precision,
    progress: &dyn Progress,
) -> Result<WalkColumns, Failure> {
    let (walk, checks) = walk_input_checked(input)?;
    walk_columns(&walk, checks.rows, coordinates, precision, progress)
}
