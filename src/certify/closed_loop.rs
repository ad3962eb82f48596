//! The closed-loop section of the certificate (README "Closed loop",
//! spec/06-feedback-and-simulation.md): every named scenario with and without feedback, with
//! the input's `[feedback]` gains; the closed-loop figure draws two of these runs. Measured
//! results, not certified properties.

use crate::config::WalkInput;
use crate::failure::Failure;
use crate::feedback::GainSpec;
use crate::figures::ClosedLoopRuns;
use crate::simulation::output::{scenario_table, ScenarioRun};

/// The section's runs.
pub struct ClosedLoop {
    /// Every scenario, with and without feedback, in the table's order.
    pub table: Vec<ScenarioRun>,
    /// The figure's two runs: [`crate::figures::CLOSED_LOOP_SCENARIO`] with and without
    /// feedback.
    pub figure: ClosedLoopRuns,
}

/// Runs the section for the walk `input` with `gains`: every scenario with and without
/// feedback, once each; the figure draws the table's two runs of its scenario.
pub fn closed_loop(input: &WalkInput, gains: &GainSpec) -> Result<ClosedLoop, Failure> {
    // A setup it could not run was refused before (`app::report`): what fails here is the
    // computation.
    let table = scenario_table(&input.model, &input.gait, gains, &input.ground)
        .map_err(|e| e.into_failure(&|p| p.key().to_string()))?;
    let figure = ClosedLoopRuns::of(&table).expect("the table runs the figure's scenario");
    Ok(ClosedLoop { table, figure })
}
