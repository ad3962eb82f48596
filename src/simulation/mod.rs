//! The closed loop of the paper's Sec. 3 on a simulated biped (spec/06-feedback-and-simulation.md):
//! the plant (forward dynamics under the material constraints, with its own parameters), a
//! fixed-step RK4 integrator whose steps land exactly on the phase switches, touchdown and
//! lift-off, the controller τ = τ_n + Δτ of Eq. (11), scenarios, and the per-step summary.

pub mod closed_loop;
pub mod command;
pub mod integrator;
pub mod output;
pub mod plant;
pub mod scenario;
pub mod summary;

pub use closed_loop::{plant_model, simulate, validate_run, validate_setup, Row, Setup, SimError};
pub use scenario::{NoiseSource, Perturbation, Scenario, ScenarioError};
pub use summary::{write_markdown, EndState, Fall, Liftoff, Outcome, StepSummary, Touchdown};
