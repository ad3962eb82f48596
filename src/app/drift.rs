//! `impactless drift` (README "Precision drift"): the input resolved as every walk command
//! resolves it, then the report of [`crate::analysis::drift`].

use crate::analysis::drift::{drift_report, DriftReport};
use crate::app::input::{walk_input, InputOptions};
use crate::failure::Failure;
use crate::progress::Progress;

/// The drift report of the walk `opts` describe against the MPFR reference at `bits`, each
/// run's progress told to `progress`.
pub fn drift(
    opts: &InputOptions,
    bits: u32,
    progress: &dyn Progress,
) -> Result<DriftReport, Failure> {
    let input = walk_input(opts)?;
    Ok(drift_report(&input, bits, progress)?)
}
