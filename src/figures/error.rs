//! Why the figures could not be made, and the one mapping of that to the command line's
//! [`Failure`] (exit status 3: the input passed validation).

use super::FigureError;
use crate::failure::Failure;
use crate::simulation::SimError;
use crate::walk::WalkError;

/// Why the figures could not be made.
#[derive(Clone, Debug, PartialEq)]
pub enum PlotError {
    /// The walk failed.
    Walk(WalkError),
    /// The figure could not be drawn.
    Figure(FigureError),
    /// A closed-loop run of the closed-loop figure failed.
    ClosedLoop(SimError),
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlotError::Walk(e) => write!(f, "{e}"),
            PlotError::Figure(e) => write!(f, "{e}"),
            PlotError::ClosedLoop(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for PlotError {}

impl From<WalkError> for PlotError {
    fn from(e: WalkError) -> Self {
        PlotError::Walk(e)
    }
}

impl From<FigureError> for PlotError {
    fn from(e: FigureError) -> Self {
        PlotError::Figure(e)
    }
}

impl From<SimError> for PlotError {
    fn from(e: SimError) -> Self {
        PlotError::ClosedLoop(e)
    }
}

impl From<FigureError> for Failure {
    fn from(e: FigureError) -> Self {
        Failure::Drawing(e.0)
    }
}

impl From<PlotError> for Failure {
    fn from(e: PlotError) -> Self {
        match e {
            PlotError::Walk(e) => Failure::Computation(e),
            PlotError::Figure(e) => e.into(),
            // The words `plot` and `report` have always printed for a failed run of the
            // figure: the run's failure read as a figure's, twice (kept byte for byte).
            PlotError::ClosedLoop(e) => {
                Failure::Drawing(Failure::Drawing(e.to_string()).to_string())
            }
        }
    }
}
