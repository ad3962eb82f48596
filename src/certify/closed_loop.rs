//! The closed-loop section of the certificate (README "Closed loop",
//! spec/06-feedback-and-simulation.md): every named scenario with and without feedback, with
//! the input's `[feedback]` gains, and the two runs the closed-loop figure draws, of the same
//! gains. Measured results, not certified properties.

use crate::config::WalkInput;
use crate::failure::Failure;
use crate::feedback::GainSpec;
use crate::figures::{closed_loop_runs, ClosedLoopRuns, PlotError};
use crate::simulation::output::{scenario_table, ScenarioRun};

/// The section's runs.
pub struct ClosedLoop {
    /// Every scenario, with and without feedback, in the table's order.
    pub table: Vec<ScenarioRun>,
    /// The figure's two runs: [`crate::figures::CLOSED_LOOP_SCENARIO`] with and without
    /// feedback.
    pub figure: ClosedLoopRuns,
}

/// Runs the section for the walk `input` with `gains`: the figure's two runs, then the
/// table's. The table holds the figure's scenario too; once a [`ScenarioRun`] keeps its φ*
/// trace, the figure's runs are the table's two rows of that scenario (`ClosedLoopRuns` from
/// their `phi_trace` and `outcome`) and these two runs go.
pub fn closed_loop(input: &WalkInput, gains: &GainSpec) -> Result<ClosedLoop, Failure> {
    let figure =
        closed_loop_runs(&input.model, &input.gait, gains).map_err(PlotError::ClosedLoop)?;
    let table = scenario_table(&input.model, &input.gait, gains)
        .map_err(|e| Failure::Drawing(e.to_string()))?;
    Ok(ClosedLoop { table, figure })
}
