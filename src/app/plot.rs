//! `impactless plot`: resolves the input, refuses a walk too long to draw, opens the figure
//! files as one set, draws every figure ([`crate::figures::all_figures`]) and writes them
//! (README "impactless plot").

use crate::app::input::{resolve_walk, InputOptions};
use crate::app::output::FileSet;
use crate::config::{Sources, WalkInput};
use crate::failure::{BadInput, Failure};
use crate::feedback::GainSpec;
use crate::figures::{all_figures, check_size, Figure, CLOSED_LOOP_SCENARIO, FILES};
use crate::reference::DEFAULT_PRECISION;
use crate::simulation::output::check_scenarios;
use crate::simulation::Scenario;
use std::path::Path;
use std::process::ExitCode;

/// The walk a plot or a report draws, resolved and validated once: the walk input and the
/// gains of its `[feedback]` section (the closed-loop figure's, as the report's table's).
pub struct Prepared {
    /// The walk.
    pub walk: WalkInput,
    /// The `[feedback]` gains.
    pub gains: GainSpec,
    /// Where each value came from (for messages).
    pub sources: Sources,
}

impl Prepared {
    /// Refuses, as bad input, gains or a plant the closed loops of `scenarios` could not run
    /// (their step against the rates, spec/06 §6.8), before anything is computed. The step is
    /// no flag of `plot` or `report`: the message names it by its key.
    pub fn check_closed_loops(&self, scenarios: &[Scenario]) -> Result<(), BadInput> {
        let w = &self.walk;
        check_scenarios(
            &w.model,
            &w.gait,
            &self.gains,
            scenarios,
            Some(&self.sources),
        )
        .map_err(|e| BadInput(e.to_string()))
    }
}

/// Resolves and validates `opts` (as every walk command does) and refuses a walk too long to
/// draw ([`check_size`]): everything `plot` and `report` check before computing.
pub fn prepare(opts: &InputOptions) -> Result<Prepared, BadInput> {
    // The figures draw the walk and the closed loop with the file's gains (not its
    // perturbation: the closed-loop figure runs a named scenario).
    let scope = crate::validation::Scope::ClosedLoop {
        feedback: true,
        perturbation: false,
    };
    let (config, _) = resolve_walk(opts, scope)?;
    let walk = WalkInput {
        model: config.model,
        gait: config.gait,
        dt: config.dt,
        foot: config.foot,
        ground: config.ground,
    };
    check_size(&walk)?;
    let prepared = Prepared {
        walk,
        gains: config.feedback,
        sources: config.sources,
    };
    prepared.check_closed_loops(&[CLOSED_LOOP_SCENARIO])?;
    Ok(prepared)
}

/// Every figure of `input` against the 256-bit reference.
pub fn figures(input: &Prepared) -> Result<Vec<Figure>, Failure> {
    Ok(all_figures(&input.walk, &input.gains, DEFAULT_PRECISION)?)
}

/// Runs `impactless plot`: every figure, written to `out` as one set: the directory and every
/// target checked before the walk is computed (bad input is reported before the directory is
/// touched), the files renamed into place together.
pub fn run(opts: &InputOptions, out: &Path) -> Result<ExitCode, Failure> {
    let prepared = prepare(opts)?;
    let mut set = FileSet::open(out, &FILES)?;
    for f in &figures(&prepared)? {
        set.write(f.file, f.svg.as_bytes())?;
    }
    set.commit()?;
    Ok(ExitCode::SUCCESS)
}
